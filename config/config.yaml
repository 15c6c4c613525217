# The small default sweep: an 8 x 7 x 8 box (ly = 7 holds 8 close-packed rows, so the
# ordered start is a true crystal) and short runs, on 2 cores in minutes. F is the force on
# this box's plate: the shear stress F / (lx ly) is 256/56 = 4.6 times the study's box at equal F.
# It shows flowing and jammed cells and the protocol dependence of an ordered start;
# config/paper.yaml is the study's grid. Every key: workflow/schemas/config.schema.yaml.
grid:
  phi: [0.58, 0.62, 0.65, 0.68]
  study_force: [1000, 4000, 16000, 40000]
  seeds: [1, 2]
  ordered_starts:
    phi: [0.65, 0.68]
    study_force: [1000, 40000]
engine:
  lx: 8
  ly: 7
  lz: 8
  t_max: 10
  sample_every: 0.05
  profile_every: 1.0
  snapshot_times: [0, 5, 10]
  checkpoint_every: 2.5
regimes:
  jam_velocity: 0.05
  order_psi6: 0.7
  final_window: 0.5
  smooth: 5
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
  timeseries: {study_force: 4000, phi: [0.58, 0.65, 0.68]}
  sections: {phi: 0.68, study_force: 40000, seed: 1, start: ordered}
  phi_scan_study_force: 40000
