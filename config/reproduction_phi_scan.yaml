# The reproduction campaign's phi scan (reports/reproduction/README.md, claims c and d): the
# study's packing fractions below 0.593 (its range starts at 0.573), where disordered flow at
# small F gives Bagnold's exponent per phi and, with 0.593 from config/reproduction.yaml, the
# divergence eta ~ (phi_c(F) - phi)^-b at each force. Same box, reading (mid-h0.35) and
# analysis as config/reproduction.yaml; seed 1 first, then seed 2 (a second set of walls:
# each seed's plates are the same in every cell). Run it in its own directory (its results/
# apart from the main campaign's), raising t_max in stages like the main campaign (100, 200, 1000), its
# state kept in reports/reproduction/mid-h0.35/phi_scan_state (reports/reproduction/state.py):
#     snakemake --cores 2 --configfile config/reproduction_phi_scan.yaml
# reports/reproduction/draw.py merges both directories' runs into the report's tables.
# F = 1000, the study's smallest force, came last (the fifteenth session): where alpha -> 1/2
# should show, if anywhere.
grid:
  phi: [0.573, 0.58, 0.587]
  study_force: [1000, 4000, 10000, 40000, 100000]
  seeds: [1, 2]
engine:
  reading: mid-h0.35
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
  timeseries: {study_force: 40000, phi: [0.573, 0.58, 0.587]}
  sections: {phi: 0.58, study_force: 40000, seed: 1, start: disordered}
  phi_scan_study_force: 40000
