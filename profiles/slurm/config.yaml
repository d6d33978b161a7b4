# SLURM clusters: `snakemake --profile profiles/slurm` (needs the optional extra
# `pip install "alphatilde[slurm]"`, i.e. snakemake-executor-plugin-slurm).
# Set your account/partition in default-resources (slurm_account, slurm_partition).
executor: slurm
jobs: 100
retries: 1
latency-wait: 60
rerun-incomplete: true
show-failed-logs: true
# The DEM cases are small: bundle up to 25 connected write/run/parse groups in one job.
group-components:
  - dem=25
default-resources:
  mem_mb: 2000
  runtime: 30
set-resources:
  dem_run:
    mem_mb: 2000
    runtime: 60
  claims:
    runtime: 30
