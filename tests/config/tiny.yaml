# The smallest sweep that exercises every rule: CI's end-to-end run.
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
fits:
  bagnold_max_force: 2000
  phi_min: 0.4
  phi_max: 0.7
  bootstrap: 20
figures:
  timeseries: {force: 2000, phi: [0.5, 0.55, 0.6]}
  sections: {phi: 0.6, force: 2000, seed: 1, start: ordered}
  phi_scan_force: 2000
