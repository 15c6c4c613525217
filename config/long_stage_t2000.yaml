# An overlay, not a config of its own: given after a campaign's config, it takes one cell on
# past t = 1000 to t = 2000 (the study's 0.608 at F = 4e4, watched for its jump beyond the
# study's t ~ 400-800, reports/reproduction/README.md), from the run's own end state at 1000:
#     snakemake --cores 1 results/runs/disordered/phi0.608_F40000_seed4.nc \
#         --configfile config/reproduction.yaml config/long_stage_t2000.yaml
# A run stopped on the way (SIGTERM) checkpoints; the same command goes on from there.
engine:
  t_max: 2000
  snapshot_times: [0, 100, 200, 1000, 2000]
