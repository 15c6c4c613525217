# The mid-h0.425 campaign's phi scan (reports/reproduction/README.md, "The campaign in
# mid-h0.425"): config/reproduction_phi_scan.yaml's cells (0.573, 0.58, 0.587 at F = 1e3-1e5,
# seeds 1 and 2, disordered starts) in the reading mid-h0.425, for claims (c) (Bagnold's alpha
# per phi at small F) and (d) (eta ~ (phi_c(F) - phi)^-b, with 0.593-0.614 from
# config/reproduction_mid-h0.425.yaml). Begun in the forty-fifth session. Run it in its own
# directory, to t = 100 first, its state kept in reports/reproduction/mid-h0.425/phi_scan_state:
#     snakemake --cores 2 --configfile config/reproduction_phi_scan_mid-h0.425.yaml config/first_stage_t100.yaml
# reports/reproduction/draw.py merges its runs with the campaign's into mid-h0.425/'s tables.
grid:
  phi: [0.573, 0.58, 0.587]
  study_force: [1000, 4000, 10000, 40000, 100000]
  seeds: [1, 2]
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
  timeseries: {study_force: 40000, phi: [0.573, 0.58, 0.587]}
  sections: {phi: 0.58, study_force: 40000, seed: 1, start: disordered}
  phi_scan_study_force: 40000
