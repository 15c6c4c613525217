"""The seed-shift fit put to a test: fit an earlier runs table, and set each run of a later
one that the earlier fit did not see beside what it predicted for that run
(fits.shift_predictions: each seed's walls have their own jamming point phi_c(F) + d_seed;
above it a run arrests, below it it flows with eta = A(F) (phi_c(F) + d_seed - phi)^-b).

    python reports/reproduction/predict.py EARLIER_RUNS.csv LATER_RUNS.csv OUT.csv PHI_MIN PHI_MAX [WALLS_CSV]
    # e.g. the twelfth session's table (git show 9676f96:reports/reproduction/mid-h0.35/runs.csv)

LATER_RUNS.csv may be runs not yet run: columns start, phi, study_force and seed are enough,
and the prediction (with its error, log_eta_err) is written before there is anything to
set beside it. `predicted_by_band` is the same fit's word with the earlier runs' arrest band
(fits.arrest_band): they arrest a little short of their own phi_c. WALLS_CSV (walls.py) gives
seeds never run a shift from their walls alone, so that their runs are predicted too.
"""
import sys

import pandas as pd

from engine.analysis.fits import arrest_band, fit_divergence_shifted, predicted_by_band, shift_predictions

KEY = ["start", "phi", "study_force", "seed"]
MEASURED = ["regime", "stationary", "t_end", "eta", "eta_sem"]     # what a run not yet run lacks


def main(earlier_csv: str, later_csv: str, out: str, phi_min: float, phi_max: float,
         walls_csv: str | None = None) -> None:
    earlier, later = pd.read_csv(earlier_csv), pd.read_csv(later_csv)
    later = later.reindex(columns=list(later.columns) + [c for c in MEASURED if c not in later.columns])
    fit = fit_divergence_shifted(earlier, phi_min, phi_max)
    if fit["status"] != "ok":
        raise SystemExit(f"{earlier_csv} gives no seed-shift fit: {fit['status']}")
    seen = set(map(tuple, earlier[KEY].to_numpy()))
    unseen = later[[tuple(k) not in seen for k in later[KEY].to_numpy()]]
    new_shifts = {}
    if walls_csv:       # seeds the fit has no shift for, their walls' predicted shift (walls.py)
        walls = pd.read_csv(walls_csv)
        new_shifts = {int(w.seed): (w.d_predicted, w.d_predicted_err) for w in walls.itertuples()}
    table = shift_predictions(fit, unseen, new_shifts)
    band = arrest_band(shift_predictions(fit, earlier))
    table.insert(table.columns.get_loc("predicted") + 1, "predicted_by_band",
                 [predicted_by_band(g, band) for g in table.gap])
    print(f"the earlier runs arrest up to {band['arrested_max_gap']:.4f} below their own phi_c "
          f"and flow from {band['flowing_min_gap']:.4f}")
    table.round(5).to_csv(out, index=False)
    with pd.option_context("display.width", 200):
        print(table.round(4).to_string(index=False))


if __name__ == "__main__":
    if len(sys.argv) not in (6, 7):
        sys.exit(__doc__)
    main(*sys.argv[1:4], float(sys.argv[4]), float(sys.argv[5]), *sys.argv[6:])
