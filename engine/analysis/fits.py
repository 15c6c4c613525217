"""Power-law fits of the viscosity, with uncertainties from a bootstrap over seeds.

- Bagnold: at each phi, eta = C F^alpha over disordered-flow cells with F <= max_force.
- Divergence: one joint fit eta = A(F) (phi_c(F) - phi)^(-b) over disordered-flow
  cells with phi in [phi_min, phi_max], b shared by every F.
- Ordered flow: eta = C F^alpha over ordered-flow cells (all phi together).
Input: the per-run table of merge.py (columns start, phi, force, seed, regime, eta).
A fit without enough data says so instead of returning a number.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from .regimes import DISORDERED, ORDERED


def _cell_means(runs: pd.DataFrame, rng: np.random.Generator | None) -> pd.DataFrame:
    """Mean eta per (phi, force); with rng, each cell's seeds are resampled with replacement."""
    rows = []
    for (phi, force), g in runs.groupby(["phi", "force"]):
        eta = g.eta.to_numpy(float)
        if rng is not None:
            eta = rng.choice(eta, size=len(eta), replace=True)
        rows.append((phi, force, eta.mean()))
    return pd.DataFrame(rows, columns=["phi", "force", "eta"])


def _bootstrap(runs, fit, n_boot, seed):
    """(best fit on the data, standard deviation over bootstrap fits) for every entry of fit's dict.
    With one run in every cell, resampling seeds changes nothing: the errors are then NaN
    (unknown), not the zero the bootstrap would give."""
    best = fit(_cell_means(runs, None))
    if n_boot < 2 or runs.groupby(["phi", "force"]).size().max() < 2:
        return best, {k: math.nan for k in best}
    rng = np.random.default_rng(seed)
    samples = [fit(_cell_means(runs, rng)) for _ in range(n_boot)]
    err = {k: float(np.nanstd([s[k] for s in samples], ddof=1)) for k in best}
    return best, err


def _slope(cells: pd.DataFrame) -> dict:
    x, y = np.log(cells.force.to_numpy()), np.log(cells.eta.to_numpy())
    alpha, log_c = np.polyfit(x, y, 1)
    return {"alpha": float(alpha), "log_C": float(log_c)}


def _flowing(runs: pd.DataFrame, regime: str) -> pd.DataFrame:
    ok = runs[(runs.status == "ok") & (runs.regime == regime) & np.isfinite(runs.eta) & (runs.eta > 0)]
    return ok[ok.start == "disordered"] if regime == DISORDERED else ok


def fit_bagnold(runs: pd.DataFrame, max_force: float, n_boot: int = 200, seed: int = 0) -> list[dict]:
    out = []
    data = _flowing(runs, DISORDERED)
    data = data[data.force <= max_force]
    for phi, g in data.groupby("phi"):
        n_f = g.force.nunique()
        if n_f < 2:
            out.append({"phi": float(phi), "status": f"needs >= 2 forces <= {max_force:g}, has {n_f}"})
            continue
        best, err = _bootstrap(g, _slope, n_boot, seed)
        out.append({"phi": float(phi), "status": "ok", "alpha": best["alpha"], "alpha_err": err["alpha"],
                    "n_forces": int(n_f), "n_runs": int(len(g))})
    return out


def fit_ordered(runs: pd.DataFrame, n_boot: int = 200, seed: int = 0) -> dict:
    g = _flowing(runs, ORDERED)
    n_f = g.force.nunique()
    if n_f < 2:
        return {"status": f"needs ordered flow at >= 2 forces, has {n_f}"}
    best, err = _bootstrap(g, lambda c: _slope(c.groupby("force", as_index=False).eta.mean()), n_boot, seed)
    return {"status": "ok", "alpha": best["alpha"], "alpha_err": err["alpha"], "n_forces": int(n_f), "n_runs": int(len(g))}


def _joint(cells: pd.DataFrame, forces: list[float]) -> dict:
    """Least squares in log eta for b, log A(F), phi_c(F)."""
    idx = {f: k for k, f in enumerate(forces)}
    k_of = cells.force.map(idx).to_numpy()
    phi = cells.phi.to_numpy(float)
    y = np.log(cells.eta.to_numpy(float))
    nf = len(forces)
    phi_max = np.array([phi[k_of == k].max() for k in range(nf)])

    def residual(q):
        b, log_a, phi_c = q[0], q[1:1 + nf], q[1 + nf:]
        gap = np.maximum(phi_c[k_of] - phi, 1e-12)
        return log_a[k_of] - b * np.log(gap) - y

    q0 = np.concatenate([[0.8], [y[k_of == k].mean() + 0.8 * np.log(0.03) for k in range(nf)], phi_max + 0.03])
    lo = np.concatenate([[0.01], np.full(nf, -np.inf), phi_max + 1e-4])
    hi = np.concatenate([[10.0], np.full(nf, np.inf), np.full(nf, 0.9)])
    q0 = np.clip(q0, lo + 1e-9, hi - 1e-9)
    r = least_squares(residual, q0, bounds=(lo, hi))
    out = {"b": float(r.x[0])}
    for k, f in enumerate(forces):
        out[f"phi_c@{f:g}"] = float(r.x[1 + nf + k])
        out[f"log_A@{f:g}"] = float(r.x[1 + k])
    out["rms_log_residual"] = float(np.sqrt(np.mean(r.fun ** 2)))
    return out


def fit_divergence(runs: pd.DataFrame, phi_min: float, phi_max: float, n_boot: int = 200, seed: int = 0) -> dict:
    data = _flowing(runs, DISORDERED)
    data = data[(data.phi >= phi_min) & (data.phi <= phi_max)]
    counts = data.groupby("force").phi.nunique()
    forces = [float(f) for f, n in counts.items() if n >= 3]
    data = data[data.force.isin(forces)]
    if not forces or data.groupby(["phi", "force"]).ngroups < 2 * len(forces) + 1:
        return {"status": f"needs >= 3 phi in [{phi_min:g}, {phi_max:g}] of disordered flow at some force; "
                          f"has {dict(counts.astype(int))}"}
    best, err = _bootstrap(data, lambda c: _joint(c, forces), n_boot, seed)
    return {"status": "ok", "b": best["b"], "b_err": err["b"],
            "phi_c": [{"force": f, "phi_c": best[f"phi_c@{f:g}"], "phi_c_err": err[f"phi_c@{f:g}"],
                       "A": math.exp(best[f"log_A@{f:g}"])} for f in forces],
            "rms_log_residual": best["rms_log_residual"], "n_runs": int(len(data)),
            "window": [phi_min, phi_max]}


def fits_table(bagnold: list[dict], divergence: dict, ordered: dict) -> pd.DataFrame:
    rows = []
    for b in bagnold:
        rows.append({"quantity": "alpha (disordered, eta ~ F^alpha)", "phi": b["phi"], "force": math.nan,
                     "value": b.get("alpha", math.nan), "error": b.get("alpha_err", math.nan), "status": b["status"]})
    if divergence.get("status") == "ok":
        rows.append({"quantity": "b (eta ~ (phi_c - phi)^-b)", "phi": math.nan, "force": math.nan,
                     "value": divergence["b"], "error": divergence["b_err"], "status": "ok"})
        for c in divergence["phi_c"]:
            rows.append({"quantity": "phi_c(F)", "phi": math.nan, "force": c["force"], "value": c["phi_c"],
                         "error": c["phi_c_err"], "status": "ok"})
    else:
        rows.append({"quantity": "b (eta ~ (phi_c - phi)^-b)", "phi": math.nan, "force": math.nan,
                     "value": math.nan, "error": math.nan, "status": divergence["status"]})
    rows.append({"quantity": "alpha (ordered, eta ~ F^alpha)", "phi": math.nan, "force": math.nan,
                 "value": ordered.get("alpha", math.nan), "error": ordered.get("alpha_err", math.nan),
                 "status": ordered["status"]})
    return pd.DataFrame(rows)
