# An overlay, not a config of its own: given after a campaign's config, it takes a cell that
# long_stage_t300.yaml took to t = 300 on to t = 1000, from its end state there. It keeps the
# snapshot at t = 300 that run took: a checkpoint whose snapshots differ from the schedule is
# not extended (long_stage_t1000.yaml, without 300, stops it with an error naming these times).
#     snakemake --cores 1 results/runs/disordered/phi0.624_F100000_seed1.nc \
#         --configfile config/reproduction.yaml config/long_stage_t1000_after_t300.yaml
# A run stopped on the way (SIGTERM) checkpoints; the same command goes on from there.
engine:
  t_max: 1000
  snapshot_times: [0, 100, 200, 300, 1000]
