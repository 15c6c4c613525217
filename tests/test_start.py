"""Initial states: the right number of grains, relaxed below the overlap tolerance."""
import numpy as np
import pytest

from engine.observables import contact_stats, mean_psi6
from engine.params import ParameterError, Params
from engine.geometry import layered_positions, reachable_surface
from engine.start import PackingError, initial_state

SMALL = dict(lx=6.0, ly=6.0, lz=6.0)


@pytest.mark.parametrize("start", ["disordered", "ordered"])
def test_start_is_relaxed_and_has_n_grains(start):
    p = Params(phi=0.6, start=start, **SMALL).validate()
    model, state, info = initial_state(p)
    assert state.n_grains == round(0.6 * 6 ** 3 / (np.pi / 6)) == p.n_grains
    assert model.plates.n_bottom == model.plates.n_top == round(0.6 * 36 / (np.pi / 4))
    worst, *_ = contact_stats(state.position, state.bead_position, state.gg_start, state.gg_j, state.gb_start,
                              state.gb_b, p.lx, p.ly, p.wall_lo, p.wall_hi, True, 0.5, 0.5)
    assert worst == pytest.approx(info.relax_max_overlap)
    assert worst < p.overlap_tol
    assert np.all(state.velocity == 0) and np.all(state.omega == 0)
    assert np.all((state.position[:, 2] > p.wall_lo + 0.5 - p.overlap_tol)
                  & (state.position[:, 2] < p.wall_hi - 0.5 + p.overlap_tol))
    assert np.all((state.position[:, :2] >= 0) & (state.position[:, :2] < [p.lx, p.ly]))


def test_ordered_start_is_layered_crystal_and_disordered_is_not():
    p = Params(phi=0.58, lx=6.0, ly=5.2, lz=6.0)         # ly holds 6 close-packed rows
    _, ordered, _ = initial_state(Params(**{**p.__dict__, "start": "ordered"}))
    _, disordered, _ = initial_state(p)
    # (the relaxation against the rough plates, and the vacancies, cost the crystal some order)
    assert mean_psi6(ordered.position, p.lx, p.ly) > 0.8
    assert mean_psi6(disordered.position, p.lx, p.ly) < 0.65


def test_unpackable_phi_stops_with_a_clear_error():
    p = Params(phi=0.72, relax_max_iter=2000, **SMALL)
    with pytest.raises(PackingError, match=r"phi = 0.72.*largest overlap .* above overlap_tol = 0.01"):
        initial_state(p)


def test_defaults_are_model_md():
    """Every default is docs/model.md's number (the [choice] values included)."""
    p = Params()
    assert (p.k_n, p.gamma_n, p.k_t, p.mu, p.dt) == (2e5, 50.0, 5.7e4, 0.1, 1e-4)
    assert (p.lx, p.ly, p.lz) == (16.0, 16.0, 8.0)
    assert (p.plate_mass, p.plate_area_fraction, p.plate_height, p.plate_jitter) == (300.0, 0.6, -0.5, 0.25)
    assert p.overlap_tol == 1e-2
    assert (p.wall_lo, p.wall_hi) == (-1.0, 9.0)              # h - 1/2 and lz - h + 1/2
    assert p.n_beads_per_plate == round(0.6 * 256 / (np.pi / 4))
    assert p.plate_volume / (16 * 16 * 8) == pytest.approx(0.10, abs=0.005)   # "10 % of the box"
    assert p.phi_prime == pytest.approx(p.n_grains * np.pi / 6 / (16 * 16 * 8 - p.plate_volume))
    assert p.collision_time == pytest.approx(4.971e-3, rel=1e-3)
    assert p.shear_stress == p.force / 256


def test_a_named_reading_sets_the_plates_and_given_values_win(tmp_path):
    from engine.cli import main, parse_args
    from engine.readings import READINGS
    dense = Params.from_reading("dense").validate()
    assert (dense.plate_area_fraction, dense.plate_height, dense.reading) == (1.5, -0.5, "dense")
    assert Params.from_reading("dense", plate_height=-0.45).plate_height == -0.45
    literal = Params.from_reading("literal")
    assert literal.n_beads_per_plate == 300 and literal.plate_height == 0.5       # 300 beads per 16 x 16 plate
    args = parse_args(["run", "--out", "x.nc", "--plate-height", "-0.45", "--reading", "dense"])
    assert (args.plate_area_fraction, args.plate_height, args.reading) == (1.5, -0.45, "dense")
    assert parse_args(["run", "--out", "x.nc"]).plate_area_fraction == READINGS["default"]["plate_area_fraction"]
    with pytest.raises(ParameterError, match="reading"):
        Params.from_reading("thick")
    with pytest.raises(SystemExit):
        parse_args(["run", "--out", "x.nc", "--reading", "thick"])
    assert main(["run", "--out", str(tmp_path / "r.nc"), "--reading", "literal", "--lx", "4", "--ly", "4", "--lz", "4",
                 "--phi", "0.3", "--t-max", "0.05", "--quiet"]) == 0


def test_start_temperature_gives_maxwell_velocities_with_no_drift():
    p = Params(phi=0.6, start_temperature=2.0, **SMALL).validate()
    _, state, _ = initial_state(p)
    v = state.velocity
    assert np.allclose(v.mean(axis=0), 0.0, atol=1e-12)
    assert np.var(v) == pytest.approx(2.0, rel=0.1)          # 3 x 206 components
    assert np.all(state.omega == 0)
    with pytest.raises(ParameterError, match="start_temperature"):
        Params(start_temperature=-1.0).validate()


def test_ordered_start_in_the_studys_box_is_a_crystal_with_few_vacancies():
    """The fewest planes that hold N: at phi = 0.614 with the dense plates, 9 planes of 288
    sites for 2402 grains (7 % vacancies). Ten planes, as many as fit touching, left 17 % empty,
    and the relaxed start was no crystal (psi6 = 0.63)."""
    p = Params.from_reading("dense-h0.475", phi=0.614, start="ordered").validate()
    sites = layered_positions(p, np.random.default_rng(1))
    assert len(sites) == p.n_grains == 2402 and np.unique(sites[:, 2]).size == 9
    _, state, _ = initial_state(p)
    assert mean_psi6(state.position, p.lx, p.ly) > 0.9


def test_docs_model_md_lists_every_reading_with_its_values():
    """docs/model.md's table of readings: every named reading, with h, a_p, jitter and M as
    engine/readings.py has them."""
    import re
    from fractions import Fraction

    from conftest import ROOT
    from engine.readings import READINGS
    rows = {m[0]: m[1:] for m in re.findall(r"^  \| `([\w.-]+)` \| ([^|]+) \| ([^|]+) \| ([^|]+) \| ([^|]+) \|",
                                             (ROOT / "docs" / "model.md").read_text(), re.M)}
    assert list(rows) == list(READINGS)
    for name, values in READINGS.items():
        h, a_p, jitter, mass = (float(Fraction(v.strip())) for v in rows[name])
        assert h == values["plate_height"] and jitter == values["plate_jitter"] and mass == values["plate_mass"]
        assert a_p == pytest.approx(values["plate_area_fraction"], abs=5e-4), name


def test_a_start_that_cages_a_grain_under_the_beads_goes_again_without_them():
    """Dense plates far in (a_p = 1.25, h = -0.425) at phi = 0.608, seed 1: the random start's
    overlaps pushed a grain below a bead's centre in stage 1, the bead held it against the wall
    (stage 1 stuck at a largest overlap of 0.48 d) and the pack failed. Relaxed first without the
    beads, it packs, with every grain above its backstop's reach."""
    p = Params.from_reading("dense", plate_area_fraction=1.25, plate_height=-0.425, phi=0.608, seed=1).validate()
    model, state, info = initial_state(p)
    assert info.relaxed_without_beads_first
    assert info.relax_max_overlap < p.overlap_tol
    assert np.all((state.position[:, 2] > p.wall_lo + 0.5 - p.overlap_tol)
                  & (state.position[:, 2] < p.wall_hi - 0.5 + p.overlap_tol))
    # a start whose first stage passes goes the old way
    assert not initial_state(Params(phi=0.6, **SMALL).validate())[2].relaxed_without_beads_first


def test_a_grains_reach_on_a_plate_is_the_highest_contact_over_the_beads_across_the_period():
    beads = np.array([[2.0, 3.0, 0.1], [0.0, 0.0, 0.0], [2.5, 3.0, -0.2]])
    s = reachable_surface(beads, 4.0, 4.0, backstop=-0.3, from_above=True, step=0.1)
    assert s.shape == (40, 40)
    assert s[20, 30] == pytest.approx(1.1)                                   # on top of a bead
    assert s[26, 30] == pytest.approx(max(0.1 + 0.8, -0.2 + np.sqrt(1 - 0.01)))   # the higher of two beads
    assert s[38, 0] == pytest.approx(np.sqrt(1 - 0.04))                       # across the periodic edge
    assert s[10, 10] == pytest.approx(-0.3)                                   # no bead near: the backstop
    top = reachable_surface(np.array([[2.0, 3.0, 7.9]]), 4.0, 4.0, backstop=8.3, from_above=False, step=0.1)
    assert top[20, 30] == pytest.approx(6.9) and top[10, 10] == pytest.approx(8.3)
