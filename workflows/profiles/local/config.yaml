# Local runs: all cores, keep going past a failed case, rerun anything left incomplete.
cores: all
keep-going: true
rerun-incomplete: true
printshellcmds: true
latency-wait: 5
# Snakemake's default job rate limit (100/1s) re-runs its scheduler every second while any job waits for cores,
# in timer chains that multiply as jobs finish: in `make paper` that took 27-31 % of one core from the runs beside
# it (and 2-rank LAMMPS runs at the pace of its slower rank). A local run needs no rate limit; an hour-long
# timespan keeps the chains to one pass per hour.
max-jobs-per-timespan: "10000/1h"
