# Slurm via snakemake-executor-plugin-slurm (pip install 'rockdyn[workflow]'):
#   snakemake -s workflows/Snakefile --workflow-profile workflows/profiles/slurm
# Each YADE/checker run is one job, with --cpus-per-task = the rule's threads (what run.threads = "auto" gives the
# case, 1 or 2), --mem and -t from default-resources; the tables, figures and report run on the submitting host
# (localrules in the Snakefile). The partition is the site's default one (sinfo's '*') unless
# ROCKDYN_SLURM_PARTITION names another; ROCKDYN_SLURM_ACCOUNT sets the account (else Slurm's default for you).
# Job status comes from sacct (slurmdbd accounting, as at most sites). A cluster without accounting (sacct says
# "Slurm accounting storage is disabled", e.g. workflows/slurm/local_cluster.sh) needs
# --slurm-status-command squeue, with MinJobAge at least its default, 300 s (the plugin checks up to 180 s apart).
__use_yte__: true
__definitions__:
  - import os
executor: slurm
jobs: 100
keep-going: true
rerun-incomplete: true
printshellcmds: true
latency-wait: 60
default-resources:
  # minutes per job (-t): default-fidelity runs take at most ~5 min, paper fidelity's drift 58 min on 2 threads
  # (README), which a 60 min limit would kill; ROCKDYN_SLURM_RUNTIME for a partition with a shorter MaxTime
  runtime: ?int(os.environ.get("ROCKDYN_SLURM_RUNTIME", 180))
  mem_mb: 4000         # per job (--mem)
  ?if os.environ.get("ROCKDYN_SLURM_PARTITION"):
    slurm_partition: ?os.environ["ROCKDYN_SLURM_PARTITION"]
  ?if os.environ.get("ROCKDYN_SLURM_ACCOUNT"):
    slurm_account: ?os.environ["ROCKDYN_SLURM_ACCOUNT"]
