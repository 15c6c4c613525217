# An overlay, not a config of its own: given after a campaign's config, it runs a stage to
# t = 100 only, as every new cell of a campaign takes first (reports/reproduction/README.md):
#     snakemake --cores 1 results/runs/ordered/phi0.614_F40000_seed2.nc \
#         --configfile config/reproduction.yaml config/first_stage_t100.yaml
# Later stages leave it out and go on to the campaign config's own t_max.
engine:
  t_max: 100
  snapshot_times: [0, 100]
