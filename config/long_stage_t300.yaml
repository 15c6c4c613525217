# An overlay, not a config of its own: given after a campaign's config, it takes one cell on
# past the campaign's t_max of 200 to t = 300, from the run's own end state (a run still
# drifting or ordering at t = 200: reports/reproduction/README.md):
#     snakemake --cores 1 results/runs/disordered/phi0.593_F10000_seed3.nc \
#         --configfile config/reproduction.yaml config/long_stage_t300.yaml
# A run stopped on the way (SIGTERM) checkpoints; the same command goes on from there.
engine:
  t_max: 300
  snapshot_times: [0, 100, 200, 300]
