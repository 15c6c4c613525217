# The smallest sweep that exercises every rule: CI's end-to-end run. Its forces are on this
# 5 x 5 box's plate; fits and figures quote the study's force at the same stress (x 256/25).
grid:
  phi: [0.5, 0.55, 0.6]
  force: [500, 2000]
  seeds: [1, 2]
  ordered_starts:
    phi: [0.6]
    force: [2000]
engine:
  lx: 5
  ly: 5
  lz: 5
  t_max: 0.5
  sample_every: 0.02
  profile_every: 0.1
  snapshot_times: [0, 0.5]
  checkpoint_every: 0.25
regimes:
  jam_velocity: 0.05
  order_psi6: 0.7
  final_window: 0.5
  smooth: 3
  arrest_time: 0.2
  arrest_kinetic_energy: 0.001
stationarity:
  min_independent: 5
fits:
  bagnold_max_study_force: 20480
  phi_min: 0.4
  phi_max: 0.7
figures:
  timeseries: {study_force: 20480, phi: [0.5, 0.55, 0.6]}
  sections: {phi: 0.6, study_force: 20480, seed: 1, start: ordered}
  phi_scan_study_force: 20480
