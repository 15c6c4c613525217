"""Power-law fits of the viscosity over stationary cells, weighted by their errors.

- Bagnold: at each phi, eta = C F^alpha over disordered-flow cells (disordered start)
  with F <= max_force.
- Divergence: one joint fit eta = A(F) (phi_c(F) - phi)^(-b) over disordered-flow cells
  with phi in [phi_min, phi_max], b shared by every F; and a of A(F) ~ F^a, Bagnold's
  exponent at a fixed distance from jamming.
- Ordered flow: eta = C F^alpha over ordered-flow cells (all phi together).
- Divergence with seed shifts (given the per-run table): the same joint fit over every
  stationary disordered run, each seed's walls shifting phi_c by d_seed (fit_divergence_shifted).
- Bagnold with seed amplitudes (given the per-run table): at each phi, eta = C_seed F^alpha
  over every stationary disordered run, one amplitude per seed's walls (fit_bagnold_seeded).

Input: the per-cell table of merge.py. F is the study's force, the force on its 16 x 16
plate at the cell's shear stress (column `study_force`), so that fits from boxes of other
sizes compare. Only stationary cells enter, and of a cell where some seeds arrest none
does: its mean is over the seeds whose walls let it flow, the highest phi_c's near phi_c, and
its eta too low for the cell (the seed fits keep those runs, for they know each seed's
walls). Every fit says how many cells it left out and why. Each cell weighs by its error in
log eta (eta_sem / eta); parameter errors come from the fit's covariance, scaled up by the
reduced chi^2 where the scatter exceeds the errors (the Birge ratio). A fit without enough
data says so instead of returning a number.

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
from .regimes import DISORDERED, JAMMED, ORDERED


def _log_sigma(cells: pd.DataFrame) -> np.ndarray:
    """Error of log eta per cell; a cell without a finite, positive error weighs like the
    worst-known cell (unweighted if none is known)."""
    s = (cells.eta_sem / cells.eta_mean).to_numpy(float)
    good = np.isfinite(s) & (s > 0)
    fill = s[good].max() if good.any() else 1.0
    return np.where(good, s, fill)


def _weighted_fit(residual, q0, lo, hi, n_points):
    """Least squares of residual(q) (already divided by the errors): best q and its covariance,
    scaled by chi^2 / dof where that exceeds 1. With no degree of freedom left the covariance
    is the one the data's own errors give."""
    r = least_squares(residual, q0, bounds=(lo, hi))
    dof = n_points - len(q0)
    chi2 = float(np.sum(r.fun ** 2))
    try:
        cov = np.linalg.inv(r.jac.T @ r.jac) * (max(1.0, chi2 / dof) if dof > 0 else 1.0)
    except np.linalg.LinAlgError:
        cov = np.full((len(q0), len(q0)), math.nan)
    return r.x, cov, chi2, dof


def _line(force, eta, sigma) -> dict:
    """log eta = log C + alpha log F, weighted."""
    x, y = np.log(force), np.log(eta)
    q, cov, chi2, dof = _weighted_fit(lambda q: (q[0] + q[1] * x - y) / sigma,
                                      np.array([y.mean(), 0.5]), -np.inf, np.inf, len(x))
    err = np.sqrt(np.diag(cov))
    return {"alpha": float(q[1]), "alpha_err": float(err[1]), "log_C": float(q[0]), "chi2": chi2, "dof": dof}


def _why_out(row, regime: str, start: str | None) -> str:
    """'' if the cell may enter a fit of `regime` flow; else why not."""
    if row.regime == "failed" or not row.n_ok:
        return "failed"
    if start is not None and row.start != start:
        return f"{row.start} start"
    if row.regime != regime:
        return str(row.regime)
    if row.n_jammed:
        # the mean over the seeds whose walls let it flow, not over the cell's seeds: near
        # phi_c those are the seeds with the highest phi_c, and eta comes out too low
        return "some seeds arrest"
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


def seed_flows(runs: pd.DataFrame) -> pd.DataFrame:
    """Each seed's flows table (merge.flow_table of its runs alone: each flow one run, with
    that run's own error), stacked, with a `seed` column."""
    return pd.concat([flow_table(own).assign(seed=seed) for seed, own in runs.groupby("seed", sort=True)],
                     ignore_index=True)


def fit_bagnold_seeded(runs: pd.DataFrame, max_force: float) -> list[dict]:
    """At each phi, eta = C_seed F^alpha over every stationary disordered run (disordered start)
    with F <= max_force, each weighed by its own error, one amplitude per seed with runs at two
    or more of those forces. A seed's walls shift its phi_c, which scales its eta by nearly one
    factor at every F, so here the seeds' spread goes into C_seed, not into alpha's error (the
    pooled fit_bagnold counts it in every cell through the relative floor). What the walls do
    to alpha itself: alpha_sd, the spread of the seeds' own alphas. alpha is then a mean over the
    seeds' walls, so alpha_err is the larger of the fit's (Birge-scaled) error and alpha_sd /
    sqrt(n_seeds); the Birge ratio alone spreads a difference of slopes over every degree of
    freedom and understates it."""
    flows = seed_flows(runs)
    out = []
    for phi in sorted(flows.phi.unique()):
        g, left_out = _select(flows[np.isclose(flows.phi, phi)], DISORDERED, "disordered",
                              lambda c: c.study_force <= max_force)
        n_forces = g.groupby("seed").study_force.nunique()
        seeds = [s for s, n in n_forces.items() if n >= 2]
        if len(seeds) < len(n_forces):
            left_out["seed at one force only"] = int(g.seed.isin(n_forces[n_forces < 2].index).sum())
        g = g[g.seed.isin(seeds)]
        res = {"phi": float(phi), "n_cells": int(len(g)), "n_seeds": len(seeds), "left_out": left_out}
        if not seeds:
            out.append({**res, "status": f"needs a seed's stationary disordered runs at >= 2 forces <= {max_force:g}"})
            continue
        s_of = g.seed.map({s: j for j, s in enumerate(seeds)}).to_numpy()
        x, y, sigma = np.log(g.study_force.to_numpy(float)), np.log(g.eta_mean.to_numpy(float)), _log_sigma(g)
        q0 = np.concatenate([[0.5], [y[s_of == j].mean() - 0.5 * x[s_of == j].mean() for j in range(len(seeds))]])
        q, cov, chi2, dof = _weighted_fit(lambda q: (q[1 + s_of] + q[0] * x - y) / sigma, q0, -np.inf, np.inf, len(y))
        own = {s: _line(np.exp(x[s_of == j]), np.exp(y[s_of == j]), sigma[s_of == j])["alpha"]
               for j, s in enumerate(seeds)}
        alpha_sd = float(np.std(list(own.values()), ddof=1)) if len(seeds) > 1 else math.nan
        alpha_err_fit = float(math.sqrt(cov[0, 0]))
        alpha_err = max(alpha_err_fit, alpha_sd / math.sqrt(len(seeds))) if len(seeds) > 1 else alpha_err_fit
        out.append({**res, "status": "ok", "alpha": float(q[0]), "alpha_err": alpha_err,
                    "alpha_err_fit": alpha_err_fit, "alpha_sd": alpha_sd, "log_C": float(np.mean(q[1:])),
                    "seeds": [{"seed": int(s), "log_C": float(q[1 + j]), "alpha_own": float(own[s])}
                              for j, s in enumerate(seeds)],
                    "chi2": chi2, "dof": dof})
    return out


def fit_ordered(cells: pd.DataFrame) -> dict:
    g, left_out = _select(cells, ORDERED, None, lambda c: c.regime == ORDERED)
    res = {"n_cells": int(len(g)), "left_out": left_out}
    n_f = g.study_force.nunique()
    if n_f < 2:
        return {**res, "status": f"needs stationary ordered flow at >= 2 forces, has {n_f}"}
    return {**res, "status": "ok", **_line(g.study_force.to_numpy(float), g.eta_mean.to_numpy(float), _log_sigma(g))}


def _seed_shifts(d: np.ndarray) -> np.ndarray:
    """Every seed's shift of phi_c from _joint's free ones, d: the first seed's is minus their sum."""
    return np.concatenate([[-d.sum()], d])


def _joint(cells: pd.DataFrame, forces: list[float], seeds: list = ()):
    """Weighted least squares in log eta for q = (b, log A(F)..., phi_c(F)..., d(seed)...):
    (q, covariance, chi^2, degrees of freedom, each cell's log residual: fitted - measured).
    With `seeds` (a `seed` column in `cells`), each seed's walls shift its phi_c to phi_c(F) +
    d_seed, the same shift at every F; the shifts sum to zero, so phi_c(F) is the seeds' mean,
    and q holds the shifts of every seed but the first (whose shift is minus their sum)."""
    idx = {f: k for k, f in enumerate(forces)}
    k_of = cells.study_force.map(idx).to_numpy()
    s_of = cells.seed.map({s: j for j, s in enumerate(seeds)}).to_numpy() if len(seeds) else np.zeros(len(cells), int)
    phi = cells.phi.to_numpy(float)
    y = np.log(cells.eta_mean.to_numpy(float))
    sigma = _log_sigma(cells)
    nf, nd = len(forces), max(len(seeds) - 1, 0)
    phi_max = np.array([phi[k_of == k].max() for k in range(nf)])

    def residual(q):
        b, log_a, phi_c, d = q[0], q[1:1 + nf], q[1 + nf:1 + 2 * nf], q[1 + 2 * nf:]
        gap = np.maximum(phi_c[k_of] + _seed_shifts(d)[s_of] - phi, 1e-12)
        return (log_a[k_of] - b * np.log(gap) - y) / sigma

    # a shifted seed may sit closer to its phi_c than the seeds' mean does: let phi_c(F) fall below
    # the densest cell by at most the largest shift allowed
    slack = 0.05 if nd else 0.0
    q0 = np.concatenate([[0.8], [y[k_of == k].mean() + 0.8 * np.log(0.03) for k in range(nf)], phi_max + 0.03,
                         np.zeros(nd)])
    lo = np.concatenate([[0.01], np.full(nf, -np.inf), phi_max + 1e-4 - slack, np.full(nd, -slack)])
    hi = np.concatenate([[10.0], np.full(nf, np.inf), np.full(nf, 0.9), np.full(nd, slack)])
    q0 = np.clip(q0, lo + 1e-9, hi - 1e-9)
    q, cov, chi2, dof = _weighted_fit(residual, q0, lo, hi, len(y))
    return q, cov, chi2, dof, residual(q) * sigma


def _divergence_data(cells: pd.DataFrame, phi_min: float, phi_max: float):
    """The stationary disordered flows (disordered start) in [phi_min, phi_max] at the forces
    with >= 3 phi, those forces, and what was left out with why; forces [] if there are none."""
    in_window = lambda c: (c.phi >= phi_min) & (c.phi <= phi_max)
    data, left_out = _select(cells, DISORDERED, "disordered", in_window)
    counts = data.groupby("study_force").phi.nunique()
    forces = [float(f) for f, n in counts.items() if n >= 3]
    few = data[~data.study_force.isin(forces)]
    if len(few):
        left_out["fewer than 3 phi at its force"] = int(len(few))
    res = {"n_cells": int(len(data) - len(few)), "left_out": left_out, "window": [phi_min, phi_max]}
    if not forces:
        res["status"] = (f"needs stationary disordered flow at >= 3 phi in [{phi_min:g}, {phi_max:g}] "
                         f"at some force; has {({float(f): int(n) for f, n in counts.items()})}")
    return data[data.study_force.isin(forces)], forces, res


def fit_divergence(cells: pd.DataFrame, phi_min: float, phi_max: float) -> dict:
    data, forces, res = _divergence_data(cells, phi_min, phi_max)
    if not forces:
        return res
    q, cov, chi2, dof, _ = _joint(data, forces)
    err = np.sqrt(np.diag(cov))
    return {**res, "status": "ok", "b": float(q[0]), "b_err": float(err[0]), "phi_c": _phi_c_rows(q, err, forces),
            **_amplitude_exponent(q, cov, forces), "chi2": chi2, "dof": dof}


def _amplitude_exponent(q, cov, forces) -> dict:
    """a of A(F) ~ F^a, the least-squares slope of _joint's log A(F) against log F, and its
    error from the fit's covariance (A's are correlated with b and phi_c). With b and phi_c(F)
    fitted, a is Bagnold's exponent at a fixed distance from jamming, phi_c(F) - phi."""
    nf = len(forces)
    if nf < 2:
        return {}
    x = np.log(np.asarray(forces, float))
    weights = np.zeros(len(q))
    weights[1:1 + nf] = (x - x.mean()) / np.sum((x - x.mean()) ** 2)
    return {"a": float(weights @ q), "a_err": float(math.sqrt(weights @ cov @ weights))}


def _phi_c_rows(q, err, forces) -> list[dict]:
    """phi_c(F), its error and A(F) at each force from _joint's q and errors."""
    nf = len(forces)
    return [{"study_force": f, "phi_c": float(q[1 + nf + k]), "phi_c_err": float(err[1 + nf + k]),
             "A": math.exp(q[1 + k])} for k, f in enumerate(forces)]


def fit_divergence_shifted(runs: pd.DataFrame, phi_min: float, phi_max: float) -> dict:
    """The joint divergence fit over every stationary disordered run, each weighed by its own
    error, with each seed's walls as a shift of phi_c: eta = A(F) (phi_c(F) + d_seed - phi)^(-b),
    the d summing to zero over the seeds (fit_divergence's model, but a pair of walls moves
    phi_c instead of scattering every cell by one relative floor: a shift of 0.001 moves eta by
    2 % far from phi_c and by 10 % near it). phi_c_err adds to the fit's error the walls'
    own, sd(d) / sqrt(n_seeds), for phi_c(F) is the mean over the seeds' walls."""
    data, forces, res = _divergence_data(seed_flows(runs), phi_min, phi_max)
    seeds = sorted(data.seed.unique()) if forces else []
    res = {**res, "n_seeds": len(seeds)}
    if not forces or len(seeds) < 2:
        return {**res, "status": res.get("status", f"needs stationary disordered runs of >= 2 seeds, has {len(seeds)}")}
    q, cov, chi2, dof, log_residual = _joint(data, forces, seeds)
    nf, nd = len(forces), len(seeds) - 1
    # the shifts of all seeds from the q's (d_first = -sum of the others) and their covariance
    to_shift = np.vstack([-np.ones(nd), np.eye(nd)])
    shift = to_shift @ q[1 + 2 * nf:]
    shift_err = np.sqrt(np.diag(to_shift @ cov[1 + 2 * nf:, 1 + 2 * nf:] @ to_shift.T))
    shift_sd = float(np.std(shift, ddof=1))
    err = np.sqrt(np.diag(cov))
    phi_c = _phi_c_rows(q, err, forces)
    for c in phi_c:        # the seeds' mean phi_c: its error carries the walls' own spread too
        c["phi_c_err_fit"] = c["phi_c_err"]
        c["phi_c_err"] = math.hypot(c["phi_c_err_fit"], shift_sd / math.sqrt(len(seeds)))
    return {**res, "status": "ok", "b": float(q[0]), "b_err": float(err[0]), "phi_c": phi_c,
            **_amplitude_exponent(q, cov, forces),
            "shifts": [{"seed": int(s), "shift": float(shift[j]), "shift_err": float(shift_err[j]),
                        "n_runs": int((data.seed == s).sum())} for j, s in enumerate(seeds)],
            "shift_sd": shift_sd, "chi2": chi2, "dof": dof,
            "log_residual_sd": float(np.sqrt(np.sum(log_residual ** 2) / dof)) if dof > 0 else math.nan,
            "q": q.tolist(), "covariance": cov.tolist()}


def _log_eta_and_gradient(q, nf: int, k: int, j: int | None, phi: float,
                          shift: float = 0.0) -> tuple[float, np.ndarray]:
    """log eta = log A_k - b log(phi_c_k + d_j - phi) of _joint's seed-shift model, at force
    index k and seed index j, and its gradient in q (the first seed's shift is minus the sum of
    the others'); log eta = inf where the gap is not positive. j = None: a seed the fit has no
    shift for, whose shift `shift` is given (not one of q's)."""
    q = np.asarray(q, float)
    gap = q[1 + nf + k] + (_seed_shifts(q[1 + 2 * nf:])[j] if j is not None else shift) - phi
    if gap <= 0:
        return math.inf, np.full(len(q), math.nan)
    grad = np.zeros(len(q))
    grad[0], grad[1 + k], grad[1 + nf + k] = -math.log(gap), 1.0, -q[0] / gap
    if j:
        grad[1 + 2 * nf + j - 1] = -q[0] / gap
    elif j == 0:
        grad[1 + 2 * nf:] = q[0] / gap
    return float(q[1 + k] - q[0] * math.log(gap)), grad


def shift_predictions(fit: dict, runs: pd.DataFrame, new_shifts: dict | None = None) -> pd.DataFrame:
    """What a seed-shift fit (fit_divergence_shifted) says of each disordered-start run at one
    of its forces, of a seed it has a shift for: each seed's walls have their own jamming point
    phi_c(F) + d_seed, a run above it arrests, and one below it flows with eta = A(F) (phi_c(F)
    + d_seed - phi)^-b. Beside it, what the run gave (eta_ratio: measured over predicted). For
    runs the fit did not see, a test of the fit. The prediction's relative error (log_eta_err)
    is the fit's (its covariance: b, A(F), phi_c(F) and the shift) and one run's scatter about
    the fit (log_residual_sd) in quadrature; pull = log(eta_ratio) / log_eta_err. A run that
    has not been run (regime missing), or that ordered, gets the prediction alone.
    `new_shifts` {seed: (d, d_err)} gives seeds the fit has not seen a shift measured some
    other way (their walls, reports/reproduction/walls.py); d_err joins the error."""
    new_shifts = {int(s): v for s, v in (new_shifts or {}).items()}
    seeds = [s["seed"] for s in fit["shifts"]]
    forces = [c["study_force"] for c in fit["phi_c"]]
    q, cov, nf = fit["q"], np.asarray(fit["covariance"], float), len(forces)
    runs = runs[(runs.start == "disordered") & runs.study_force.isin(forces)
                & runs.seed.isin(seeds + [s for s in new_shifts if s not in seeds])]
    rows = []
    for r in runs.sort_values(["study_force", "phi", "seed"]).itertuples():
        k = forces.index(r.study_force)
        j = seeds.index(r.seed) if r.seed in seeds else None
        shift, shift_err = (fit["shifts"][j]["shift"], 0.0) if j is not None else new_shifts[int(r.seed)]
        log_eta, grad = _log_eta_and_gradient(q, nf, k, j, r.phi, shift)
        flows = math.isfinite(log_eta)
        gap_err = fit["b"] * shift_err / (fit["phi_c"][k]["phi_c"] + shift - r.phi) if flows else math.nan
        log_err = math.sqrt(grad @ cov @ grad + fit["log_residual_sd"] ** 2 + gap_err ** 2) if flows else math.nan
        # the model is disordered flow's: an ordered run's eta is not a test of it
        ratio = r.eta / math.exp(log_eta) if flows and r.regime == DISORDERED and math.isfinite(r.eta) else math.nan
        own = fit["phi_c"][k]["phi_c"] + shift
        rows.append({"phi": r.phi, "study_force": r.study_force, "seed": r.seed, "own_phi_c": own, "gap": own - r.phi,
                     "predicted": "flows" if flows else "arrests", "eta_predicted": math.exp(log_eta),
                     "log_eta_err": log_err, "regime": r.regime, "stationary": r.stationary, "t_end": r.t_end,
                     "eta": r.eta, "eta_sem": r.eta_sem, "eta_ratio": ratio, "pull": math.log(ratio) / log_err})
    return pd.DataFrame(rows)


def arrest_band(seen: pd.DataFrame) -> dict:
    """Where, in the gap to a seed's own phi_c (shift_predictions' `gap`), runs that were seen
    arrest: the largest gap at which one arrested and the smallest at which one flowed (the
    power law's phi_c is where eta would diverge; the runs stop a little before it)."""
    ran = seen[seen.regime.isin([DISORDERED, ORDERED, JAMMED])]
    jammed = ran.regime == JAMMED
    return {"arrested_max_gap": float(ran.gap[jammed].max()) if jammed.any() else -math.inf,
            "flowing_min_gap": float(ran.gap[~jammed].min()) if (~jammed).any() else math.inf}


def predicted_by_band(gap: float, band: dict) -> str:
    """'arrests' above the seed's own phi_c (gap <= 0, the model) or where a seen run arrested
    as far from it and none flowed as close; 'flows' where a seen run flowed as close and none
    arrested as far; 'either' between (where both were seen, or neither)."""
    arrests = gap <= max(band["arrested_max_gap"], 0.0) and gap < band["flowing_min_gap"]
    flows = gap >= band["flowing_min_gap"] and gap > band["arrested_max_gap"]
    return "arrests" if arrests else "flows" if flows else "either"


def fit_all(flows: pd.DataFrame, fits: dict, runs: pd.DataFrame | None = None) -> dict:
    """Every fit over the flows table, with the config's `fits` section (fits.json); given the
    per-run table as well, the divergence fit with the walls as seed shifts."""
    result = {"bagnold": fit_bagnold(flows, fits["bagnold_max_study_force"]),
              "bagnold_max_study_force": fits["bagnold_max_study_force"],
              "divergence": fit_divergence(flows, fits["phi_min"], fits["phi_max"]),
              "ordered": fit_ordered(flows)}
    if runs is not None:
        result["divergence_shifted"] = fit_divergence_shifted(runs, fits["phi_min"], fits["phi_max"])
        result["bagnold_seeded"] = fit_bagnold_seeded(runs, fits["bagnold_max_study_force"])
    return result


def _left_out_text(d: dict) -> str:
    return ", ".join(f"{n} {why}" for why, n in sorted(d.get("left_out", {}).items())) or "none"


def fits_table(result: dict) -> pd.DataFrame:
    """fit_all's result as a table (fits.csv): one row per fitted quantity."""
    bagnold, divergence, ordered = result["bagnold"], result["divergence"], result["ordered"]
    rows = []
    row = lambda quantity, d, value, error, phi=math.nan, force=math.nan, seed=math.nan: {
        "quantity": quantity, "phi": phi, "study_force": force, "seed": seed, "value": value, "error": error,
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
    if "a" in divergence:
        rows.append(row("a (A(F) ~ F^a)", divergence, divergence["a"], divergence["a_err"]))
    rows.append(row("alpha (ordered, eta ~ F^alpha)", ordered, ordered.get("alpha", math.nan),
                    ordered.get("alpha_err", math.nan)))
    for b in result.get("bagnold_seeded", []):
        rows.append(row("alpha, seed amplitudes (eta ~ C_seed F^alpha)", b, b.get("alpha", math.nan),
                        b.get("alpha_err", math.nan), phi=b["phi"]))
    shifted = result.get("divergence_shifted")
    if shifted is not None:
        ok = shifted["status"] == "ok"
        rows.append(row("b, seed shifts (eta ~ (phi_c + d_seed - phi)^-b)", shifted, shifted.get("b", math.nan),
                        shifted.get("b_err", math.nan)))
        for c in shifted["phi_c"] if ok else []:
            rows.append(row("phi_c(F), seeds' mean", shifted, c["phi_c"], c["phi_c_err"], force=c["study_force"]))
        if "a" in shifted:
            rows.append(row("a, seed shifts (A(F) ~ F^a)", shifted, shifted["a"], shifted["a_err"]))
        for d in shifted["shifts"] if ok else []:
            rows.append(row("d_seed (the seed's shift of phi_c)", shifted, d["shift"], d["shift_err"], seed=d["seed"]))
        if ok:
            rows.append(row("sd of d_seed", shifted, shifted["shift_sd"], math.nan))
    return pd.DataFrame(rows)


def fit_each_seed(runs: pd.DataFrame, fits: dict) -> pd.DataFrame:
    """The fits table of each seed's runs alone (the per-run table of merge.py), with a `seed`
    column. Each cell of a seed's grid has one run, so it weighs by that run's own error, and
    the Birge ratio carries the scatter between cells."""
    return pd.concat([fits_table(fit_all(own, fits)).drop(columns="seed").assign(seed=seed)
                      for seed, own in seed_flows(runs).groupby("seed", sort=True)], ignore_index=True)
