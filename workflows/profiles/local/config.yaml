# Local runs: all cores, keep going past a failed case, rerun anything left incomplete.
cores: all
keep-going: true
rerun-incomplete: true
printshellcmds: true
latency-wait: 5
# Snakemake's default job rate limit (100/1s) re-runs its scheduler every second in timer chains that multiply
# as jobs finish: in `make paper` they took 27-31 % of one core from the runs beside them (and a 2-rank LAMMPS run
# goes at its slower rank's pace). A 10-s timespan cuts that tenfold (a toy of 102 jobs: 1.41 -> 0.15 s of CPU per
# 10 s); a longer one would cut it further but Snakemake only exits once its pending timers have fired (with an
# hour's timespan a finished toy was still waiting after 30 min), so 10 s also bounds the wait at the end.
max-jobs-per-timespan: "10000/10s"
