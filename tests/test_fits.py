"""The fits recover known exponents and phi_c from synthetic viscosities with noise."""
import numpy as np
import pandas as pd
import pytest

from engine.analysis.fits import fit_bagnold, fit_divergence, fit_ordered


def _runs(eta_of, phis, forces, seeds=8, noise=0.03, regime="disordered", start="disordered", seed=1):
    rng = np.random.default_rng(seed)
    rows = []
    for phi in phis:
        for f in forces:
            for s in range(seeds):
                eta = eta_of(phi, f) * np.exp(rng.normal(0, noise))
                rows.append(dict(start=start, phi=phi, force=f, seed=s, status="ok", regime=regime, eta=eta))
    return pd.DataFrame(rows)


def test_bagnold_exponent_recovered():
    runs = _runs(lambda phi, f: 3.0 * f ** 0.5 / (0.7 - phi), [0.58, 0.6], [1e3, 4e3, 1e4, 4e4])
    fits = fit_bagnold(runs, max_force=4e4, n_boot=100)
    for fit in fits:
        assert fit["status"] == "ok"
        assert fit["alpha"] == pytest.approx(0.5, abs=3 * fit["alpha_err"] + 0.01)
        assert 0 < fit["alpha_err"] < 0.05


def test_joint_divergence_fit_recovers_b_and_phi_c():
    phi_c = {1e3: 0.63, 1e4: 0.645, 1e5: 0.66}
    eta_of = lambda phi, f: 2.0 * f ** 0.5 * (phi_c[f] - phi) ** -0.8
    runs = _runs(eta_of, [0.56, 0.58, 0.59, 0.6, 0.61, 0.62], list(phi_c), noise=0.02)
    fit = fit_divergence(runs, 0.55, 0.625, n_boot=50)
    assert fit["status"] == "ok"
    assert fit["b"] == pytest.approx(0.8, abs=max(3 * fit["b_err"], 0.05))
    for c in fit["phi_c"]:
        assert c["phi_c"] == pytest.approx(phi_c[c["force"]], abs=max(3 * c["phi_c_err"], 0.005))


def test_fits_say_when_data_are_missing():
    runs = _runs(lambda phi, f: 1.0, [0.6], [1e3])
    assert fit_bagnold(runs, 1e4, n_boot=5)[0]["status"].startswith("needs")
    assert fit_divergence(runs, 0.5, 0.7, n_boot=5)["status"].startswith("needs")
    assert fit_ordered(runs, n_boot=5)["status"].startswith("needs")


def test_ordered_flow_exponent():
    runs = _runs(lambda phi, f: 0.7 * f ** 0.5, [0.64, 0.66], [1e3, 1e4, 1e5], regime="ordered", start="ordered")
    fit = fit_ordered(runs, n_boot=50)
    assert fit["alpha"] == pytest.approx(0.5, abs=0.02)


def test_fit_errors_unknown_with_one_run_per_cell():
    """Resampling seeds cannot vary a cell with one run: the error is unknown (NaN), not 0."""
    runs = _runs(lambda phi, f: 2.0 * f ** 0.3, [0.68], [1e3, 4e4], seeds=1, regime="ordered", start="ordered")
    fit = fit_ordered(runs, n_boot=50)
    assert fit["status"] == "ok"
    assert fit["alpha"] == pytest.approx(0.3, abs=0.05)
    assert np.isnan(fit["alpha_err"])
