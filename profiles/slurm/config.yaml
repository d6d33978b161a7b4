# SLURM clusters: `snakemake --profile profiles/slurm` (needs the optional extra
# `pip install "alphatilde[slurm]"`, i.e. snakemake-executor-plugin-slurm).
# Account and partition: set sbatch's own variables, e.g.
#   SBATCH_ACCOUNT=A SBATCH_PARTITION=P snakemake --profile profiles/slurm
# (`--default-resources slurm_account=A` on the command line would replace the
# default-resources below instead of adding to them; docs/pipeline.md).
executor: slurm
jobs: 100
retries: 1
latency-wait: 60
rerun-incomplete: true
show-failed-logs: true
# No -A of the executor's own: sbatch takes $SBATCH_ACCOUNT, else the user's default account.
slurm-no-account: true
# The DEM cases are small: bundle up to 25 connected write/run/parse groups in one job.
group-components:
  - dem=25
# Every rule but dem_run, whose memory and wall time follow its case's size
# (analysis.dem.cluster.case_resources).
default-resources:
  mem_mb: 2000
  runtime: 30
