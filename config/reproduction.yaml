# The reproduction campaign (reports/reproduction/README.md): the study's box and Fig. 1 cells
# in the reading the second screening chose (mid-h0.35: at F = 4e4, 2 seeds, t = 200, 0.593
# flows disordered and stays so, 0.608 flows, 0.614 arrests; reports/screening_F4e4_t200), at
# the study's F = 4e4 and 1e5 and two smaller forces, two seeds, and the ordered start in every
# cell: where the disordered one arrests (the study's claim g) and, over phi and F, for the
# ordered flow's own law (claim c: eta ~ F^0.5, nearly independent of phi). The first
# campaign, in dense-h0.475, is config/reproduction_dense-h0.475.yaml.
#
# It spans sessions. t_max is raised in stages (100, 200, 1000, 2000), each stage one command in
# the campaign's own directory:
#     snakemake --cores 2 --configfile config/reproduction.yaml
# which extends every run from its end state (bit for bit one longer run) and redraws the
# tables and figures; add the stage's end to snapshot_times at the same time. One run can be
# taken ahead by asking for its file. A flowing run takes 3-20 min per 100 t on one core of
# this project's machine (1.6-3.2 s per t in the third session, 11.6 s in the fourth). The campaign's
# state goes from one session's machine to the next through reports/reproduction/state.py.
# The phi scan below 0.593 is config/reproduction_phi_scan.yaml (its own directory). 0.608 at
# F = 4e4, the study's delayed jump, first had two more seeds (extra_seeds): the seeds' walls
# shift phi_c by a few thousandths, and there that moves eta by tens of percent. Now every
# disordered cell has them: the shifts fitted before them said which seeds' walls let each cell
# flow, and how fast (a test of the fit, reports/reproduction/README.md). Seeds 5-30 there
# are more pairs of walls watched for the jump (to t = 1000 and on: the long_stage overlays;
# 8 and 9 from the thirty-sixth session, 10 and 11 from the thirty-seventh, 12-14 from the
# thirty-eighth, 15-18 from the thirty-ninth, 19-30 queued in the fortieth), to compare this
# reading's share with mid-h0.425's: the test at 30 seeds of each, in the report.
# 0.593 at F = 1000, the study's smallest force, is Bagnold's alpha at small F beside the phi
# scan's (the fifteenth session). 0.619 (the study's densest phi) and 0.624 at F = 1e5 are
# claim (e)'s cells at the distances from this reading's phi_c(1e5) = 0.629 at which the
# study's eta drops as it orders (the sixteenth session); 0.627 there (seeds 1-7) and
# seeds 5-7 of 0.624 ask whether more of the walls order as phi grows (the seventeenth session).
# 0.621 for seeds 2 and 3, the two pairs of walls that order at 0.624, asks whether the same
# walls order a little further from phi_c (the eighteenth session); seeds 1 and 4-6 there, whose
# walls leave 0.621 as far from their own phi_c as seed 2's (0.0067-0.0083), whether the gap
# picks the walls that order (the nineteenth). Seeds 8, 9 and 16 at 0.619
# are walls never run before, their shifts of phi_c predicted from the room their plates leave
# (reports/reproduction/walls.py) and their eta with them before they ran.
grid:
  phi: [0.593, 0.608, 0.614]
  study_force: [4000, 10000, 40000, 100000]
  seeds: [1, 2]
  ordered_starts:
    phi: [0.593, 0.608, 0.614]
    study_force: [4000, 10000, 40000, 100000]
  extra_seeds:
    - {phi: [0.593, 0.608, 0.614], study_force: [4000, 10000, 40000, 100000], seeds: [3, 4]}
    - {phi: [0.608], study_force: [40000], seeds: [5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17,
                                                18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30]}
    - {phi: [0.593], study_force: [1000], seeds: [1, 2]}
    - {phi: [0.619, 0.624, 0.627], study_force: [100000], seeds: [1, 2, 3]}
    - {phi: [0.624, 0.627], study_force: [100000], seeds: [4, 5, 6, 7]}
    - {phi: [0.621], study_force: [100000], seeds: [1, 2, 3, 4, 5, 6]}
    - {phi: [0.619], study_force: [100000], seeds: [8, 9, 16]}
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
  timeseries: {study_force: 40000, phi: [0.593, 0.608, 0.614]}
  sections: {phi: 0.608, study_force: 40000, seed: 1, start: disordered}
  phi_scan_study_force: 40000
