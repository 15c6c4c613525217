"""Merge run files into one table: per run, then per (start, phi, F) cell.

A run file that is missing, unreadable or marked unpackable is reported and
skipped; the merge itself goes on.
"""
from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
import xarray as xr

from .regimes import JAMMED, REGIMES, Thresholds, cell_regime, classify

SERIES_KEPT = ("v_shear", "psi6", "S_k", "S_peak")
REGIME_CODES = {name: code for code, name in enumerate(REGIMES)}
FAILED_CODE = -1


@dataclass
class RunSummary:
    path: str
    start: str
    phi: float
    force: float
    seed: int
    status: str                    # ok, unpackable, unreadable, missing
    message: str = ""
    regime: str = "failed"
    t_transition: float = math.nan
    window_start: float = math.nan
    v_shear_mean: float = math.nan
    v_shear_sem: float = math.nan  # block-averaged standard error within the window
    eta: float = math.nan
    S_k_before: float = math.nan
    S_k_after: float = math.nan
    psi6_after: float = math.nan
    S_peak_after: float = math.nan
    max_overlap: float = math.nan
    contact_number: float = math.nan


def block_sem(x: np.ndarray, n_blocks: int = 10) -> float:
    """Standard error of the mean of a correlated series from n_blocks block means."""
    x = np.asarray(x, float)
    if len(x) < 2 * n_blocks:
        return float(np.std(x, ddof=1) / np.sqrt(len(x))) if len(x) > 1 else math.nan
    means = np.array([b.mean() for b in np.array_split(x, n_blocks)])
    return float(means.std(ddof=1) / np.sqrt(n_blocks))


def summarise_run(path: str, cell: dict, th: Thresholds) -> tuple[RunSummary, xr.Dataset | None]:
    base = dict(path=path, start=cell["start"], phi=float(cell["phi"]), force=float(cell["force"]), seed=int(cell["seed"]))
    if not os.path.exists(path):
        return RunSummary(status="missing", message="no such file", **base), None
    try:
        ds = xr.load_dataset(path)
    except Exception as e:  # a truncated or foreign file
        return RunSummary(status="unreadable", message=f"{type(e).__name__}: {e}", **base), None
    if ds.attrs.get("status", "ok") != "ok":
        return RunSummary(status=str(ds.attrs["status"]), message=str(ds.attrs.get("message", "")), **base), None
    if "v_shear" not in ds or ds.sizes.get("time", 0) < 2:
        return RunSummary(status="unreadable", message="no v_shear time series", **base), None
    t = ds.time.values
    c = classify(t, ds.v_shear.values, ds.psi6.values, th)
    win = t >= c.window_start
    before = t < c.window_start
    before[0] = False if before.sum() > 1 else before[0]     # leave out the t = 0 state where possible
    s = RunSummary(status="ok", regime=c.regime, t_transition=c.t_transition, window_start=c.window_start,
                   v_shear_mean=c.v_shear_mean, v_shear_sem=block_sem(ds.v_shear.values[win]),
                   eta=(base["force"] / c.v_shear_mean) if c.regime != JAMMED and c.v_shear_mean > 0 else math.inf,
                   S_k_before=float(ds.S_k.values[before].mean()) if before.any() else math.nan,
                   S_k_after=float(ds.S_k.values[win].mean()),
                   psi6_after=float(ds.psi6.values[win].mean()),
                   S_peak_after=float(ds.S_peak.values[win].mean()),
                   max_overlap=float(ds.max_overlap.values.max()),
                   contact_number=float(ds.contact_number.values[win].mean()), **base)
    return s, ds[list(SERIES_KEPT)]


def merge_runs(cells: list[dict], paths: list[str], th: Thresholds) -> tuple[xr.Dataset, pd.DataFrame, pd.DataFrame]:
    """(runs dataset over start, phi, force, seed[, time]; per-run table; per-cell table)."""
    summaries, series = [], []
    for cell, path in zip(cells, paths):
        s, ts = summarise_run(path, cell, th)
        summaries.append(s)
        if ts is not None:
            series.append(ts.expand_dims(start=[s.start], phi=[s.phi], force=[s.force], seed=[s.seed]))
    runs = pd.DataFrame([asdict(s) for s in summaries])
    idx = ["start", "phi", "force", "seed"]
    scalars = runs.set_index(idx).drop(columns=["path", "message", "status", "regime"]).to_xarray()
    scalars["regime_code"] = runs.set_index(idx)["regime"].map(REGIME_CODES).fillna(FAILED_CODE).astype(int).to_xarray()
    scalars["regime_code"].attrs = {"flag_values": np.array([FAILED_CODE, *REGIME_CODES.values()]),
                                    "flag_meanings": "failed " + " ".join(REGIMES)}
    ds = xr.merge([scalars, *series], join="outer", compat="no_conflicts") if series else scalars
    units = {"eta": "m / (d t)", "v_shear_mean": "d / t", "v_shear_sem": "d / t", "t_transition": "t",
             "window_start": "t", "max_overlap": "d", "force": "m d / t^2", "phi": "1"}
    for k, u in units.items():
        if k in ds:
            ds[k].attrs["units"] = u
    ds["eta"].attrs["long_name"] = "effective viscosity F / <v_shear> over the stationary window"
    ds.attrs["regime_thresholds"] = str(asdict(th))
    return ds, runs, cell_table(runs)


def cell_table(runs: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for (start, phi, force), g in runs.groupby(["start", "phi", "force"], sort=True):
        ok = g[g.status == "ok"]
        flowing = ok[ok.regime != JAMMED]
        eta = flowing.eta.to_numpy(float)
        n = len(eta)
        rows.append({
            "start": start, "phi": phi, "force": force, "n_runs": len(g), "n_ok": len(ok),
            "regime": cell_regime(list(ok.regime)) if len(ok) else "failed",
            "n_disordered": int((ok.regime == "disordered").sum()), "n_ordered": int((ok.regime == "ordered").sum()),
            "n_jammed": int((ok.regime == "jammed").sum()),
            "eta_mean": float(eta.mean()) if n else math.nan,
            "eta_sem": float(eta.std(ddof=1) / np.sqrt(n)) if n > 1 else math.nan,
            "v_shear_mean": float(ok.v_shear_mean.mean()) if len(ok) else math.nan,
            "v_shear_sem": float(ok.v_shear_mean.std(ddof=1) / np.sqrt(len(ok))) if len(ok) > 1 else math.nan,
            "t_transition_mean": float(ok.t_transition.mean()) if ok.t_transition.notna().any() else math.nan,
            "S_k_before": float(ok.S_k_before.mean()) if len(ok) else math.nan,
            "S_k_after": float(ok.S_k_after.mean()) if len(ok) else math.nan,
            "psi6_after": float(ok.psi6_after.mean()) if len(ok) else math.nan,
            "S_peak_after": float(ok.S_peak_after.mean()) if len(ok) else math.nan,
            "max_overlap": float(ok.max_overlap.max()) if len(ok) else math.nan,
            "problems": "; ".join(f"seed {r.seed}: {r.status} ({r.message})" for r in g.itertuples() if r.status != "ok"),
        })
    return pd.DataFrame(rows)
