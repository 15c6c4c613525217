"""The ordering rate put to a test. `predict`: from a runs table, the rate at which the
disordered starts of a band of phi at one force order (engine.analysis.ordering: orderings
over the time watched, pooled over the band's cells) and how it changes with time (a Weibull
hazard's shape), and for each run of the band still flowing disordered the chance that it
orders before it is taken on to T_TO, at that constant rate. `check`: the runs taken on, set
beside those chances: which ordered in the time each was watched, and how likely that count
is if the rate held (the Poisson binomial law of a sum of unequal chances).

    python reports/reproduction/predict_ordering.py predict RUNS.csv FORCE PHI_MIN PHI_MAX T_TO OUT.csv
    python reports/reproduction/predict_ordering.py check PREDICTIONS.csv LATER_RUNS.csv [OUT.csv]

Commit the predictions before the runs go on. A run checked before it reaches T_TO counts
for the time it reached: its chance is taken over the part watched, so a campaign can be
checked part way.
"""
import sys

import numpy as np
import pandas as pd

from engine.analysis.ordering import (count_distribution, disordered_starts, hazard_shape, ordered_within,
                                     poisson_rate_interval)
from engine.analysis.regimes import DISORDERED, JAMMED, ORDERED

KEY = ["phi", "study_force", "seed"]


def predict(runs_csv: str, force: float, phi_min: float, phi_max: float, t_to: float, out: str) -> pd.DataFrame:
    runs = pd.read_csv(runs_csv)
    starts = disordered_starts(runs[(runs.study_force == force) & runs.phi.between(phi_min, phi_max)])
    if starts.empty:
        raise SystemExit(f"{runs_csv} has no disordered starts at F = {force:g}, phi {phi_min}-{phi_max}")
    ordered = (starts.regime == ORDERED).to_numpy()
    n, watched = int(ordered.sum()), float(starts.watched.sum())
    rate = n / watched
    low, high = poisson_rate_interval(n, watched)
    print(f"{n} orderings in {watched:g} t watched over {starts.phi.nunique()} cells "
          f"({starts.phi.min()}-{starts.phi.max()}): rate {rate:.3g} per t (95 %: {low:.2g}-{high:.2g})")
    shape = hazard_shape(starts.watched, ordered)
    print(f"the rate's change with time (Weibull hazard ~ t^(beta - 1)): beta = {shape['beta']:.2f} "
          f"(95 %: {shape['beta_low']:.2f}-{shape['beta_high']:.2f}); constant rate: p = {shape['p_constant']:.2g}")
    going_on = starts[(starts.regime == DISORDERED) & (starts.t_end < t_to)]
    table = going_on[KEY].assign(t_from=going_on.t_end, t_to=t_to, rate=rate, rate_low=low, rate_high=high)
    duration = table.t_to - table.t_from
    table["p_order"] = ordered_within(rate, duration)
    table["p_order_low"] = ordered_within(low, duration)
    table["p_order_high"] = ordered_within(high, duration)
    table = table.sort_values(KEY).reset_index(drop=True)
    _print_expectation(table.p_order.to_numpy(), f"of the {len(table)} runs taken on to t = {t_to:g}")
    table.round(6).to_csv(out, index=False)
    return table


def check(predictions_csv: str, later_csv: str, out: str | None = None) -> pd.DataFrame:
    predicted = pd.read_csv(predictions_csv)
    later = pd.read_csv(later_csv)
    later = later[later.start == DISORDERED][KEY + ["regime", "t_transition", "t_end"]]
    table = predicted.merge(later, on=KEY, how="left", validate="one_to_one")
    if table.regime.isna().any():
        missing = table[table.regime.isna()][KEY].to_dict("records")
        raise SystemExit(f"{later_csv} lacks the runs {missing}")
    stopped = np.where(table.regime == JAMMED, table.t_transition, np.inf)    # an arrested run orders no more
    table["watched_to"] = np.minimum.reduce([table.t_end, table.t_to, stopped])
    table["ordered"] = ((table.regime == ORDERED) & (table.t_transition > table.t_from)
                        & (table.t_transition <= table.watched_to))
    table["p_watched"] = ordered_within(table.rate, (table.watched_to - table.t_from).clip(lower=0))
    n = int(table.ordered.sum())
    _print_expectation(table.p_watched.to_numpy(), f"of the {len(table)} runs, as far as they were watched", n)
    with pd.option_context("display.width", 200):
        print(table[KEY + ["t_from", "watched_to", "regime", "t_transition", "p_watched", "ordered"]]
              .round(4).to_string(index=False))
    if out:
        table.round(6).to_csv(out, index=False)
    return table


def _print_expectation(p: np.ndarray, whom: str, observed: int | None = None) -> None:
    pmf = count_distribution(p)
    line = f"expected orderings {whom}: {p.sum():.2f} (none: p = {pmf[0]:.3g})"
    if observed is not None:
        line += (f"; {observed} came: P(N <= {observed}) = {pmf[:observed + 1].sum():.3g}, "
                 f"P(N >= {observed}) = {pmf[observed:].sum():.3g}")
    print(line)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["predict"] and len(args) == 7:
        predict(args[1], float(args[2]), float(args[3]), float(args[4]), float(args[5]), args[6])
    elif args[:1] == ["check"] and len(args) in (3, 4):
        check(*args[1:])
    else:
        sys.exit(__doc__)
