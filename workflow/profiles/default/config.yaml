# Picked up by every local `snakemake` in this repository without a flag (Snakemake's
# workflow profile). A sweep killed in any way goes on with the same command:
# rerun-incomplete reruns the jobs that were cut off (each resumes from its checkpoint), and
# keep-going lets the other cells finish when one fails.
rerun-incomplete: true
keep-going: true
# A process killed with SIGKILL leaves Snakemake's lock behind, and the next run would refuse
# to start until `--unlock`; so no lock. The cost: two Snakemake runs started at once in one
# directory are not stopped from writing the same files.
nolock: true
