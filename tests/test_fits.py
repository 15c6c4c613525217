"""The fits recover known exponents and phi_c from synthetic cells with known errors, use
stationary cells only, and say what they left out."""
import math

import numpy as np
import pandas as pd
import pytest

from engine.analysis.fits import (arrest_band, fit_all, fit_bagnold, fit_bagnold_seeded, fit_divergence,
                                  fit_divergence_shifted, fit_each_seed, fit_ordered, fits_table, predicted_by_band,
                                  shift_predictions)
from engine.analysis.merge import flow_table, merge_runs
from engine.analysis.ordering import risk_set_test
from engine.analysis.regimes import Thresholds
from conftest import report_tool
from test_merge import _fake_run


def _cells(eta_of, phis, forces, rel_err=0.03, regime="disordered", start="disordered", seed=1, stationary=True):
    """One row per (phi, F): eta scattered by its own stated relative error."""
    rng = np.random.default_rng(seed)
    rows = []
    for phi in phis:
        for f in forces:
            eta = eta_of(phi, f) * np.exp(rng.normal(0, rel_err))
            rows.append(dict(start=start, phi=phi, study_force=f, n_ok=2, n_jammed=0, regime=regime,
                             stationary=stationary, eta_mean=eta, eta_sem=rel_err * eta))
    return pd.DataFrame(rows)


def test_bagnold_exponent_recovered_within_its_error():
    cells = _cells(lambda phi, f: 3.0 * f ** 0.5 / (0.7 - phi), [0.58, 0.6], [1e3, 4e3, 1e4, 4e4])
    for fit in fit_bagnold(cells, max_force=4e4):
        assert fit["status"] == "ok" and fit["n_cells"] == 4 and fit["left_out"] == {}
        assert fit["alpha"] == pytest.approx(0.5, abs=3 * fit["alpha_err"])
        assert 0.005 < fit["alpha_err"] < 0.05


def test_the_fit_error_follows_the_cells_errors():
    """Ten times the error per cell, ten times the error of alpha (on the same scatter)."""
    exact = _cells(lambda phi, f: f ** 0.5, [0.6], [1e3, 4e3, 1e4, 4e4], rel_err=0.0)
    errs = []
    for rel in (0.01, 0.1):
        cells = exact.assign(eta_sem=rel * exact.eta_mean)
        errs.append(fit_bagnold(cells, 4e4)[0]["alpha_err"])
    assert errs[1] == pytest.approx(10 * errs[0], rel=1e-6)


def test_a_weighted_fit_trusts_the_precise_cells():
    """Two precise cells on F^0.5 and one imprecise outlier: alpha stays near 0.5."""
    cells = _cells(lambda phi, f: f ** 0.5, [0.6], [1e3, 1e4, 1e5], rel_err=0.0)
    cells.loc[2, "eta_mean"] *= 3.0
    cells["eta_sem"] = cells.eta_mean * np.array([0.01, 0.01, 2.0])
    assert fit_bagnold(cells, 1e5)[0]["alpha"] == pytest.approx(0.5, abs=0.03)


def test_transient_and_jammed_cells_are_left_out_and_counted():
    cells = _cells(lambda phi, f: f ** 0.5, [0.6], [1e3, 4e3, 1e4, 4e4])
    cells.loc[0, "stationary"] = False
    cells.loc[1, "eta_mean"] *= 100.0                 # a jammed cell's number must not count
    cells.loc[1, "regime"] = "jammed"
    fit = fit_bagnold(cells, 4e4)[0]
    assert fit["n_cells"] == 2 and fit["left_out"] == {"transient": 1, "jammed": 1}
    assert fit["alpha"] == pytest.approx(0.5, abs=0.1)
    table = fits_table({"bagnold": [fit], "divergence": fit_divergence(cells, 0.5, 0.7), "ordered": fit_ordered(cells)})
    assert table.left_out[0] == "1 jammed, 1 transient"
    assert table.dof[0] == 0                          # two cells, two parameters: the fit is exact


def _grid_runs(tmp_path, eta_of: dict):
    """merge_runs' per-run table of disordered starts, one run per (seed, phi, F) -> eta of
    eta_of (0: an arrested run), each with its own small error (a wobble of 0.2 % in v_shear)."""
    wobble = 1 + 0.002 * np.sin(np.linspace(0, 60, 201))
    cells, paths = [], []
    for (seed, phi, force), eta in eta_of.items():
        p = tmp_path / f"phi{phi}_F{force:g}_s{seed}.nc"
        _fake_run(p, force / eta * wobble if eta > 0 else 0.0, force=force)
        cells.append(dict(start="disordered", phi=f"{phi:.3f}", force=f"{force:g}", seed=str(seed)))
        paths.append(str(p))
    return merge_runs(cells, paths, Thresholds(), plate_area=256.0)[1]


def _bagnold_runs(tmp_path, amplitude, forces=(1e3, 4e3, 1e4), phi=0.59):
    """Runs of eta = amplitude[seed, F] F^0.4 at one phi (_grid_runs)."""
    return _grid_runs(tmp_path, {(seed, phi, force): a * force ** 0.4 for (seed, force), a in amplitude.items()
                                 if force in forces})


def test_the_seed_amplitude_fit_knows_alpha_where_the_seeds_walls_scatter_eta(tmp_path):
    """Three seeds' walls scale eta by 0.8, 1 and 1.25 at every F (alpha 0.4 in each); a fourth
    seed ran at one force only. The pooled cells carry the seeds' 22 % spread as a floor on
    every cell; with one amplitude per seed, alpha comes back to 1e-3 with an error 20 times
    smaller, and the one-force seed is left out and counted."""
    forces = (1e3, 4e3, 1e4)
    amplitude = {(seed, f): a for seed, a in {1: 0.8, 2: 1.0, 3: 1.25}.items() for f in forces}
    amplitude[(4, 1e4)] = 1.1
    runs = _bagnold_runs(tmp_path, amplitude, forces)
    fits = {"bagnold_max_study_force": 1e4, "phi_min": 0.5, "phi_max": 0.7}
    seeded = fit_bagnold_seeded(runs, fits["bagnold_max_study_force"])[0]
    assert seeded["status"] == "ok" and seeded["n_seeds"] == 3 and seeded["n_cells"] == 9
    assert seeded["left_out"] == {"seed at one force only": 1}
    assert seeded["alpha"] == pytest.approx(0.4, abs=1e-3) and seeded["alpha_sd"] < 1e-3
    assert [s["log_C"] for s in seeded["seeds"]] == pytest.approx(np.log([0.8, 1.0, 1.25]), abs=0.01)
    pooled = fit_bagnold(flow_table(runs), fits["bagnold_max_study_force"])[0]
    assert seeded["alpha_err"] < pooled["alpha_err"] / 20
    table = fits_table(fit_all(flow_table(runs), fits, runs)).set_index("quantity")
    assert table.loc["alpha, seed amplitudes (eta ~ C_seed F^alpha)", "value"] == pytest.approx(seeded["alpha"])


def test_the_seed_amplitude_fit_carries_the_seeds_own_alphas_into_its_error(tmp_path):
    """Seed 2's walls steepen its eta(F) (alpha 0.43 against seed 1's 0.4): the seeds' alphas
    differ far beyond the runs' own errors, and alpha_err is their mean's, alpha_sd / sqrt(2),
    not the Birge-scaled fit error, which spreads the difference over three degrees of freedom
    and comes out smaller."""
    forces = (1e3, 4e3, 1e4)
    amplitude = {(1, f): 1.0 for f in forces} | {(2, f): (f / 1e3) ** 0.03 for f in forces}
    seeded = fit_bagnold_seeded(_bagnold_runs(tmp_path, amplitude, forces), 1e4)[0]
    assert seeded["alpha"] == pytest.approx(0.415, abs=2e-3)
    assert seeded["alpha_sd"] == pytest.approx(0.03 / math.sqrt(2), rel=0.05)
    assert seeded["alpha_err"] == pytest.approx(seeded["alpha_sd"] / math.sqrt(2))
    assert seeded["alpha_err_fit"] < seeded["alpha_err"] / 1.5


def test_joint_divergence_fit_recovers_b_and_phi_c():
    phi_c = {1e3: 0.63, 1e4: 0.645, 1e5: 0.66}
    eta_of = lambda phi, f: 2.0 * f ** 0.5 * (phi_c[f] - phi) ** -0.8
    cells = _cells(eta_of, [0.56, 0.58, 0.59, 0.6, 0.61, 0.62], list(phi_c), rel_err=0.02)
    fit = fit_divergence(cells, 0.55, 0.625)
    assert fit["status"] == "ok" and fit["n_cells"] == 18
    assert fit["b"] == pytest.approx(0.8, abs=3 * fit["b_err"])
    for c in fit["phi_c"]:
        assert c["phi_c"] == pytest.approx(phi_c[c["study_force"]], abs=3 * c["phi_c_err"])
        assert 0 < c["phi_c_err"] < 0.01


def test_fits_say_when_data_are_missing():
    cells = _cells(lambda phi, f: 1.0, [0.6], [1e3])
    assert fit_bagnold(cells, 1e4)[0]["status"].startswith("needs")
    assert fit_divergence(cells, 0.5, 0.7)["status"].startswith("needs")
    assert fit_ordered(cells)["status"].startswith("needs")


def test_ordered_flow_exponent():
    cells = _cells(lambda phi, f: 0.7 * f ** 0.5, [0.64, 0.66], [1e3, 1e4, 1e5], regime="ordered", start="ordered")
    fit = fit_ordered(cells)
    assert fit["alpha"] == pytest.approx(0.5, abs=3 * fit["alpha_err"]) and fit["n_cells"] == 6


def test_each_seeds_grid_is_fitted_alone(tmp_path):
    """Two seeds whose walls shift phi_c (0.62 and 0.63, b = 0.8 in both): fitted apart, each
    seed's grid gives back its own phi_c and b; pooled, phi_c falls between them."""
    phi_c, force = {1: 0.62, 2: 0.63}, 4e4
    runs = _grid_runs(tmp_path, {(seed, phi, force): 30.0 * (phi_c[seed] - phi) ** -0.8
                                 for seed in phi_c for phi in (0.57, 0.58, 0.59, 0.60)})
    fits = {"bagnold_max_study_force": 1e4, "phi_min": 0.5, "phi_max": 0.7}
    each = fit_each_seed(runs, fits)
    for seed, want in phi_c.items():
        mine = each[each.seed == seed].set_index("quantity")
        assert mine.loc["phi_c(F)", "value"] == pytest.approx(want, abs=1e-3)
        assert mine.loc["b (eta ~ (phi_c - phi)^-b)", "value"] == pytest.approx(0.8, abs=0.02)
        assert mine.loc["b (eta ~ (phi_c - phi)^-b)", "n_cells"] == 4
    pooled = fit_all(flow_table(runs), fits)["divergence"]["phi_c"][0]["phi_c"]
    assert phi_c[1] + 1e-3 < pooled < phi_c[2] - 1e-3


def _shifted_grid(tmp_path, grid, a=0.0):
    """Runs of a disordered start on eta = 30 (F / 1e4)^a (phi_c(F) + d_seed - phi)^-0.8; grid:
    (seed, phi, F) -> d_seed, a run at or above its own phi_c arrested. Returns merge_runs'
    per-run table."""
    phi_c = {1e4: 0.61, 4e4: 0.62}

    def eta(phi, force, shift):
        gap = phi_c[force] + shift - phi
        return 30.0 * (force / 1e4) ** a * gap ** -0.8 if gap > 0 else 0.0
    return _grid_runs(tmp_path, {(seed, phi, force): eta(phi, force, shift)
                                 for (seed, phi, force), shift in grid.items()}), phi_c


def test_the_seed_shift_fit_gives_back_each_seeds_walls(tmp_path):
    """Seeds 1 and 2 over a grid, seed 3 at one cell near phi_c; their walls shift phi_c by
    -0.003, 0 and +0.003 (mean 0). The fit gives back every shift, b and phi_c(F), and with
    the walls modelled it knows b far better than the pooled fit, whose one relative floor
    (large, from the cell near phi_c) it spreads over every cell."""
    shifts = {1: -0.003, 2: 0.0, 3: 0.003}
    grid = {(seed, phi, f): shifts[seed] for seed in (1, 2) for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    grid[(3, 0.60, 4e4)] = shifts[3]
    runs, phi_c = _shifted_grid(tmp_path, grid)
    fits = {"bagnold_max_study_force": 1e4, "phi_min": 0.5, "phi_max": 0.7}
    fit = fit_divergence_shifted(runs, fits["phi_min"], fits["phi_max"])
    assert fit["status"] == "ok" and fit["n_seeds"] == 3 and fit["n_cells"] == 17
    assert fit["b"] == pytest.approx(0.8, abs=0.01)
    for c in fit["phi_c"]:
        assert c["phi_c"] == pytest.approx(phi_c[c["study_force"]], abs=3e-4)
        assert c["phi_c_err"] == pytest.approx(math.hypot(c["phi_c_err_fit"], fit["shift_sd"] / math.sqrt(3)))
    for d in fit["shifts"]:
        assert d["shift"] == pytest.approx(shifts[d["seed"]], abs=3e-4)
    assert fit["shift_sd"] == pytest.approx(0.003, rel=0.1)
    assert [d["n_runs"] for d in fit["shifts"]] == [8, 8, 1]
    pooled = fit_divergence(flow_table(runs), fits["phi_min"], fits["phi_max"])
    assert fit["b_err"] < pooled["b_err"] / 5
    table = fits_table(fit_all(flow_table(runs), fits, runs)).set_index("quantity")
    assert table.loc["d_seed (the seed's shift of phi_c)", "seed"].tolist() == [1, 2, 3]
    assert table.loc["sd of d_seed", "value"] == pytest.approx(fit["shift_sd"])


def partly_arrested_grid(tmp_path):
    """Seeds 1 and 2 (walls shifting phi_c by -0.003 and +0.003) over 0.57-0.60 at F = 1e4 and
    4e4, and at 0.62 (F = 4e4), where seed 1's walls arrest (its phi_c 0.617) and seed 2's flow
    (0.623). Returns merge_runs' per-run table and phi_c(F)."""
    shifts = {1: -0.003, 2: 0.003}
    grid = {(seed, phi, f): shifts[seed] for seed in (1, 2) for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    grid[(1, 0.62, 4e4)], grid[(2, 0.62, 4e4)] = shifts[1], shifts[2]
    return _shifted_grid(tmp_path, grid)


def test_the_cell_fits_leave_out_a_cell_where_some_seeds_arrest(tmp_path):
    """At phi = 0.62 (F = 4e4) the cell's eta is seed 2's alone, far below what the seeds' mean
    walls give, so the pooled fits leave it out; the seed-shift fit, which knows seed 2's walls,
    keeps the run."""
    runs, phi_c = partly_arrested_grid(tmp_path)
    flows = flow_table(runs).set_index(["phi", "study_force"])
    assert flows.loc[(0.62, 4e4), "n_ok"] == 1 and flows.loc[(0.62, 4e4), "n_jammed"] == 1
    assert flows.loc[(0.60, 4e4), "n_jammed"] == 0
    fits = {"bagnold_max_study_force": 4e4, "phi_min": 0.5, "phi_max": 0.7}
    result = fit_all(flow_table(runs), fits, runs)
    pooled = result["divergence"]
    assert pooled["left_out"] == {"some seeds arrest": 1} and pooled["n_cells"] == 8
    assert pooled["b"] == pytest.approx(0.8, abs=0.05)
    for c in pooled["phi_c"]:
        assert c["phi_c"] == pytest.approx(phi_c[c["study_force"]], abs=2e-3)
    assert {b["phi"]: b["left_out"] for b in result["bagnold"]}[0.62] == {"some seeds arrest": 1}
    shifted = result["divergence_shifted"]
    assert [d["n_runs"] for d in shifted["shifts"]] == [8, 9]
    assert shifted["b"] == pytest.approx(0.8, abs=0.01)


def test_the_divergence_fits_give_bagnolds_exponent_at_a_fixed_distance_from_jamming(tmp_path):
    """eta = 30 (F / 1e4)^0.5 (phi_c(F) + d_seed - phi)^-0.8 with phi_c rising from 0.61 to 0.62:
    at fixed phi eta rises as F^0.08-0.37 (the gap to phi_c widens with F), but A(F) goes as
    F^0.5, and both divergence fits say so (the seed-shift fit to 1e-3; the pooled one within
    its floor-wide error), in fits.csv too."""
    shifts = {1: -0.003, 2: 0.003}
    grid = {(seed, phi, f): shifts[seed] for seed in (1, 2) for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    runs, _ = _shifted_grid(tmp_path, grid, a=0.5)
    fits = {"bagnold_max_study_force": 4e4, "phi_min": 0.5, "phi_max": 0.7}
    result = fit_all(flow_table(runs), fits, runs)
    shifted, pooled = result["divergence_shifted"], result["divergence"]
    assert shifted["a"] == pytest.approx(0.5, abs=1e-3) and 0 < shifted["a_err"] < 0.01
    assert pooled["a"] == pytest.approx(0.5, abs=3 * pooled["a_err"])
    assert max(b["alpha"] for b in result["bagnold_seeded"]) < 0.4        # at fixed phi
    table = fits_table(result).set_index("quantity")
    assert table.loc["a, seed shifts (A(F) ~ F^a)", "value"] == pytest.approx(shifted["a"])
    assert table.loc["a (A(F) ~ F^a)", "error"] == pytest.approx(pooled["a_err"])


def test_a_seed_shift_fit_predicts_the_runs_it_did_not_see(tmp_path):
    """Fitted on seeds 1 and 2 and one cell of seed 3, the fit predicts seed 3 elsewhere (its
    walls shift phi_c by +0.003): a flowing run's eta, and an arrest above seed 1's own phi_c."""
    shifts = {1: -0.003, 2: 0.0, 3: 0.003}
    grid = {(seed, phi, f): shifts[seed] for seed in (1, 2) for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    grid[(3, 0.60, 4e4)] = grid[(3, 0.59, 1e4)] = shifts[3]
    runs, phi_c = _shifted_grid(tmp_path, grid)
    unseen = (runs.seed == 3) & (runs.phi == 0.59)
    fit = fit_divergence_shifted(runs[~unseen], 0.5, 0.7)
    beyond = runs[unseen].assign(seed=1, phi=0.608, regime="jammed", eta=math.inf)   # seed 1's phi_c(1e4): 0.607
    ordered = runs[unseen].assign(seed=2, regime="ordered", eta=runs[unseen].eta / 4)  # faster, not disordered flow
    table = shift_predictions(fit, pd.concat([runs[unseen], beyond, ordered], ignore_index=True)).set_index("seed")
    assert table.loc[3, "predicted"] == "flows"
    assert table.loc[3, "own_phi_c"] == pytest.approx(phi_c[1e4] + 0.003, abs=3e-4)
    assert table.loc[3, "eta_predicted"] == pytest.approx(30.0 * (0.613 - 0.59) ** -0.8, rel=0.02)
    assert table.loc[3, "eta_ratio"] == pytest.approx(1.0, abs=0.02)
    assert table.loc[1, "predicted"] == "arrests" and math.isinf(table.loc[1, "eta_predicted"])
    assert math.isnan(table.loc[1, "eta_ratio"])
    assert table.loc[2, "predicted"] == "flows" and math.isnan(table.loc[2, "eta_ratio"])
    assert math.isnan(table.loc[2, "pull"]) and math.isfinite(table.loc[3, "pull"])


def test_a_seed_never_fitted_is_predicted_from_a_shift_given_for_its_walls(tmp_path):
    """Seed 3 left out of the fit altogether: given its shift from the fitted seeds' mean
    (+0.0045: seeds 1 and 2 shift by -0.003 and 0), known to 0.001, its runs are predicted as
    those of a fitted seed with that shift would be, and the shift's error widens the
    prediction's by b d_err / gap in quadrature; seeds given no shift are not predicted."""
    shifts = {1: -0.003, 2: 0.0, 3: 0.003}
    grid = {(seed, phi, f): shifts[seed] for seed in (1, 2) for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    grid[(3, 0.59, 1e4)] = shifts[3]
    runs, phi_c = _shifted_grid(tmp_path, grid)
    third = runs.seed == 3
    fit = fit_divergence_shifted(runs[~third], 0.5, 0.7)
    assert 3 not in [s["seed"] for s in fit["shifts"]]
    assert shift_predictions(fit, runs[third]).empty
    exact = shift_predictions(fit, runs[third], {3: (0.0045, 0.0)}).iloc[0]
    assert exact.own_phi_c == pytest.approx(phi_c[1e4] + 0.003, abs=3e-4)
    assert exact.eta_predicted == pytest.approx(30.0 * (0.613 - 0.59) ** -0.8, rel=0.02)
    assert exact.eta_ratio == pytest.approx(1.0, abs=0.02)
    unsure = shift_predictions(fit, runs[third], {3: (0.0045, 0.001)}).iloc[0]
    assert unsure.eta_predicted == exact.eta_predicted
    assert unsure.log_eta_err ** 2 == pytest.approx(exact.log_eta_err ** 2 + (fit["b"] * 0.001 / exact.gap) ** 2)


def test_which_walls_order_is_asked_of_each_runs_gap_to_its_own_phi_c(tmp_path, capsys):
    """reports/reproduction/predict_ordering.py walls: seeds 1 and 2 fitted (walls -0.003 and
    0, so +-0.0015 about their mean and phi_c(4e4) 0.6185); seeds 3 and 4 ordered, so never
    fitted, and take their shifts from WALLS.csv: seed 3 its plates' prediction, seed 4 the
    shift fitted there, not its prediction. Each disordered start of the band gets its gap to
    its own phi_c, the window marks those inside it, and a seed with no shift anywhere stops
    the tool."""
    grid = {(seed, phi, f): d for seed, d in {1: -0.003, 2: 0.0}.items()
            for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    runs, _ = _shifted_grid(tmp_path, grid)
    cell = runs[(runs.study_force == 4e4) & (runs.phi == 0.60) & (runs.seed == 1)]
    ordered = dict(regime="ordered", t_transition=5.0, stationary=False)   # within the flows watched (t = 10)
    runs = pd.concat([runs, cell.assign(seed=3, **ordered), cell.assign(seed=4, **ordered)], ignore_index=True)
    runs.to_csv(tmp_path / "runs.csv", index=False)
    pd.DataFrame(dict(seed=[3, 4], d_seed=[np.nan, 0.001], d_predicted=[0.0045, 0.009],
                      d_predicted_err=[0.001, 0.001])).to_csv(tmp_path / "walls.csv", index=False)
    (tmp_path / "config.yaml").write_text("fits: {phi_min: 0.5, phi_max: 0.7}\n")
    tool = report_tool("predict_ordering")
    args = [str(tmp_path / f) for f in ("config.yaml", "runs.csv", "walls.csv")] + [4e4, 0.595, 0.605]
    table = tool.walls(*args, 0.021, 0.03).set_index("seed")
    want = {1: 0.6185 - 0.0015, 2: 0.6185 + 0.0015, 3: 0.6185 + 0.0045, 4: 0.6185 + 0.001}
    for seed, own in want.items():
        assert table.loc[seed, "gap"] == pytest.approx(own - 0.60, abs=3e-4)
    assert table.in_window.to_dict() == {1: False, 2: False, 3: True, 4: False}
    out = capsys.readouterr().out
    assert "inside the window 0.021-0.03: 1 of 1 runs ordered" in out
    assert "outside the window 0.021-0.03: 1 of 3 runs ordered" in out and "2 orderings" in out
    assert "risk-set test of phi" not in out                         # one cell: phi picks nothing
    wide = tool.walls(*args[:4], 0.585, 0.605)                       # 0.59 and 0.60: phi is asked too
    test = risk_set_test(wide.watched, wide.regime == "ordered", wide.phi)
    assert sorted(set(wide.phi)) == [0.59, 0.60] and test["score"] > 0 and np.isfinite(test["z"])
    assert f"risk-set test of phi: 2 orderings, score {test['score']:+.4g}, z = {test['z']:+.2f}" in capsys.readouterr().out
    runs.assign(seed=runs.seed.replace(4, 5)).to_csv(tmp_path / "runs.csv", index=False)
    with pytest.raises(SystemExit, match=r"no shift for the seeds \[5\]"):
        tool.walls(*args)


def test_a_seed_shift_prediction_error_covers_the_runs_scatter(tmp_path):
    """Each run's eta scattered by 5 % (and said to be): over 100 such grids, the predictions
    for seed 3's runs at 0.58 and 0.60 (F = 4e4), which the fit did not see, scatter as the
    fit's covariance says, and the measured runs fall about them with pulls of unit spread;
    closer to phi_c the prediction is less sure."""
    shifts = {1: -0.003, 2: 0.0, 3: 0.003}
    grid = {(seed, phi, f): shifts[seed] for seed in (1, 2) for phi in (0.57, 0.58, 0.59, 0.60) for f in (1e4, 4e4)}
    grid.update({(3, phi, f): shifts[3] for phi in (0.58, 0.60) for f in (1e4, 4e4)})
    exact, _ = _shifted_grid(tmp_path, grid)
    unseen = ((exact.seed == 3) & (exact.study_force == 4e4)).to_numpy()
    rng = np.random.default_rng(7)
    predicted, fit_part, pulls = [], [], []
    for _ in range(100):
        runs = exact.assign(eta=exact.eta * np.exp(rng.normal(0, 0.05, len(exact))))
        runs = runs.assign(eta_sem=0.05 * runs.eta)
        fit = fit_divergence_shifted(runs[~unseen], 0.5, 0.7)
        table = shift_predictions(fit, runs[unseen]).set_index("phi")
        predicted.append(np.log(table.eta_predicted.to_numpy()))
        fit_part.append(np.sqrt(table.log_eta_err.to_numpy() ** 2 - fit["log_residual_sd"] ** 2))
        pulls.append(table.pull.to_numpy())
    predicted, fit_part, pulls = map(np.array, (predicted, fit_part, pulls))
    assert np.all(fit_part[:, 1] > 1.1 * fit_part[:, 0])             # 0.60 is nearer phi_c (gap 0.023, not 0.043)
    assert np.std(predicted, axis=0) == pytest.approx(np.mean(fit_part, axis=0), rel=0.25)
    assert np.std(pulls) == pytest.approx(1.0, abs=0.2)


def test_the_seed_shift_fit_needs_two_seeds(tmp_path):
    runs, _ = _shifted_grid(tmp_path, {(1, phi, 4e4): 0.0 for phi in (0.57, 0.58, 0.59)})
    fit = fit_divergence_shifted(runs, 0.5, 0.7)
    assert fit["status"] == "needs stationary disordered runs of >= 2 seeds, has 1"
    assert fit_divergence(flow_table(runs), 0.5, 0.7)["status"] == "ok"


def test_the_arrest_band_says_where_seen_runs_stopped_short_of_their_own_phi_c():
    """Seen runs arrest up to 0.0024 below their own phi_c and flow from 0.0036 (an ordered one
    flowed too, and one not yet run counts for neither): a run 0.0019 below arrests, 0.0030
    below is either, 0.0058 below flows, and above phi_c the model's arrest holds."""
    seen = pd.DataFrame({"gap": [-0.004, 0.0010, 0.0024, 0.0036, 0.0050, 0.0030, 0.0001],
                         "regime": ["jammed", "jammed", "jammed", "disordered", "ordered", None, "failed"]})
    band = arrest_band(seen)
    assert band == {"arrested_max_gap": 0.0024, "flowing_min_gap": 0.0036}
    assert [predicted_by_band(g, band) for g in (-0.001, 0.0019, 0.0030, 0.0058)] == [
        "arrests", "arrests", "either", "flows"]
    # where the seen runs overlap (one flowed at 0.0020, closer than one arrested), that overlap is 'either'
    band = arrest_band(pd.concat([seen, pd.DataFrame({"gap": [0.0020], "regime": ["disordered"]})]))
    assert [predicted_by_band(g, band) for g in (0.0015, 0.0022, 0.0030)] == ["arrests", "either", "flows"]
    # nothing arrested yet: only the model's own arrest above phi_c
    band = arrest_band(seen[seen.regime != "jammed"])
    assert [predicted_by_band(g, band) for g in (-0.001, 0.001, 0.004)] == ["arrests", "either", "flows"]

