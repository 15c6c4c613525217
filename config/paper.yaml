# The study's grid: 16 x 16 x 8, runs to t = 8000, 10 seeds, phi over the study's range
# (0.573-0.619) and beyond it to 0.68 (where the default reading's regimes fall, and where the
# ordered starts are tried), F over two decades including 4e4 and 1e5, and ordered starts in
# the dense part. The plates are the reading calibrated against the study's Fig. 1
# (reports/screening_F4e4_t200, reports/reproduction); disordered starts that arrest stop early (regimes.arrest_time).
# About 1100 runs of up to 8e7 steps: a cluster job (workflow/profiles/slurm).
grid:
  phi: [0.573, 0.58, 0.587, 0.593, 0.6, 0.608, 0.614, 0.619, 0.63, 0.64, 0.65, 0.66, 0.67, 0.68]
  study_force: [1000, 4000, 10000, 40000, 100000]
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  ordered_starts:
    phi: [0.614, 0.619, 0.63, 0.64, 0.65, 0.66, 0.67, 0.68]
    study_force: [1000, 4000, 10000, 40000, 100000]
engine:
  reading: mid-h0.35    # the plates (docs/model.md): the reading calibrated against the study's Fig. 1
  lx: 16
  ly: 16
  lz: 8
  t_max: 8000
  sample_every: 1.0
  profile_every: 100.0
  snapshot_times: [0, 400, 800, 4000, 8000]
  checkpoint_every: 50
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
