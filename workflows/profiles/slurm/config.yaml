# Slurm cluster via snakemake-executor-plugin-slurm (pip install 'rockdyn[workflow]').
# Each case becomes one job; adjust partition and account to your site.
executor: slurm
jobs: 100
keep-going: true
rerun-incomplete: true
latency-wait: 60
default-resources:
  slurm_partition: "compute"
  runtime: 60          # minutes per case
  mem_mb: 4000
  cpus_per_task: 1
