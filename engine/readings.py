"""Named readings of what the study leaves unstated about its plates (docs/model.md, "Box and
plates"): each a set of plate height h, bead area fraction a_p, height jitter and plate mass.
`--reading NAME` (config: `engine.reading`) starts from one; options given beside it win.

The study's own words: beads "at h = 1/2", an area fraction "high (large non-physical
overlaps are allowed)", "their mass is 300m". What each reading does to the regimes is
measured, not assumed: docs/model.md and reports/.
"""
from __future__ import annotations

READINGS = {
    # beads just outside the grains' volume, a_p = 0.6 (10 % of the box): the default
    "default": dict(plate_height=-0.5, plate_area_fraction=0.6, plate_jitter=0.25, plate_mass=300.0),
    # overlapping beads, the study's "high area fraction": arrest moves down by about 0.05 in phi
    "dense": dict(plate_height=-0.5, plate_area_fraction=1.5, plate_jitter=0.25, plate_mass=300.0),
    # dense plates 0.025 d further in: at F = 4e4 (2 seeds, t = 40) 0.593 and 0.608 flowed and 0.614
    # arrested, the ends of the study's Fig. 1 (reports/screening_F4e4_t40): the reproduction's reading
    "dense-h0.475": dict(plate_height=-0.475, plate_area_fraction=1.5, plate_jitter=0.25, plate_mass=300.0),
    # dense plates 0.05 d further in: at F = 4e4 (2 seeds, t = 40) 0.593 flowed, 0.608 arrested in
    # one seed of two, 0.614 in both
    "dense-h0.45": dict(plate_height=-0.45, plate_area_fraction=1.5, plate_jitter=0.25, plate_mass=300.0),
    # plates denser than `default` (a_p = 1.0 against 0.6) and 0.15 d further in: at F = 4e4 (2 seeds,
    # t = 200) 0.593 flows disordered, 0.608 flows (v ~ 7) and 0.614 arrests, with no ordering at
    # 0.593 where the a_p = 1.5 readings order (reports/screening_F4e4_t200)
    "mid-h0.35": dict(plate_height=-0.35, plate_area_fraction=1.0, plate_jitter=0.25, plate_mass=300.0),
    # between `mid-h0.35` and the a_p = 1.5 readings, at the outermost height where 0.614 arrests
    # (probes at F = 4e4: flows at h = -0.45, arrests at -0.425 in 2 seeds): 0.593 flows disordered to
    # t = 1000 in 2 seeds; 0.608 jumps to ordered flow at t ~ 152-944 in 11 seeds of 30, the
    # others disordered to t = 1000; 0.611 arrests in 1 seed of 2 (reports/screening_F4e4_t200)
    "mid-h0.425": dict(plate_height=-0.425, plate_area_fraction=1.25, plate_jitter=0.25, plate_mass=300.0),
    # dense plates, rougher (heights jittered by 0.4 d): at F = 4e4 (2 seeds, t = 200) 0.593 flows
    # disordered, 0.608 flows slowly (v ~ 4-5), 0.614 arrests; layering in flow 3-6 times weaker
    "dense-rough": dict(plate_height=-0.5, plate_area_fraction=1.5, plate_jitter=0.4, plate_mass=300.0),
    # the text taken literally: beads centred at h = 1/2, 300 beads of mass m per 16 x 16 plate
    # (a_p = 300 (pi/4) / 256); random packs jam near phi = 0.50-0.55 there
    "literal": dict(plate_height=0.5, plate_area_fraction=300 * 0.7853981633974483 / 256.0, plate_jitter=0.25,
                    plate_mass=300.0),
}
