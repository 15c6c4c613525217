# SLURM profile: `snakemake --profile workflow/profiles/slurm --configfile config/paper.yaml`
# (needs `pip install snakemake-executor-plugin-slurm`). Add your cluster's account and
# partition to default-resources, e.g. - "slurm_account='myproject'" and
# - "slurm_partition='compute'".
executor: slurm
jobs: 200
latency-wait: 60
retries: 1              # a killed run resumes from its checkpoint on retry
rerun-incomplete: true
default-resources:
  - mem_mb=2000
  - runtime=60
set-threads:
  - simulate=1
# short runs are grouped: the rule simulate is in group "simulate"; 8 of its jobs share one
# submission
group-components:
  - simulate=8
