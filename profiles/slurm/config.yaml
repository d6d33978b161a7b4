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
# Every rule but dem_batch, whose memory and wall time follow its cases' sizes
# (analysis.dem.cluster.batch_resources); dem.batch sets the cases per job.
default-resources:
  mem_mb: 2000
  runtime: 30
