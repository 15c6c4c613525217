# SLURM profile: `snakemake --profile workflow/profiles/slurm --configfile config/paper.yaml`
# (needs `pip install -e ".[cluster]"`, the SLURM executor plugin). Partition and account come
# from the environment: GRANULAR_SLURM_PARTITION and GRANULAR_SLURM_ACCOUNT (unset: the
# cluster's default partition, and the account SLURM takes for you). README: "On a SLURM cluster".
executor: slurm
jobs: 200
# a run killed by its time limit, a node failure or `scancel` is submitted again and resumes
# from its checkpoint
retries: 2
rerun-incomplete: true
keep-going: true
latency-wait: 60
# The status of jobs from squeue, not sacct: sacct reports a cancelled job as "CANCELLED by
# <uid>", which the plugin does not recognise (it waited forever), and on clusters without
# working accounting sacct hangs. squeue sees a job while it is known to slurmctld (MinJobAge,
# 300 s by default, well over the plugin's longest interval between checks, 180 s).
slurm-status-command: squeue
# the first check after 10 s, not the plugin's 40 (its later checks back off to 180 s)
slurm-init-seconds-before-status-checks: 10
# One run per allocation, no grouping: a run is one process on one core (threads: 1) for
# hours in the study's grid, so an allocation per run costs nothing in scheduling, and each
# asks for what it uses. (Grouped runs execute one after another inside their allocation,
# which would then need the summed time limit.) Memory: a run of the study's box peaks near
# 200 MB; the time limit is each run's own estimate (workflow/rules/common.smk, run_minutes).
set-threads:
  - simulate=1
default-resources:
  - mem_mb=1000
