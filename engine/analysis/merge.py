"""Merge run files into one table: per run, then per (start, phi, F) cell.

Per run: the regime (regimes.py), then the stationary part of v_shear after the last regime
change (stationarity.py), and eta = F / <v_shear> over it with a standard error from its
number of independent samples. F there is the study's force, 256 sigma (the force on the
study's 16 x 16 plate at the run's shear stress), so that boxes of any size give the study's
eta; in the study's box it is the force on the plate. A run whose stationary part is too short is `transient`.
Per cell (viscosity.csv): the cell's regime, the most common among its runs, and eta over the
runs of that regime, with an error that carries both the runs' own errors and the
seed-to-seed scatter (the cell's own, or, where that is less or the cell has one run, the
grid's pooled over its cells of the same regime with two or more: regime_floors); a cell is
stationary when all those runs are. Per flow (flows.csv, what the fits read): the same
numbers over a cell's disordered runs and over its ordered runs, so that a cell whose seeds
split keeps both branches.

A run file that is missing, unreadable or marked unpackable is reported and skipped; the
merge itself goes on.
"""
from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
import xarray as xr

from ..params import STUDY_PLATE_AREA, study_force
from .regimes import DISORDERED, JAMMED, ORDERED, REGIMES, Thresholds, cell_regime, classify
from .stationarity import Criteria

SERIES_KEPT = ("v_shear", "psi6", "S_k", "S_peak", "kz_peak")
# parameters of the model that every run of one table must share (the others, such as t_max,
# sampling, threads or the arrest settings, say how a run was done, not what it simulated)
MODEL_PARAMETERS = ("lx", "ly", "lz", "dt", "k_n", "gamma_n", "k_t", "mu", "plate_mass", "plate_area_fraction",
                    "plate_height", "plate_jitter", "overlap_tol")


class MixedRunsError(ValueError):
    """Runs of different model parameters were given to one merge; the message names them."""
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
    t_end: float = math.nan        # time reached (arrested runs stop early)
    stationary: bool = False       # flowing, with a stationary part long enough to trust
    transient_reason: str = ""
    window_start: float = math.nan # start of the stationary part of v_shear
    n_independent: float = math.nan
    inefficiency: float = math.nan # g = 1 + 2 tau of v_shear there, in samples
    drift: float = math.nan
    v_shear_mean: float = math.nan
    v_shear_sem: float = math.nan
    eta: float = math.nan
    eta_sem: float = math.nan
    v_shear_before: float = math.nan   # ordered runs: mean v_shear over the later half of the time before ordering
    S_k_before: float = math.nan
    S_k_after: float = math.nan
    psi6_after: float = math.nan
    S_peak_after: float = math.nan
    layer_spacing_after: float = math.nan   # 2 pi / k_z of the k_z scan's peak
    max_overlap: float = math.nan
    contact_number: float = math.nan


def _load(path: str) -> tuple[xr.Dataset | None, str]:
    """(dataset, '') or (None, why not)."""
    if not os.path.exists(path):
        return None, "missing: no such file"
    try:
        return xr.load_dataset(path), ""
    except Exception as e:  # a truncated or foreign file
        return None, f"unreadable: {type(e).__name__}: {e}"


def check_same_model(datasets: dict[str, xr.Dataset]) -> None:
    """Raise MixedRunsError if the runs (path: dataset) differ in a model parameter."""
    problems = []
    for name in MODEL_PARAMETERS:
        by_value: dict = {}
        for path, ds in datasets.items():
            if name in ds.attrs:
                by_value.setdefault(ds.attrs[name].item() if hasattr(ds.attrs[name], "item") else ds.attrs[name],
                                    []).append(path)
        if len(by_value) > 1:
            problems.append(f"{name}: " + "; ".join(f"{value!r} in {', '.join(paths)}" for value, paths in by_value.items()))
    if problems:
        raise MixedRunsError("runs of different model parameters cannot share one table:\n  " + "\n  ".join(problems))


def viscosity(study_force: float, v: float, v_sem: float) -> tuple[float, float]:
    """eta = F / v_shear in the study's units (F on its plate area) and its error, from
    v_shear's mean and standard error."""
    return study_force / v, study_force * v_sem / v ** 2


def summarise_run(path: str, cell: dict, th: Thresholds, criteria: Criteria = Criteria(),
                  plate_area: float = STUDY_PLATE_AREA, ds: xr.Dataset | None = None,
                  load_error: str = "") -> tuple[RunSummary, xr.Dataset | None]:
    """One run's summary (from `ds` if it is already loaded)."""
    base = dict(path=path, start=cell["start"], phi=float(cell["phi"]), force=float(cell["force"]), seed=int(cell["seed"]))
    if ds is None and not load_error:
        ds, load_error = _load(path)
    if ds is None:
        status, message = load_error.split(": ", 1)
        return RunSummary(status=status, message=message, **base), None
    if ds.attrs.get("status", "ok") != "ok":
        return RunSummary(status=str(ds.attrs["status"]), message=str(ds.attrs.get("message", "")), **base), None
    if "v_shear" not in ds or ds.sizes.get("time", 0) < 2:
        return RunSummary(status="unreadable", message="no v_shear time series", **base), None
    t, v = ds.time.values, ds.v_shear.values
    c = classify(t, v, ds.psi6.values, th, t_arrest=float(ds.attrs.get("t_arrest", math.nan)))
    s = RunSummary(status="ok", regime=c.regime, t_transition=c.t_transition, t_end=float(t[-1]),
                   max_overlap=float(ds.max_overlap.values.max()), **base)
    if c.regime == JAMMED:
        s.eta = math.inf
        win = t >= c.t_transition
    else:
        # the stationary part is sought after the last regime change: ordering, or the start
        t_from = c.t_transition if c.regime == ORDERED else t[1]
        st, why = criteria.judge(t, v, t_from)
        if st.n_samples and st.mean <= 0:
            why = why or "mean v_shear <= 0"
        s.transient_reason, s.stationary = why, not why
        s.window_start, s.n_independent, s.inefficiency, s.drift = st.t_start, st.n_independent, st.inefficiency, st.drift
        s.v_shear_mean, s.v_shear_sem = st.mean, st.sem
        if st.mean > 0:
            s.eta, s.eta_sem = viscosity(study_force(base["force"], plate_area), st.mean, st.sem)
        win = t >= st.t_start if st.n_samples else t >= t[-1]
    # the later half of the time before ordering; psi6's running mean trails, so the rise
    # starts up to `smooth` samples before t_transition
    end = int(np.searchsorted(t, c.t_transition)) - th.smooth
    if c.regime == ORDERED and end >= 2:      # (an ordered start is ordered from t = 0)
        s.v_shear_before = float(v[max(1, end // 2):end].mean())
    before = t < (s.window_start if np.isfinite(s.window_start) else c.t_transition)
    before[0] = False if before.sum() > 1 else before[0]     # leave out the t = 0 state where possible
    s.S_k_before = float(ds.S_k.values[before].mean()) if before.any() else math.nan
    s.S_k_after = float(ds.S_k.values[win].mean())
    s.psi6_after = float(ds.psi6.values[win].mean())
    s.S_peak_after = float(ds.S_peak.values[win].mean())
    s.layer_spacing_after = float(np.mean(2 * np.pi / ds.kz_peak.values[win]))
    s.contact_number = float(ds.contact_number.values[win].mean())
    return s, ds[list(SERIES_KEPT)]


def _series_grid(series: list[tuple[tuple, xr.Dataset]], scalars: xr.Dataset) -> xr.Dataset:
    """The runs' time series on one grid (start, phi, force, seed, time over the union of the
    runs' times), NaN where a run has no sample, filled run by run: one array per series for
    the whole campaign, where aligning every run's dataset to the whole grid (xr.merge's outer
    join) held one per run, and ran out of memory on a campaign's 200 runs to t = 2600."""
    cells = [scalars.indexes[d] for d in ("start", "phi", "force", "seed")]
    time = np.unique(np.concatenate([ts.time.values for _, ts in series]))
    first = series[0][1]
    grid = {name: np.full([len(c) for c in cells] + [len(time)], np.nan) for name in first.data_vars}
    for key, ts in series:
        at = tuple(c.get_loc(k) for c, k in zip(cells, key))
        where = np.searchsorted(time, ts.time.values)
        for name, values in grid.items():
            values[at + (where,)] = ts[name].values
    coords = {d: scalars[d] for d in ("start", "phi", "force", "seed")}
    coords["time"] = xr.Variable("time", time, first.time.attrs)
    return xr.Dataset({name: (("start", "phi", "force", "seed", "time"), values, first[name].attrs)
                       for name, values in grid.items()}, coords=coords)


def run_cell(path: str) -> dict:
    """The cell of a run file, from its attributes, as merge_runs takes it (phi to three
    decimals, as the sweep's file names give it): for merging run files outside the sweep."""
    with xr.open_dataset(path) as ds:
        a = ds.attrs
    return dict(start=a["start"], phi=f"{a['phi']:.3f}", force=f"{a['force']:g}", seed=str(a["seed"]))


def merge_runs(cells: list[dict], paths: list[str], th: Thresholds, criteria: Criteria = Criteria(),
               plate_area: float = STUDY_PLATE_AREA) -> tuple[xr.Dataset, pd.DataFrame, pd.DataFrame]:
    """(runs dataset over start, phi, force, seed[, time]; per-run table; per-cell table).
    `plate_area` = lx ly of the runs' box: the tables give each force also as the shear
    stress and as the study's force (on its 16 x 16 plate) at that stress. Runs of different
    model parameters are refused (MixedRunsError) before anything is summarised."""
    loaded = [_load(path) for path in paths]
    check_same_model({path: ds for path, (ds, _) in zip(paths, loaded) if ds is not None})
    summaries, series = [], []
    for cell, path, (ds, why) in zip(cells, paths, loaded):
        s, ts = summarise_run(path, cell, th, criteria, plate_area, ds=ds, load_error=why)
        summaries.append(s)
        if ts is not None:
            series.append(((s.start, s.phi, s.force, s.seed), ts))
    runs = run_table(summaries, plate_area)
    idx = ["start", "phi", "force", "seed"]
    scalars = (runs.set_index(idx).drop(columns=["path", "message", "status", "regime", "transient_reason",
                                                 "stress", "study_force"]).to_xarray())
    scalars["stationary"] = scalars["stationary"].fillna(False).astype(bool)
    scalars["regime_code"] = runs.set_index(idx)["regime"].map(REGIME_CODES).fillna(FAILED_CODE).astype(int).to_xarray()
    scalars["regime_code"].attrs = {"flag_values": np.array([FAILED_CODE, *REGIME_CODES.values()]),
                                    "flag_meanings": "failed " + " ".join(REGIMES)}
    ds = xr.merge([scalars, _series_grid(series, scalars)]) if series else scalars
    ds = ds.assign_coords(stress=("force", ds.force.values / plate_area),
                          study_force=("force", study_force(ds.force.values, plate_area)))
    units = {"eta": "m / (d t)", "eta_sem": "m / (d t)", "v_shear_mean": "d / t", "v_shear_sem": "d / t",
             "t_transition": "t", "t_end": "t", "window_start": "t", "max_overlap": "d", "force": "m d / t^2",
             "stress": "m / (d t^2)", "study_force": "m d / t^2", "phi": "1", "n_independent": "1",
             "inefficiency": "samples"}
    for k, u in units.items():
        if k in ds:
            ds[k].attrs["units"] = u
    ds["eta"].attrs["long_name"] = ("effective viscosity F / <v_shear> over the stationary part of v_shear, "
                                    "F the study's force (256 sigma)")
    ds["study_force"].attrs["long_name"] = "force on the study's 16 x 16 plate at the same shear stress"
    ds.attrs["regime_thresholds"] = str(asdict(th))
    ds.attrs["stationarity_criteria"] = str(asdict(criteria))
    ds.attrs["plate_area"] = plate_area
    return ds, runs, cell_table(runs)


def run_table(summaries: list[RunSummary], plate_area: float) -> pd.DataFrame:
    """One row per run (runs.csv), forces also as stress and as the study's force."""
    return with_stress(pd.DataFrame([asdict(s) for s in summaries]), plate_area)


# the columns of the run table a person reads first (`python -m engine summarise`)
RUN_COLUMNS_SHOWN = ["start", "phi", "study_force", "seed", "status", "regime", "t_end", "t_transition",
                     "v_shear_before", "v_shear_mean", "v_shear_sem", "stationary", "eta", "eta_sem", "psi6_after",
                     "S_peak_after", "layer_spacing_after"]


def with_stress(table: pd.DataFrame, plate_area: float) -> pd.DataFrame:
    """`table` with the shear stress F / (lx ly) and the study's force at that stress beside F."""
    at = table.columns.get_loc("force") + 1
    table.insert(at, "stress", table.force / plate_area)
    table.insert(at + 1, "study_force", study_force(table.force, plate_area))
    return table


def seed_scatter(runs: pd.DataFrame, regime: str | None = None) -> tuple[float, int]:
    """The grid's relative seed-to-seed scatter of eta, pooled over its flows (of `regime`, or of
    both flowing regimes) that have two or more stationary runs: r^2 = sum (n_c - 1) s_c^2 /
    eta_c^2 / sum (n_c - 1) (s_c the scatter of a flow's eta, eta_c their mean), and those
    degrees of freedom; (nan, 0) where no flow has two. Seeds of one cell differ by more than
    their own errors (each seed has its own packing and its own plates, and a small box keeps
    them apart for a whole run), so one run's own error understates what another seed would
    give: r eta is a cell's floor (regime_floors says which r)."""
    ok = runs[(runs.status == "ok") & runs.regime.isin([DISORDERED, ORDERED]) & runs.stationary.astype(bool)]
    if regime is not None:
        ok = ok[ok.regime == regime]
    weighted, dof = 0.0, 0
    for _, g in ok.groupby(["start", "phi", "force", "regime"]):
        eta = g.eta.to_numpy(float)
        if len(eta) > 1:
            weighted += (len(eta) - 1) * float(np.var(eta, ddof=1)) / float(np.mean(eta)) ** 2
            dof += len(eta) - 1
    return (math.sqrt(weighted / dof), dof) if dof else (math.nan, 0)


def regime_floors(runs: pd.DataFrame) -> dict[str, tuple[float, int, str]]:
    """Each flowing regime's floor (seed_scatter): (r, dof, what it pools). Ordered flows wander
    more between seeds than disordered ones, so each regime pools its own cells; a regime with
    no cell of two stationary runs takes the floor pooled over both."""
    both = seed_scatter(runs)
    floors = {}
    for regime in (DISORDERED, ORDERED):
        own = seed_scatter(runs, regime)
        floors[regime] = (*own, regime) if own[1] else (*both, "both regimes")
    return floors


def combine_seeds(values: np.ndarray, sem: np.ndarray, scatter: float = math.nan) -> tuple[float, float, str]:
    """Mean of the runs' values, its standard error and what set it: SE^2 = max(s^2, (r mean)^2,
    mean(sem_i^2)) / n, the largest of the cell's own seed scatter s ("seeds", from two runs
    on), the grid's pooled relative scatter r (seed_scatter; "pooled seeds") and the runs' own
    errors ("runs"). One run without r: its own error."""
    n = len(values)
    if n == 0:
        return math.nan, math.nan, ""
    mean = float(np.mean(values))
    variances = {"runs": float(np.mean(np.square(sem)))}
    if n > 1:
        variances["seeds"] = float(np.var(values, ddof=1))
    if math.isfinite(scatter):
        variances["pooled seeds"] = (scatter * mean) ** 2
    basis = max(variances, key=variances.get)
    return mean, math.sqrt(variances[basis] / n), basis


def _flow_numbers(same: pd.DataFrame, scatter: float) -> dict:
    """eta and v_shear over runs of one flowing regime: over the stationary ones, or, where
    none is, over all of them (a transient number, flagged). `scatter`: the regime's floor,
    the grid's pooled relative seed scatter (regime_floors; the relative scatter of v_shear is
    that of eta, F / v_shear)."""
    settled = same[same.stationary.astype(bool)]
    used = settled if len(settled) else same
    eta, eta_sem, basis = combine_seeds(used.eta.to_numpy(float), used.eta_sem.to_numpy(float), scatter)
    v, v_sem, _ = combine_seeds(used.v_shear_mean.to_numpy(float), used.v_shear_sem.to_numpy(float), scatter)
    return {"stationary": bool(len(same) and len(settled) == len(same)),
            "n_stationary": len(settled), "n_transient": len(same) - len(settled),
            "eta_mean": eta, "eta_sem": eta_sem, "v_shear_mean": v, "v_shear_sem": v_sem, "sem_basis": basis,
            "seed_scatter": scatter,
            "n_independent": float(used.n_independent.sum()) if len(used) else math.nan,
            "window_start_mean": float(used.window_start.mean()) if len(used) else math.nan,
            "transient": "; ".join(f"seed {r.seed}: {r.transient_reason}" for r in same.itertuples()
                                   if not r.stationary)}


def _cells(runs: pd.DataFrame):
    """Per (start, phi, F) cell: its keys (with the stress and the study's force), its runs,
    and those of them that are ok."""
    for (start, phi, force), g in runs.groupby(["start", "phi", "force"], sort=True):
        keys = {"start": start, "phi": phi, "force": force, "stress": g.stress.iloc[0],
                "study_force": g.study_force.iloc[0]}
        yield keys, g, g[g.status == "ok"]


def cell_table(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per (start, phi, F) cell: its regime (regimes.cell_regime) and eta over the runs
    of that regime (viscosity.csv, the flow diagram's table)."""
    rows, floors = [], regime_floors(runs)
    for keys, g, ok in _cells(runs):
        regime = cell_regime(list(ok.regime)) if len(ok) else "failed"
        same = ok[(ok.regime == regime) & (regime != JAMMED)]
        mean = lambda col: float(ok[col].mean()) if len(ok) and ok[col].notna().any() else math.nan
        numbers = _flow_numbers(same, floors[regime][0] if regime in floors else math.nan)
        transient = numbers.pop("transient")
        rows.append({
            **keys,
            "n_runs": len(g), "n_ok": len(ok), "regime": regime,
            "n_disordered": int((ok.regime == "disordered").sum()), "n_ordered": int((ok.regime == "ordered").sum()),
            "n_jammed": int((ok.regime == "jammed").sum()),
            **numbers,
            "t_end_max": float(ok.t_end.max()) if len(ok) else math.nan,
            "t_transition_mean": mean("t_transition"),
            "S_k_before": mean("S_k_before"), "S_k_after": mean("S_k_after"), "psi6_after": mean("psi6_after"),
            "S_peak_after": mean("S_peak_after"), "layer_spacing_after": mean("layer_spacing_after"),
            "max_overlap": float(ok.max_overlap.max()) if len(ok) else math.nan,
            "transient": transient,
            "problems": "; ".join(f"seed {r.seed}: {r.status} ({r.message})" for r in g.itertuples() if r.status != "ok"),
        })
    return pd.DataFrame(rows)


def flow_table(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per (start, phi, F, flowing regime) with runs in it (flows.csv, the fits' table):
    eta over that cell's runs of that regime. A cell whose seeds split between disordered and
    ordered flow has a row for each, so each branch's fit keeps its runs whatever the
    cell's majority is. n_ok counts the branch's runs, n_cell the cell's, n_jammed the
    cell's that arrested (the fits leave such a flow out: fits._why_out)."""
    rows, floors = [], regime_floors(runs)
    for keys, _, ok in _cells(runs):
        for regime in (DISORDERED, ORDERED):
            same = ok[ok.regime == regime]
            if not len(same):
                continue
            mean = lambda col: float(same[col].mean()) if same[col].notna().any() else math.nan
            rows.append({**keys, "regime": regime, "n_ok": len(same), "n_cell": len(ok),
                         "n_jammed": int((ok.regime == JAMMED).sum()),
                         "seeds": " ".join(str(s) for s in same.seed), **_flow_numbers(same, floors[regime][0]),
                         "t_end_max": float(same.t_end.max()), "t_transition_mean": mean("t_transition"),
                         "psi6_after": mean("psi6_after"), "S_k_after": mean("S_k_after"),
                         "S_peak_after": mean("S_peak_after"), "layer_spacing_after": mean("layer_spacing_after")})
    return pd.DataFrame(rows, columns=FLOW_COLUMNS)


FLOW_COLUMNS = ["start", "phi", "force", "stress", "study_force", "regime", "n_ok", "n_cell", "n_jammed", "seeds",
                "stationary", "n_stationary", "n_transient", "eta_mean", "eta_sem", "v_shear_mean", "v_shear_sem",
                "sem_basis", "seed_scatter", "n_independent", "window_start_mean", "transient", "t_end_max",
                "t_transition_mean", "psi6_after", "S_k_after", "S_peak_after", "layer_spacing_after"]
