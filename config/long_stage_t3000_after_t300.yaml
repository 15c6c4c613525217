# An overlay, not a config of its own: given after a campaign's config, it takes a cell that
# long_stage_t2000_after_t300.yaml took to t = 2000 on to t = 3000, from its end state there.
# It keeps the snapshots at t = 300, 1000 and 2000 that run took (a checkpoint whose snapshots
# differ from the schedule is not extended: the engine stops it with an error naming them).
#     snakemake --cores 1 results/runs/disordered/phi0.621_F100000_seed3.nc \
#         --configfile config/reproduction.yaml config/long_stage_t3000_after_t300.yaml
# A run stopped on the way (SIGTERM) checkpoints; the same command goes on from there.
engine:
  t_max: 3000
  snapshot_times: [0, 100, 200, 300, 1000, 2000, 3000]
