"""The seed-shift fit put to a test: from an earlier runs table, predict each new run of a
later one (a cell, a seed, both already in the earlier fit, the run not), and set the
prediction beside what the run gave.

The earlier fit gives each seed's walls their own jamming point phi_c(F) + d_seed; a run
above it is predicted to arrest, one below it to flow with eta = A(F) (phi_c(F) + d_seed -
phi)^-b. Only disordered starts, at the earlier fit's forces, of seeds it has a shift for.

    python reports/reproduction/predict.py EARLIER_RUNS.csv LATER_RUNS.csv OUT.csv PHI_MIN PHI_MAX
    # e.g. the twelfth session's table (git show 9676f96:reports/reproduction/mid-h0.35/runs.csv)
"""
import sys

import numpy as np
import pandas as pd

from engine.analysis.fits import fit_divergence_shifted

KEY = ["phi", "study_force", "seed"]


def predictions(earlier: pd.DataFrame, later: pd.DataFrame, phi_min: float, phi_max: float) -> pd.DataFrame:
    fit = fit_divergence_shifted(earlier, phi_min, phi_max)
    if fit["status"] != "ok":
        raise SystemExit(f"the earlier table gives no shift fit: {fit['status']}")
    shift = {s["seed"]: s["shift"] for s in fit["shifts"]}
    by_force = {c["study_force"]: c for c in fit["phi_c"]}
    disordered = lambda t: t[t.start == "disordered"]
    old = set(map(tuple, disordered(earlier)[KEY].to_numpy()))
    new = disordered(later)
    new = new[[tuple(k) not in old for k in new[KEY].to_numpy()]]
    new = new[new.study_force.isin(list(by_force)) & new.seed.isin(list(shift))]
    rows = []
    for r in new.sort_values(KEY).itertuples():
        c = by_force[r.study_force]
        own = c["phi_c"] + shift[r.seed]
        gap = own - r.phi
        eta = c["A"] * gap ** -fit["b"] if gap > 0 else np.inf
        rows.append({"phi": r.phi, "study_force": r.study_force, "seed": r.seed, "own_phi_c": own, "gap": gap,
                     "predicted": "flows" if gap > 0 else "arrests", "eta_predicted": eta,
                     "regime": r.regime, "stationary": r.stationary, "t_end": r.t_end, "eta": r.eta,
                     "eta_sem": r.eta_sem, "eta_ratio": r.eta / eta if gap > 0 and np.isfinite(r.eta) else np.nan})
    return pd.DataFrame(rows)


if __name__ == "__main__":
    earlier, later, out, lo, hi = sys.argv[1:6]
    table = predictions(pd.read_csv(earlier), pd.read_csv(later), float(lo), float(hi))
    table.round(5).to_csv(out, index=False)
    with pd.option_context("display.width", 200):
        print(table.round(4).to_string(index=False))
