# The small default sweep: on 2 cores in about 5 minutes, the study's physics from stationary
# data. Its forces are the study's (`study_force`: the force on the study's 16 x 16 plate at
# the same shear stress), so this 8 x 8 x 8 box, a quarter of the study's plate, runs at the
# study's stresses; and its plate mass is the study's per area (300 m on 16 x 16 is 75 m on
# 8 x 8), so the plate answers as fast as the study's. Like the study's 16 x 16, 8 x 8 is
# incommensurate with close-packed rows (an 8 x 7 box, which holds 8 rows, crystallised at
# phi = 0.62). One seed and t = 80: the small forces need that long to settle, and the 6
# minute budget then leaves one run per cell. What it shows: reports/default/README.md.
# Every key: workflow/schemas/config.schema.yaml.
grid:
  phi: [0.58, 0.61, 0.635, 0.655]
  study_force: [4000, 16000, 40000]
  seeds: [1]
  ordered_starts:
    phi: [0.655]
    study_force: [16000]
engine:
  lx: 8
  ly: 8
  lz: 8
  plate_mass: 75
  t_max: 80
  sample_every: 0.05
  profile_every: 2.0
  snapshot_times: [0, 40, 80]
  checkpoint_every: 10
regimes:
  jam_velocity: 0.05
  order_psi6: 0.65
  final_window: 0.5
  smooth: 100
  arrest_time: 2
  arrest_kinetic_energy: 0.001
stationarity:
  min_independent: 20
  min_fraction: 0.25
  max_drift: 3
fits:
  bagnold_max_study_force: 16000
  phi_min: 0.55
  phi_max: 0.7
figures:
  timeseries: {study_force: 16000, phi: [0.58, 0.635, 0.655]}
  sections: {phi: 0.635, study_force: 16000, seed: 1, start: disordered}
  phi_scan_study_force: 40000
