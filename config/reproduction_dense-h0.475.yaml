# The first reproduction campaign (reports/reproduction/dense-h0.475/README.md): the study's
# box and Fig. 1 cells in the reading the first screening chose (dense-h0.475: at F = 4e4 and
# t = 40, 0.593 and 0.608 flow and 0.614 arrests, reports/screening_F4e4_t40), at the study's
# F = 4e4 and 1e5 and two smaller forces, two seeds, and the ordered start where the
# disordered one arrests (the study's claim g). In it 0.593 orders, where the study's stays
# disordered; the second screening (reports/screening_F4e4_t200) found readings that keep
# it disordered, and config/reproduction.yaml is now the campaign in one of them. This one is
# kept to finish what it started (stage 1000) and as the record of that reading.
#
# t_max is raised in stages (200, 1000, 2000), each stage one command in its own directory:
#     snakemake --cores 2 --configfile config/reproduction_dense-h0.475.yaml
# which extends every run from its end state (bit for bit one longer run) and redraws the
# tables and figures; add the stage's end to snapshot_times at the same time. One run can be
# taken ahead by asking for its file. A flowing run takes about 1 hour per 1000 t on one core.
grid:
  phi: [0.593, 0.608, 0.614]
  study_force: [4000, 10000, 40000, 100000]
  seeds: [1, 2]
  ordered_starts:
    phi: [0.614]
    study_force: [40000]
engine:
  reading: dense-h0.475
  lx: 16
  ly: 16
  lz: 8
  t_max: 1000
  sample_every: 0.5
  profile_every: 20.0
  snapshot_times: [0, 100, 200, 500, 1000]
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
  sections: {phi: 0.608, study_force: 40000, seed: 2, start: disordered}
  phi_scan_study_force: 40000
