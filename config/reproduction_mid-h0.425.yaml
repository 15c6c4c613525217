# The second reading's campaign (reports/reproduction/README.md, "The campaign in mid-h0.425"):
# the same cells as config/reproduction.yaml's grid, in the third screening's reading
# mid-h0.425 (a_p = 1.25, h = -0.425 d; reports/screening_F4e4_t200). It meets the calibration's
# two ends as mid-h0.35 does, and there 0.608 at F = 4e4 jumps to ordered flow in 11 seeds of
# 30 against mid-h0.35's 0 of 30 (claim a's test, read in the forty-fourth session): whether
# the other claims (c ordered branch, d, e, f, g) come out as in mid-h0.35 with walls that
# bring the jump is what this campaign asks. Begun in the forty-fourth session.
#
# Stages as the first campaign's, each one command in the campaign's own directory:
#     snakemake --cores 2 --configfile config/reproduction_mid-h0.425.yaml config/first_stage_t100.yaml
# (t = 100), then the same without the overlay (t = 200); the state goes from one session's
# machine to the next through reports/reproduction/state.py and mid-h0.425/state.
# 0.617, 0.619 and 0.622 at F = 1e5 (seeds 1 and 2) are claim (e)'s corner at this reading's
# own phi_c(1e5) = 0.627: mid-h0.35's 0.619, 0.621 and 0.624 moved down by the 0.0022 between
# the two readings' phi_c(1e5) over the same seeds (the forty-sixth session; each to t = 300,
# config/long_stage_t300.yaml, their eta predicted before they ran: predictions_F1e5.csv).
grid:
  phi: [0.593, 0.608, 0.614]
  study_force: [4000, 10000, 40000, 100000]
  seeds: [1, 2]
  ordered_starts:
    phi: [0.593, 0.608, 0.614]
    study_force: [4000, 10000, 40000, 100000]
  extra_seeds:
    - {phi: [0.617, 0.619, 0.622], study_force: [100000], seeds: [1, 2]}
engine:
  reading: mid-h0.425
  lx: 16
  ly: 16
  lz: 8
  t_max: 200
  sample_every: 0.5
  profile_every: 20.0
  snapshot_times: [0, 100, 200]
  checkpoint_every: 10
regimes:
  jam_velocity: 0.05
  order_psi6: 0.65
  final_window: 0.5
  smooth: 20
  arrest_time: 20
  arrest_kinetic_energy: 0.001
stationarity:
  min_independent: 20
  min_fraction: 0.25
  max_drift: 3
fits:
  bagnold_max_study_force: 10000
  phi_min: 0.57
  phi_max: 0.7
figures:
  timeseries: {study_force: 40000, phi: [0.593, 0.608, 0.614]}
  sections: {phi: 0.608, study_force: 40000, seed: 1, start: disordered}
  phi_scan_study_force: 40000
