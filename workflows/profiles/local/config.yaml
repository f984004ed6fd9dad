# Local runs: all cores, keep going past a failed case, rerun anything left incomplete.
cores: all
keep-going: true
rerun-incomplete: true
printshellcmds: true
latency-wait: 5
