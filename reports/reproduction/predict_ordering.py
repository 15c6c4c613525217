"""The ordering rate put to a test. `predict`: from a runs table, the rate at which the
disordered starts of a band of phi at one force order (engine.analysis.ordering: orderings
over the time watched, pooled over the band's cells) and how it changes with time (a Weibull
hazard's shape), and for each run of the band still flowing disordered the chance that it
orders before it is taken on to T_TO, at that constant rate (with `weibull`: under the
Weibull hazard fitted, t^(beta - 1) from t = 0, its chance's interval over shape and scale
together). `check`: the runs taken on, set beside those chances: which ordered in the time
each was watched, and how likely that count is if the hazard held (the Poisson binomial law
of a sum of unequal chances); a run that ordered is counted both to where it was stopped and
over its whole window (as it would stand at T_TO: the end test; read part way, with other
runs short of T_TO, that second count's P runs low).
`walls`: do a run's walls pick whether it orders? Each disordered start of the band gets the
gap to its walls' own phi_c (the seed-shift fit of RUNS.csv over CONFIG's fit window; a seed
the fit has no shift for takes WALLS.csv's, fitted there or else predicted from its plates,
walls.py), and the risk-set test (engine.analysis.ordering.risk_set_test, whatever the rate
does with time) asks whether the gap, and whether lying in the window LOW-HIGH of it (by
default 0.006-0.010, the window of the eighteenth session's predictions_ordering.csv), picks
the runs that order (and, where the band spans cells, whether phi itself does). `split`: did
the rate fall after T_SPLIT? The orderings and the time watched before and after it, over the
band's disordered starts, and the chance of so few after if one rate held
(engine.analysis.ordering.split_test). `project`: carried past the times watched, the chance
that a run still disordered at T_FROM orders by T_TO under the Weibull hazard fitted to the
band, at its shape and its interval's ends, with the interval over shape and scale together,
and at the constant rate with its rate's interval (an extrapolation; T_FROM = 0: the fraction
of the band's flowing walls ordered by T_TO).
`survival`: the band's fraction still disordered against t (Kaplan-Meier, arrests and ends
counted as watches cut off) beside the Weibull fit and the constant rate, drawn to T_STUDY
(OUT_STEM.png), and its table printed.

    python reports/reproduction/predict_ordering.py predict RUNS.csv FORCE PHI_MIN PHI_MAX T_TO OUT.csv [weibull]
    python reports/reproduction/predict_ordering.py check PREDICTIONS.csv LATER_RUNS.csv [OUT.csv]
    python reports/reproduction/predict_ordering.py walls CONFIG RUNS.csv WALLS.csv FORCE PHI_MIN PHI_MAX [LOW HIGH]
    python reports/reproduction/predict_ordering.py split RUNS.csv FORCE PHI_MIN PHI_MAX T_SPLIT
    python reports/reproduction/predict_ordering.py project RUNS.csv FORCE PHI_MIN PHI_MAX T_FROM T_TO
    python reports/reproduction/predict_ordering.py survival RUNS.csv FORCE PHI_MIN PHI_MAX T_STUDY OUT_STEM

Commit the predictions before the runs go on. A run checked before it reaches T_TO counts
for the time it reached: its chance is taken over the part watched, so a campaign can be
checked part way.
"""
import sys

import numpy as np
import pandas as pd
import yaml

from engine.analysis import figures
from engine.analysis.fits import fit_divergence_shifted, shift_predictions
from engine.analysis.ordering import (count_distribution, disordered_starts, hazard_shape, kaplan_meier, ordered_within,
                                     poisson_rate_interval, risk_set_test, split_test,
                                     weibull_chance, weibull_ordered_within, weibull_projection, weibull_scale)
from engine.analysis.regimes import DISORDERED, JAMMED, ORDERED

KEY = ["phi", "study_force", "seed"]


def band_starts(runs: pd.DataFrame, force: float, phi_min: float, phi_max: float) -> pd.DataFrame:
    """The band's disordered starts (runs.csv's rows at FORCE, PHI_MIN <= phi <= PHI_MAX), each
    with its time watched."""
    return disordered_starts(runs[(runs.study_force == force) & runs.phi.between(phi_min, phi_max)])


def predict(runs_csv: str, force: float, phi_min: float, phi_max: float, t_to: float, out: str,
            hazard: str = "constant") -> pd.DataFrame:
    if hazard not in ("constant", "weibull"):
        raise SystemExit(f"hazard {hazard!r}: 'constant' or 'weibull'")
    starts = band_starts(pd.read_csv(runs_csv), force, phi_min, phi_max)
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
    if hazard == "constant":
        duration = table.t_to - table.t_from
        table["p_order"] = ordered_within(rate, duration)
        table["p_order_low"] = ordered_within(low, duration)
        table["p_order_high"] = ordered_within(high, duration)
    else:       # the fitted Weibull hazard, its interval over shape and scale together
        watched = starts.watched.to_numpy(float)
        table["beta"] = shape["beta"]
        table["lam"] = weibull_scale(watched, ordered, shape["beta"])
        ends = [weibull_projection(watched, ordered, r.t_from, t_to) for r in table.itertuples()]
        table["p_order"] = [e["q"] for e in ends]
        table["p_order_low"] = [e["q_low"] for e in ends]
        table["p_order_high"] = [e["q_high"] for e in ends]
    table = table.sort_values(KEY).reset_index(drop=True)
    _print_expectation(table.p_order.to_numpy(), f"of the {len(table)} runs taken on to t = {t_to:g} "
                                                 f"({hazard} hazard)")
    # lam to its full precision: of order 1e-3 per t^beta, six decimals would leave it three digits
    table.round({c: 6 for c in table.columns if c != "lam"}).to_csv(out, index=False)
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
    table["p_watched"] = _predicted_chance(table, table.watched_to.clip(lower=table.t_from))
    # a run that ordered is ordered at t_to too, however soon it was stopped after its jump:
    # over its whole window it counts as the prediction's p_order did (the stage's end test)
    table["p_window"] = np.where(table.ordered, _predicted_chance(table, table.t_to), table.p_watched)
    n = int(table.ordered.sum())
    _print_expectation(table.p_watched.to_numpy(), f"of the {len(table)} runs, as far as they were watched", n)
    _print_expectation(table.p_window.to_numpy(), "with each run that ordered counted over its whole window", n)
    with pd.option_context("display.width", 200):
        print(table[KEY + ["t_from", "watched_to", "regime", "t_transition", "p_watched", "ordered"]]
              .round(4).to_string(index=False))
    if out:
        table.round(6).to_csv(out, index=False)
    return table


def _predicted_chance(table: pd.DataFrame, t_until) -> np.ndarray:
    """The chance, as the prediction file states its hazard, that each run orders between its
    t_from and t_until: at the constant rate, or under the Weibull hazard (beta, lam columns)."""
    if "beta" in table:
        return weibull_chance(table.lam, table.beta, table.t_from, t_until)
    return ordered_within(table.rate, np.asarray(t_until, float) - table.t_from)


def walls(config: str, runs_csv: str, walls_csv: str, force: float, phi_min: float, phi_max: float,
          low: float = 0.006, high: float = 0.010) -> pd.DataFrame:
    runs = pd.read_csv(runs_csv)
    fit_window = yaml.safe_load(open(config))["fits"]
    fit = fit_divergence_shifted(runs, fit_window["phi_min"], fit_window["phi_max"])
    if fit["status"] != "ok":
        raise SystemExit(f"{runs_csv} gives no seed-shift fit: {fit['status']}")
    fitted = {s["seed"] for s in fit["shifts"]}
    other = {int(w.seed): (w.d_seed if np.isfinite(w.d_seed) else w.d_predicted, w.d_predicted_err)
             for w in pd.read_csv(walls_csv).itertuples() if int(w.seed) not in fitted}
    starts = band_starts(runs, force, phi_min, phi_max)
    gaps = shift_predictions(fit, starts, other)[KEY + ["gap"]]
    table = starts[KEY + ["regime", "watched"]].merge(gaps, on=KEY, how="left", validate="one_to_one")
    if table.gap.isna().any():
        raise SystemExit(f"no shift for the seeds {sorted(set(table.seed[table.gap.isna()]))}: "
                         f"neither the fit nor {walls_csv} has them")
    table["in_window"] = table.gap.between(low, high)
    ordered = (table.regime == ORDERED).to_numpy()
    with pd.option_context("display.width", 200):
        print(table.sort_values("gap").round(5).to_string(index=False))
    for inside, part in table.groupby("in_window"):
        print(f"{'inside' if inside else 'outside'} the window {low:g}-{high:g}: {int((part.regime == ORDERED).sum())} "
              f"of {len(part)} runs ordered in {part.watched.sum():g} t watched")
    covariates = [("the gap to the walls' own phi_c", table.gap), (f"the window {low:g}-{high:g}", table.in_window)]
    if table.phi.nunique() > 1:       # phi itself, where the band spans cells
        covariates.append(("phi", table.phi))
    for name, covariate in covariates:
        test = risk_set_test(table.watched, ordered, covariate)
        print(f"risk-set test of {name}: {test['n_ordered']} orderings, score {test['score']:+.4g}, "
              f"z = {test['z']:+.2f}, p = {test['p']:.3g}")
    return table


def split(runs_csv: str, force: float, phi_min: float, phi_max: float, t_split: float) -> dict:
    starts = band_starts(pd.read_csv(runs_csv), force, phi_min, phi_max)
    test = split_test(starts.watched, starts.regime == ORDERED, t_split)
    print(f"before t = {t_split:g}: {test['n_before']} orderings in {test['watched_before']:g} t watched; "
          f"after: {test['n_after']} in {test['watched_after']:g} t, rate {test['rate_after']:.3g} per t "
          f"(95 %: {test['rate_after_low']:.2g}-{test['rate_after_high']:.2g})")
    print(f"so few after t = {t_split:g} at one rate throughout: p = {test['p_fewer_after']:.3g}")
    return test


def project(runs_csv: str, force: float, phi_min: float, phi_max: float, t_from: float, t_to: float) -> dict:
    starts = band_starts(pd.read_csv(runs_csv), force, phi_min, phi_max)
    ordered = starts.regime == ORDERED
    shape = hazard_shape(starts.watched, ordered)
    chances = {}
    for name in ["beta", "beta_low", "beta_high"]:
        chances[name] = float(weibull_ordered_within(starts.watched, ordered, shape[name], t_from, t_to))
        print(f"{name} = {shape[name]:.2f}: a run disordered at t = {t_from:g} orders by {t_to:g} with chance "
              f"{chances[name]:.2f}")
    both = weibull_projection(starts.watched, ordered, t_from, t_to)
    chances.update(weibull_low=both["q_low"], weibull_high=both["q_high"])
    print(f"the Weibull fit's chance {both['q']:.2f} with its 95 % interval over shape and scale together "
          f"(profile likelihood): {both['q_low']:.2f}-{both['q_high']:.2f}")
    n, watched = int(ordered.sum()), float(starts.watched.sum())
    chances["constant"] = float(ordered_within(n / watched, t_to - t_from))
    chances["constant_low"], chances["constant_high"] = (float(ordered_within(k, t_to - t_from))
                                                         for k in poisson_rate_interval(n, watched))
    print(f"constant rate (beta = 1): {chances['constant']:.2f} (95 %, the rate's exact interval: "
          f"{chances['constant_low']:.2f}-{chances['constant_high']:.2f})")
    return chances


def survival(runs_csv: str, force: float, phi_min: float, phi_max: float, t_study: float, out_stem: str) -> pd.DataFrame:
    starts = band_starts(pd.read_csv(runs_csv), force, phi_min, phi_max)
    ordered = (starts.regime == ORDERED).to_numpy()
    watched = starts.watched.to_numpy(float)
    km = kaplan_meier(watched, ordered)
    with pd.option_context("display.width", 200):
        print(km.round(4).to_string(index=False))
    shape = hazard_shape(watched, ordered)
    grid = np.linspace(0.0, t_study, 400)
    curve = lambda beta: (grid, 1.0 - weibull_ordered_within(watched, ordered, beta, 0.0, grid))
    weibull = f"Weibull fit, beta = {shape['beta']:.2f} ({shape['beta_low']:.2f}-{shape['beta_high']:.2f})"
    curves = {weibull: curve(shape["beta"]), f"constant rate {ordered.sum() / watched.sum():.2g} per t": curve(1.0)}
    band_t = grid[1::5]
    ends = [weibull_projection(watched, ordered, 0.0, t) for t in band_t]
    bands = {weibull: (band_t, [1.0 - e["q_high"] for e in ends], [1.0 - e["q_low"] for e in ends])}
    with figures.small_pngs_only():      # the PNG is the report's
        figures.fig_ordering_survival(km, watched[~ordered], curves, float(watched.max()), t_study, out_stem,
                                      f"F = {force:g}, phi = {phi_min:g}-{phi_max:g}: disordered starts", bands)
    return km


def _print_expectation(p: np.ndarray, whom: str, observed: int | None = None) -> None:
    pmf = count_distribution(p)
    line = f"expected orderings {whom}: {p.sum():.2f} (none: p = {pmf[0]:.3g})"
    if observed is not None:
        line += (f"; {observed} came: P(N <= {observed}) = {pmf[:observed + 1].sum():.3g}, "
                 f"P(N >= {observed}) = {pmf[observed:].sum():.3g}")
    print(line)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["predict"] and len(args) in (7, 8):
        predict(args[1], float(args[2]), float(args[3]), float(args[4]), float(args[5]), *args[6:])
    elif args[:1] == ["check"] and len(args) in (3, 4):
        check(*args[1:])
    elif args[:1] == ["walls"] and len(args) in (7, 9):
        walls(*args[1:4], *map(float, args[4:]))
    elif args[:1] == ["split"] and len(args) == 6:
        split(args[1], *map(float, args[2:]))
    elif args[:1] == ["project"] and len(args) == 7:
        project(args[1], *map(float, args[2:]))
    elif args[:1] == ["survival"] and len(args) == 7:
        survival(args[1], *map(float, args[2:6]), args[6])
    else:
        sys.exit(__doc__)
