"""Does disordered flow near jamming creep? v_shear's slope over t >= T_FROM in each run of
RUNS.csv (draw.py's runs.csv) that flows disordered from a disordered start to MIN_T_END or
beyond, read from its file or checkpoint (RUNS.csv's path, under the directory that holds the
campaign's working copy, as draw.py names them) up to RUNS.csv's t_end, so that a run taken
on since draw.py ran gives the same row.

    python reports/reproduction/creep.py CONFIG RUNS.csv ROOT FORCE PHI_MIN PHI_MAX T_FROM MIN_T_END OUT.csv
    # e.g. config/reproduction.yaml reports/reproduction/mid-h0.35/runs.csv /work 100000 0.619 0.627 300 450 creep.csv

Per run: v's relative slope (per 1000 t) by least squares over means of 50 t blocks (blocks
much longer than v's correlation time, so their scatter gives the slope's error), the same
slope of psi6, of the k_z-scan peak and of the contact number (does the structure drift with
v?), and the stationarity test's drift between halves (runs.csv). Pooled: the slopes' mean with the error
of their scatter (walls differ), their mean weighted by their own errors (the long runs'
slopes count most) with its chi2, and a sign test of the drifts (a stationary flow's drift is
as often negative as positive). Beside them, the pipeline's stationarity test (CONFIG's
criteria) run again on the series from T_FROM on only: its eta, whether it passes, and how
far its eta lies from the pipeline's (whose window starts where the equilibration test puts
it, often at t < 50), and the seed-shift fit (CONFIG's phi window) with these windows in
place of the pipeline's for the band's long runs: what a later window start would change."""
import os
import sys
import tempfile

import numpy as np
import pandas as pd
import xarray as xr
import yaml
from scipy import stats

from engine.analysis.fits import fit_divergence_shifted
from engine.analysis.merge import viscosity
from engine.analysis.ordering import disordered_starts
from engine.analysis.regimes import DISORDERED
from engine.analysis.stationarity import Criteria
from engine.simulation import write_run_from_checkpoint

BLOCK = 50.0
STRUCTURE = ("psi6", "S_peak", "contact_number")     # does the structure drift with v?


def run_file(root: str, path: str, scratch: str) -> str:
    """A run's file: RUNS.csv's path under root, written from its checkpoint if that is what it
    names, or if the file is gone because the run is being taken on (Snakemake removes a job's
    output while it runs; the checkpoint holds the series to t_end and beyond)."""
    path = os.path.join(root, path)
    if path.endswith(".nc"):
        if os.path.exists(path):
            return path
        path = path.replace(f"{os.sep}results{os.sep}runs{os.sep}", f"{os.sep}results{os.sep}checkpoints{os.sep}")[:-3] + ".npz"
    out = os.path.join(scratch, os.path.basename(path)[: -len(".npz")] + ".nc")
    write_run_from_checkpoint(path, out)
    return out


def creep(time: np.ndarray, v: np.ndarray, t_from: float) -> tuple[float, float]:
    """A series' slope over t >= t_from relative to its mean, per 1000 t, and its standard error."""
    edges = np.arange(t_from, time[-1] + 1e-9, BLOCK)
    mids = (edges[:-1] + edges[1:]) / 2
    means = np.array([v[(time >= a) & (time < a + BLOCK)].mean() for a in edges[:-1]])
    fit = stats.linregress(mids, means)
    scale = 1000.0 / means.mean()
    return fit.slope * scale, fit.stderr * scale


def weighted_mean(slopes: pd.Series, errors: pd.Series) -> tuple[float, float, float]:
    """The slopes' mean weighted by their own errors (the long runs count most), its error,
    and chi2 about it (whether the walls' slopes differ by more than those errors)."""
    w = errors.to_numpy(float) ** -2.0
    mean = float(np.sum(w * slopes.to_numpy(float)) / w.sum())
    return mean, float(w.sum() ** -0.5), float(np.sum(w * (slopes.to_numpy(float) - mean) ** 2))


def late_window(time: np.ndarray, v: np.ndarray, t_from: float, criteria: Criteria) -> dict:
    """The pipeline's stationarity test (Criteria.judge, as merge.summarise_run runs it) on v over
    t >= t_from only: v's mean, its error, the halves' drift and '' if it passes, else why."""
    st, why = criteria.judge(time, v, t_from)
    return {"v_late": st.mean, "v_late_sem": st.sem, "late_window_start": st.t_start, "late_drift_se": st.drift,
            "late_transient_reason": why}


def with_late_windows(runs: pd.DataFrame, table: pd.DataFrame) -> pd.DataFrame:
    """runs with each of table's runs (disordered starts) given its late window's v, eta,
    their errors and its verdict in place of the pipeline's window's."""
    late = runs.copy()
    for c in table.itertuples():
        i = late.index[(late.start == DISORDERED) & np.isclose(late.phi, c.phi) & (late.study_force == c.study_force)
                       & (late.seed == c.seed)]
        late.loc[i, ["v_shear_mean", "v_shear_sem", "eta", "eta_sem", "drift", "stationary", "transient_reason"]] = \
            [c.v_late, c.v_late_sem, c.eta_late, c.eta_late_sem, c.late_drift_se, c.late_transient_reason == "",
             c.late_transient_reason]
    return late


def main(config, runs_csv, root, force, phi_min, phi_max, t_from, min_t_end, out):
    cfg = yaml.safe_load(open(config))
    criteria = Criteria.from_config(cfg["stationarity"])
    force, phi_min, phi_max, t_from, min_t_end = map(float, (force, phi_min, phi_max, t_from, min_t_end))
    if min_t_end < t_from + 3 * BLOCK:
        sys.exit(f"MIN_T_END must be at least T_FROM + {3 * BLOCK:g}: a slope wants three {BLOCK:g} t blocks")
    all_runs = pd.read_csv(runs_csv)
    starts = disordered_starts(all_runs[(all_runs.study_force == force) & all_runs.phi.between(phi_min, phi_max)])
    runs = starts[(starts.regime == DISORDERED) & (starts.t_end >= min_t_end)]
    if not len(runs):
        raise SystemExit(f"{runs_csv} has no disordered flow to t >= {min_t_end:g} at F = {force:g}, "
                         f"phi {phi_min}-{phi_max}")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for r in runs.sort_values(["phi", "seed"]).itertuples():
            with xr.open_dataset(run_file(root, r.path, scratch)) as ds:
                kept = ds.time.values <= r.t_end + 1e-9
                time, v = ds.time.values[kept], ds.v_shear.values[kept]
                structure = {name: creep(time, ds[name].values[kept], t_from) for name in STRUCTURE}
            slope, err = creep(time, v, t_from)
            late = late_window(time, v, t_from, criteria)
            eta_late, eta_late_sem = viscosity(r.study_force, late["v_late"], late["v_late_sem"])
            rows.append({"phi": r.phi, "study_force": force, "seed": r.seed, "t_end": r.t_end,
                         "v_mean": r.v_shear_mean, "slope_per_1000t": slope, "slope_err": err, "drift_se": r.drift,
                         "stationary": r.stationary, "window_start": r.window_start, "eta": r.eta,
                         **late, "eta_late": eta_late, "eta_late_sem": eta_late_sem,
                         **{f"{name}_slope": sl for name, (sl, _) in structure.items()},
                         **{f"{name}_slope_err": e for name, (_, e) in structure.items()}})
    table = pd.DataFrame(rows)
    table["eta_late_shift"] = table.eta_late / table.eta - 1
    table.round(5).to_csv(out, index=False)
    mean, err = table.slope_per_1000t.mean(), table.slope_per_1000t.std(ddof=1) / np.sqrt(len(table))
    w_mean, w_err, chi2 = weighted_mean(table.slope_per_1000t, table.slope_err)
    positive = int((table.drift_se > 0).sum())
    sign_p = stats.binomtest(positive, len(table), 0.5, alternative="greater").pvalue
    shown = ["phi", "seed", "t_end", "slope_per_1000t", "slope_err", "drift_se", "stationary", "window_start",
             "eta", "eta_late", "eta_late_sem", "late_drift_se", "eta_late_shift"]
    print(table[shown].round(4).to_string(index=False))
    print(f"{len(table)} runs: v's relative slope over t >= {t_from:g}: {mean * 100:+.2f} % per 1000 t "
          f"± {err * 100:.2f} (mean and scatter), {w_mean * 100:+.2f} ± {w_err * 100:.2f} weighted by their errors "
          f"(chi2 {chi2:.1f} on {len(table) - 1} dof); drifts positive in {positive} of {len(table)} "
          f"(sign test, one-sided: p = {sign_p:.3f})")
    for name in STRUCTURE:
        sl, e, c2 = weighted_mean(table[f"{name}_slope"], table[f"{name}_slope_err"])
        print(f"{name}'s relative slope over t >= {t_from:g}: {sl * 100:+.2f} ± {e * 100:.2f} % per 1000 t weighted "
              f"(chi2 {c2:.1f} on {len(table) - 1} dof), positive in {int((table[f'{name}_slope'] > 0).sum())} "
              f"of {len(table)}")
    late_ok = table.late_transient_reason.fillna("") == ""
    print(f"window from t = {t_from:g}: {int(late_ok.sum())} of {len(table)} pass the stationarity test "
          f"(the pipeline's windows: {int(table.stationary.sum())}); eta from it lies "
          f"{table.eta_late_shift.min() * 100:+.1f} % to {table.eta_late_shift.max() * 100:+.1f} % from the pipeline's "
          f"(median {table.eta_late_shift.median() * 100:+.1f} %)")
    window = cfg["fits"]["phi_min"], cfg["fits"]["phi_max"]
    for name, rows_used in (("the pipeline's windows", all_runs), (f"windows from t = {t_from:g} for these runs",
                                                                   with_late_windows(all_runs, table))):
        fit = fit_divergence_shifted(rows_used, *window)
        if fit["status"] != "ok":
            print(f"seed-shift fit, {name}: {fit['status']}")
            continue
        phi_c = next((c for c in fit["phi_c"] if c["study_force"] == force), None)
        at_force = f"phi_c({force:g}) = {phi_c['phi_c']:.4f} ± {phi_c['phi_c_err']:.4f}" if phi_c else ""
        print(f"seed-shift fit, {name}: {fit['n_cells']} runs, b = {fit['b']:.4f} ± {fit['b_err']:.4f}, {at_force}")


if __name__ == "__main__":
    if len(sys.argv) != 10:
        sys.exit(__doc__)
    main(*sys.argv[1:])
