"""Power-law fits of the viscosity over stationary cells, weighted by their errors.

- Bagnold: at each phi, eta = C F^alpha over disordered-flow cells (disordered start)
  with F <= max_force.
- Divergence: one joint fit eta = A(F) (phi_c(F) - phi)^(-b) over disordered-flow cells
  with phi in [phi_min, phi_max], b shared by every F.
- Ordered flow: eta = C F^alpha over ordered-flow cells (all phi together).

Input: the per-cell table of merge.py. F is the study's force, the force on its 16 x 16
plate at the cell's shear stress (column `study_force`), so that fits from boxes of other
sizes compare. Only stationary cells enter; every fit says how many cells it left out and
why. Each cell weighs by its error in log eta (eta_sem / eta); parameter errors come from
the fit's covariance, scaled up by the reduced chi^2 where the scatter exceeds the errors
(the Birge ratio). A fit without enough data says so instead of returning a number.

Each seed's grid may also be fitted alone (fit_each_seed): a seed's plates are the same in
every cell, so the seeds' spread of b and phi_c shows what a pair of walls does to them.
"""
from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from .merge import flow_table
from .regimes import DISORDERED, ORDERED


def _log_sigma(cells: pd.DataFrame) -> np.ndarray:
    """Error of log eta per cell; a cell without a finite, positive error weighs like the
    worst-known cell (unweighted if none is known)."""
    s = (cells.eta_sem / cells.eta_mean).to_numpy(float)
    good = np.isfinite(s) & (s > 0)
    fill = s[good].max() if good.any() else 1.0
    return np.where(good, s, fill)


def _weighted_fit(residual, q0, lo, hi, n_points):
    """Least squares of residual(q) (already divided by the errors): best q and its errors,
    scaled by sqrt(chi^2 / dof) where that exceeds 1. With no degree of freedom left the
    errors are those the data's own errors give."""
    r = least_squares(residual, q0, bounds=(lo, hi))
    dof = n_points - len(q0)
    chi2 = float(np.sum(r.fun ** 2))
    try:
        cov = np.linalg.inv(r.jac.T @ r.jac)
        err = np.sqrt(np.diag(cov) * (max(1.0, chi2 / dof) if dof > 0 else 1.0))
    except np.linalg.LinAlgError:
        err = np.full(len(q0), math.nan)
    return r.x, err, chi2, dof


def _line(force, eta, sigma) -> dict:
    """log eta = log C + alpha log F, weighted."""
    x, y = np.log(force), np.log(eta)
    q, err, chi2, dof = _weighted_fit(lambda q: (q[0] + q[1] * x - y) / sigma,
                                      np.array([y.mean(), 0.5]), -np.inf, np.inf, len(x))
    return {"alpha": float(q[1]), "alpha_err": float(err[1]), "log_C": float(q[0]), "chi2": chi2, "dof": dof}


def _why_out(row, regime: str, start: str | None) -> str:
    """'' if the cell may enter a fit of `regime` flow; else why not."""
    if row.regime == "failed" or not row.n_ok:
        return "failed"
    if start is not None and row.start != start:
        return f"{row.start} start"
    if row.regime != regime:
        return str(row.regime)
    if not row.stationary:
        return "transient"
    if not (np.isfinite(row.eta_mean) and row.eta_mean > 0):
        return "no viscosity"
    return ""


def _select(cells: pd.DataFrame, regime: str, start: str | None, keep) -> tuple[pd.DataFrame, dict]:
    """The cells in the fit's range (keep(cells) True) that may enter it, and the count of
    those left out, by reason."""
    cand = cells[keep(cells)]
    why = [_why_out(r, regime, start) for r in cand.itertuples()]
    used = cand[np.array([w == "" for w in why], dtype=bool)]
    left_out = dict(Counter(w for w in why if w))
    return used, left_out


def fit_bagnold(cells: pd.DataFrame, max_force: float) -> list[dict]:
    out = []
    for phi in sorted(cells.phi.unique()):
        g_all = cells[np.isclose(cells.phi, phi)]
        g, left_out = _select(g_all, DISORDERED, "disordered", lambda c: c.study_force <= max_force)
        n_f = g.study_force.nunique()
        res = {"phi": float(phi), "n_cells": int(len(g)), "left_out": left_out}
        if n_f < 2:
            out.append({**res, "status": f"needs stationary disordered flow at >= 2 forces <= {max_force:g}, has {n_f}"})
            continue
        fit = _line(g.study_force.to_numpy(float), g.eta_mean.to_numpy(float), _log_sigma(g))
        out.append({**res, "status": "ok", **fit})
    return out


def fit_ordered(cells: pd.DataFrame) -> dict:
    g, left_out = _select(cells, ORDERED, None, lambda c: c.regime == ORDERED)
    res = {"n_cells": int(len(g)), "left_out": left_out}
    n_f = g.study_force.nunique()
    if n_f < 2:
        return {**res, "status": f"needs stationary ordered flow at >= 2 forces, has {n_f}"}
    return {**res, "status": "ok", **_line(g.study_force.to_numpy(float), g.eta_mean.to_numpy(float), _log_sigma(g))}


def _joint(cells: pd.DataFrame, forces: list[float]):
    """Weighted least squares in log eta for q = (b, log A(F)..., phi_c(F)...):
    (q, errors, chi^2, degrees of freedom)."""
    idx = {f: k for k, f in enumerate(forces)}
    k_of = cells.study_force.map(idx).to_numpy()
    phi = cells.phi.to_numpy(float)
    y = np.log(cells.eta_mean.to_numpy(float))
    sigma = _log_sigma(cells)
    nf = len(forces)
    phi_max = np.array([phi[k_of == k].max() for k in range(nf)])

    def residual(q):
        b, log_a, phi_c = q[0], q[1:1 + nf], q[1 + nf:]
        gap = np.maximum(phi_c[k_of] - phi, 1e-12)
        return (log_a[k_of] - b * np.log(gap) - y) / sigma

    q0 = np.concatenate([[0.8], [y[k_of == k].mean() + 0.8 * np.log(0.03) for k in range(nf)], phi_max + 0.03])
    lo = np.concatenate([[0.01], np.full(nf, -np.inf), phi_max + 1e-4])
    hi = np.concatenate([[10.0], np.full(nf, np.inf), np.full(nf, 0.9)])
    q0 = np.clip(q0, lo + 1e-9, hi - 1e-9)
    return _weighted_fit(residual, q0, lo, hi, len(y))


def fit_divergence(cells: pd.DataFrame, phi_min: float, phi_max: float) -> dict:
    in_window = lambda c: (c.phi >= phi_min) & (c.phi <= phi_max)
    data, left_out = _select(cells, DISORDERED, "disordered", in_window)
    counts = data.groupby("study_force").phi.nunique()
    forces = [float(f) for f, n in counts.items() if n >= 3]
    few = data[~data.study_force.isin(forces)]
    if len(few):
        left_out["fewer than 3 phi at its force"] = int(len(few))
    data = data[data.study_force.isin(forces)]
    res = {"n_cells": int(len(data)), "left_out": left_out, "window": [phi_min, phi_max]}
    if not forces:
        return {**res, "status": f"needs stationary disordered flow at >= 3 phi in [{phi_min:g}, {phi_max:g}] "
                                 f"at some force; has {({float(f): int(n) for f, n in counts.items()})}"}
    q, err, chi2, dof = _joint(data, forces)
    nf = len(forces)
    return {**res, "status": "ok", "b": float(q[0]), "b_err": float(err[0]),
            "phi_c": [{"study_force": f, "phi_c": float(q[1 + nf + k]), "phi_c_err": float(err[1 + nf + k]),
                       "A": math.exp(q[1 + k])} for k, f in enumerate(forces)],
            "chi2": chi2, "dof": dof}


def fit_all(flows: pd.DataFrame, fits: dict) -> dict:
    """Every fit over the flows table, with the config's `fits` section (fits.json)."""
    return {"bagnold": fit_bagnold(flows, fits["bagnold_max_study_force"]),
            "bagnold_max_study_force": fits["bagnold_max_study_force"],
            "divergence": fit_divergence(flows, fits["phi_min"], fits["phi_max"]),
            "ordered": fit_ordered(flows)}


def _left_out_text(d: dict) -> str:
    return ", ".join(f"{n} {why}" for why, n in sorted(d.get("left_out", {}).items())) or "none"


def fits_table(result: dict) -> pd.DataFrame:
    """fit_all's result as a table (fits.csv): one row per fitted quantity."""
    bagnold, divergence, ordered = result["bagnold"], result["divergence"], result["ordered"]
    rows = []
    row = lambda quantity, d, value, error, phi=math.nan, force=math.nan: {
        "quantity": quantity, "phi": phi, "study_force": force, "value": value, "error": error,
        "n_cells": d.get("n_cells", 0), "dof": d.get("dof", math.nan), "left_out": _left_out_text(d),
        "status": d["status"]}
    for b in bagnold:
        rows.append(row("alpha (disordered, eta ~ F^alpha)", b, b.get("alpha", math.nan), b.get("alpha_err", math.nan),
                        phi=b["phi"]))
    ok = divergence.get("status") == "ok"
    rows.append(row("b (eta ~ (phi_c - phi)^-b)", divergence, divergence.get("b", math.nan),
                    divergence.get("b_err", math.nan)))
    for c in divergence.get("phi_c", []) if ok else []:
        rows.append(row("phi_c(F)", divergence, c["phi_c"], c["phi_c_err"], force=c["study_force"]))
    rows.append(row("alpha (ordered, eta ~ F^alpha)", ordered, ordered.get("alpha", math.nan),
                    ordered.get("alpha_err", math.nan)))
    return pd.DataFrame(rows)


def fit_each_seed(runs: pd.DataFrame, fits: dict) -> pd.DataFrame:
    """The fits table of each seed's runs alone (the per-run table of merge.py), with a `seed`
    column. Each cell of a seed's grid has one run, so it weighs by that run's own error, and
    the Birge ratio carries the scatter between cells."""
    tables = []
    for seed, own in runs.groupby("seed", sort=True):
        tables.append(fits_table(fit_all(flow_table(own), fits)).assign(seed=seed))
    return pd.concat(tables, ignore_index=True)
