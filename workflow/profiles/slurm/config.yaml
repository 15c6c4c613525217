# SLURM profile: `snakemake --profile workflow/profiles/slurm` (needs snakemake-executor-plugin-slurm).
# Set slurm_account / slurm_partition for your cluster below or on the command line.
executor: slurm
jobs: 200
latency-wait: 60
retries: 1              # a killed run resumes from its checkpoint on retry
rerun-incomplete: true
default-resources:
  slurm_partition: ""
  slurm_account: ""
  mem_mb: 2000
  runtime: 60
# short runs are grouped: up to 8 simulate jobs share one allocation, 8 at a time
groups:
  simulate: simulate
group-components:
  simulate: 8
set-threads:
  simulate: 1
