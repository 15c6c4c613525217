"""The ordering rate of a cell's disordered starts: exact Poisson intervals, each run watched
until it orders, arrests or ends, the rate of exponential waiting times given back, the count
of unequal chances, the hazard's shape, the risk-set test of what picks the runs that order,
and reports/reproduction/predict_ordering.py."""
import numpy as np
import pandas as pd
import pytest

from conftest import report_tool
from engine.analysis.ordering import (count_distribution, hazard_shape, ordered_within, ordering_rates,
                                     kaplan_meier, poisson_rate_interval, risk_set_test, split_test,
                                     watched_until, weibull_ordered_within, weibull_projection)


def test_the_poisson_interval_is_garwoods():
    # the tabulated exact 95 % limits of a count: 0 -> (0, 3.689), 2 -> (0.242, 7.225), 10 -> (4.795, 18.39)
    for n, low, high in [(0, 0.0, 3.6889), (2, 0.2422, 7.2247), (10, 4.7954, 18.3904)]:
        lo, hi = poisson_rate_interval(n, 1.0)
        assert lo == pytest.approx(low, abs=1e-4) and hi == pytest.approx(high, abs=1e-4)
    assert poisson_rate_interval(2, 100.0) == pytest.approx(tuple(x / 100 for x in poisson_rate_interval(2, 1.0)))


def _runs(regime, t_transition, t_end, start="disordered", phi=0.624, force=1e5):
    n = len(regime)
    return pd.DataFrame(dict(start=[start] * n if isinstance(start, str) else start, phi=phi, study_force=force,
                             seed=np.arange(1, n + 1), regime=regime, t_transition=t_transition, t_end=t_end))


def test_each_run_is_watched_until_it_orders_arrests_or_ends():
    runs = _runs(["ordered", "jammed", "disordered"], [114.0, 2.5, np.nan], [300.0, 22.5, 647.5])
    np.testing.assert_array_equal(watched_until(runs), [114.0, 2.5, 647.5])
    with_others = pd.concat([runs, _runs(["ordered", "failed"], [np.nan, np.nan], [300.0, 0.0],
                                         start=["ordered", "disordered"])])
    (cell,) = ordering_rates(with_others, 8000).itertuples()       # ordered starts and failed runs left out
    assert (cell.n_runs, cell.n_ordered, cell.n_arrested, cell.watched) == (3, 1, 1, 114.0 + 2.5 + 647.5)
    assert cell.rate == pytest.approx(1 / 764.0)
    assert cell.longest == 647.5


def test_the_rate_of_exponential_waiting_times_cut_off_at_unequal_ends_is_given_back():
    rng = np.random.default_rng(7)
    k = 1e-3
    covered, rates = 0, []
    for i in range(400):
        wait = rng.exponential(1 / k, 30)
        end = rng.uniform(200, 2000, 30)            # runs of unequal length, most cut off before ordering
        ordered = wait < end
        runs = _runs(np.where(ordered, "ordered", "disordered"), np.where(ordered, wait, np.nan), end)
        (cell,) = ordering_rates(runs, 8000).itertuples()
        rates.append(cell.rate)
        covered += cell.rate_low <= k <= cell.rate_high
    assert np.mean(rates) == pytest.approx(k, rel=0.05)
    assert 0.92 <= covered / 400 <= 0.99         # a 95 % interval (exact intervals cover a little more)
    # with one run per cell that never orders the interval is still bounded above
    (cell,) = ordering_rates(_runs(["disordered"], [np.nan], [600.0]), 100).itertuples()
    assert cell.rate == 0 and cell.rate_high == pytest.approx(3.6889 / 600, rel=1e-4)
    assert cell.ordered_by_100 == 0 and cell.ordered_by_100_high == pytest.approx(1 - np.exp(-3.6889 / 6), rel=1e-4)


def test_the_count_of_unequal_chances_is_the_poisson_binomial_law():
    from itertools import product
    from scipy.stats import binom
    np.testing.assert_allclose(count_distribution([0.3] * 6), binom.pmf(np.arange(7), 6, 0.3), rtol=1e-12)
    p = np.array([0.1, 0.356, 0.2, 0.9, 0.05])
    brute = np.zeros(len(p) + 1)
    for outcome in product([0, 1], repeat=len(p)):      # every outcome's chance, by its count
        o = np.array(outcome)
        brute[o.sum()] += np.prod(np.where(o == 1, p, 1 - p))
    np.testing.assert_allclose(count_distribution(p), brute, rtol=1e-12)
    assert ordered_within(1e-3, np.log(2) / 1e-3) == pytest.approx(0.5)
    assert ordered_within(0.0, 700.0) == 0.0


@pytest.mark.parametrize("beta", [0.5, 1.0, 2.0])
def test_a_rate_that_falls_holds_or_rises_with_time_is_told_by_its_hazard_shape(beta):
    """Weibull waits (survival exp(-lam t^beta)) cut off at unequal ends: beta given back, its
    interval covering it about 95 % of the time, and the constant rate rejected only when it
    does not hold."""
    rng = np.random.default_rng(11)
    lam = 1e-3 ** beta                   # the median wait near 700 t whatever beta
    covered, betas, rejected = 0, [], 0
    for i in range(200):
        wait = (rng.exponential(1.0, 40) / lam) ** (1 / beta)
        end = rng.uniform(300, 3000, 40)
        shape = hazard_shape(np.minimum(wait, end), wait < end)
        betas.append(shape["beta"])
        covered += shape["beta_low"] <= beta <= shape["beta_high"]
        rejected += shape["p_constant"] < 0.05
    assert np.median(betas) == pytest.approx(beta, rel=0.1)
    assert 0.90 <= covered / 200 <= 0.99
    if beta == 1.0:
        assert rejected / 200 <= 0.10
    else:
        assert rejected / 200 >= 0.5
    assert np.isnan(hazard_shape([100.0, 300.0], [True, False])["beta"])     # one ordering: no shape


def test_the_risk_set_score_of_a_small_case_is_the_hand_computed_one():
    """Three runs, the first orders at t = 1 with all three at risk: score 1 - 1/3, variance
    2/9, and a null draw is as extreme only when it draws the run that did (1 in 3). The
    second ordering, at t = 2, has two runs of covariate 0 at risk: it adds nothing."""
    one = risk_set_test([1.0, 2.0, 3.0], [True, False, False], [1.0, 0.0, 0.0], n_draws=100_000)
    assert one["score"] == pytest.approx(2 / 3) and one["z"] == pytest.approx(np.sqrt(2))
    assert one["p"] == pytest.approx(1 / 3, abs=0.005)
    two = risk_set_test([1.0, 2.0, 3.0], [True, True, False], [1.0, 0.0, 0.0], n_draws=100_000)
    assert two["n_ordered"] == 2 and two["score"] == pytest.approx(2 / 3) and two["p"] == pytest.approx(one["p"])
    assert np.isnan(risk_set_test([1.0, 2.0], [False, False], [0.0, 1.0])["p"])


@pytest.mark.parametrize("ratio", [1.0, 4.0])
def test_the_risk_set_test_is_not_fooled_by_a_falling_rate_over_unequal_watches(ratio):
    """Two groups of runs with the same falling hazard (Weibull shape 0.5), one watched to
    t = 300, the other to 3000: orderings per t watched differ by a factor ~2.5 between them
    (the short watches see only the early, fast part), yet the risk-set test rejects the
    null in about 5 % of trials, as it should; with the long-watched group's hazard 4 times
    higher it rejects in most."""
    rng = np.random.default_rng(5)
    rejected, naive_ratios = 0, []
    group = np.repeat([0.0, 1.0], 30)
    end = np.where(group == 1, 3000.0, 300.0)
    for _ in range(200):
        lam = 1e-3 ** 0.5 * np.where(group == 1, ratio, 1.0)
        wait = (rng.exponential(1.0, 60) / lam) ** 2.0
        watched, ordered = np.minimum(wait, end), wait < end
        rejected += risk_set_test(watched, ordered, group, n_draws=20_000, seed=1)["p"] < 0.05
        rate = [ordered[group == g].sum() / watched[group == g].sum() for g in (0, 1)]
        naive_ratios.append(rate[0] / rate[1])
    if ratio == 1.0:
        assert np.median(naive_ratios) > 2.0
        assert rejected / 200 <= 0.10
    else:
        assert rejected / 200 >= 0.5


def test_the_split_of_a_small_case_is_the_hand_computed_one(tmp_path, capsys):
    """Runs watched 100 (ordered), 500 (ordered) and 1000, split at 300: 100 + 300 + 300 = 700 t
    before, 200 + 700 = 900 after, one ordering each side; at one rate an ordering falls after
    with chance 9/16, so at most one of two after: 1 - (9/16)^2. predict_ordering.py split
    gives the same from a runs table, the band's runs only."""
    test = split_test([100.0, 500.0, 1000.0], [True, True, False], 300.0)
    assert (test["watched_before"], test["watched_after"], test["n_before"], test["n_after"]) == (700, 900, 1, 1)
    assert test["rate_after"] == pytest.approx(1 / 900)
    assert test["rate_after_low"] < 1 / 900 < test["rate_after_high"]
    assert test["p_fewer_after"] == pytest.approx(1 - (9 / 16) ** 2)
    assert np.isnan(split_test([100.0, 200.0], [False, False], 300.0)["p_fewer_after"])
    runs = pd.concat([_runs(["ordered", "ordered", "disordered"], [100.0, 500.0, np.nan], [300.0, 800.0, 1000.0]),
                      _runs(["ordered"], [50.0], [300.0], force=4e4)])               # another force
    runs.to_csv(tmp_path / "runs.csv", index=False)
    assert report_tool("predict_ordering").split(str(tmp_path / "runs.csv"), 1e5, 0.619, 0.624, 300.0) == test
    assert "p = 0.684" in capsys.readouterr().out


@pytest.mark.parametrize("beta", [1.0, 0.4])
def test_the_split_rejects_one_rate_as_often_as_it_should_and_a_falling_one_mostly(beta):
    """Campaigns of 40 runs watched to t = 3000, split at 300: with a constant rate (about 2.5
    orderings before and 18 after), so few after is rare (p < 0.05 in about 5 % of trials, at
    most since the count is discrete); with a rate falling as t^-0.6 (Weibull 0.4) it is the
    rule."""
    rng = np.random.default_rng(11)
    rejected = 0
    for _ in range(300):
        wait = (rng.exponential(1.0, 40) / 3e-4 ** beta) ** (1 / beta)     # H(t) = (3e-4 t)^beta
        watched, ordered = np.minimum(wait, 3000.0), wait < 3000.0
        rejected += split_test(watched, ordered, 300.0)["p_fewer_after"] < 0.05
    if beta == 1.0:
        assert rejected / 300 <= 0.08
    else:
        assert rejected / 300 >= 0.5


def test_the_weibull_projection_of_a_small_case_is_the_hand_computed_one(tmp_path):
    """Runs watched 100 (ordered) and 400: at beta = 1, lam = 1/500 and a run orders by 1000
    with chance 1 - exp(-2); at beta = 1/2, lam = 1 / (10 + 20), and from 100 to 900 the
    chance is 1 - exp(-(30 - 10) / 30). predict_ordering.py project: the band's fit at its
    shape, the shape's interval ends and beta = 1."""
    assert weibull_ordered_within([100.0, 400.0], [True, False], 1.0, 0.0, 1000.0) == pytest.approx(1 - np.exp(-2))
    assert weibull_ordered_within([100.0, 400.0], [True, False], 0.5, 100.0, 900.0) == pytest.approx(1 - np.exp(-2 / 3))
    runs = _runs(["ordered", "ordered", "disordered", "disordered"], [100.0, 500.0, np.nan, np.nan],
                 [300.0, 800.0, 1000.0, 2000.0])
    runs.to_csv(tmp_path / "runs.csv", index=False)
    chances = report_tool("predict_ordering").project(str(tmp_path / "runs.csv"), 1e5, 0.619, 0.624, 0.0, 8000.0)
    watched, ordered = [100.0, 500.0, 1000.0, 2000.0], [True, True, False, False]
    shape = hazard_shape(watched, ordered)
    assert chances["beta"] == pytest.approx(weibull_ordered_within(watched, ordered, shape["beta"], 0.0, 8000.0))
    assert chances["constant"] == pytest.approx(1 - np.exp(-2 / 3600 * 8000))
    assert chances["beta_low"] < chances["beta"] < chances["beta_high"] <= 1.0
    assert chances["weibull_low"] < chances["beta"] < chances["weibull_high"]
    rate_low, rate_high = poisson_rate_interval(2, 3600.0)
    assert chances["constant_low"] == pytest.approx(1 - np.exp(-rate_low * 8000))
    assert chances["constant_high"] == pytest.approx(1 - np.exp(-rate_high * 8000))


def test_the_weibull_projections_interval_is_where_the_profile_falls_by_chi2_over_two():
    """At q_low and q_high the likelihood, maximised over the shape with the scale that gives
    that q, lies chi2_1(0.95) / 2 below its top (checked on a fine grid of beta); the chances at
    beta's own interval ends (lam refitted there) lie inside, since they sit on that contour."""
    from scipy.stats import chi2
    rng = np.random.default_rng(7)
    wait = (rng.exponential(1.0, 21) * 3000.0 ** 0.66) ** (1 / 0.66)
    end = rng.uniform(300, 3000, 21)
    t, event = np.minimum(wait, end), wait < end
    both = weibull_projection(t, event, 300.0, 8000.0)
    shape = hazard_shape(t, event)
    assert both["q"] == pytest.approx(float(weibull_ordered_within(t, event, shape["beta"], 300.0, 8000.0)))
    betas = np.exp(np.linspace(np.log(0.05), np.log(5.0), 20001))
    span = 8000.0 ** betas - 300.0 ** betas
    loglike = lambda lam: (event.sum() * np.log(lam * betas) + (betas - 1) * np.log(t[event]).sum()
                           - lam * (t[:, None] ** betas).sum(axis=0))
    top = loglike(event.sum() / (t[:, None] ** betas).sum(axis=0)).max()
    for q in (both["q_low"], both["q_high"]):
        assert 0.0 < q < 1.0
        profile = loglike(-np.log1p(-q) / span).max()
        assert top - profile == pytest.approx(0.5 * chi2.ppf(0.95, 1), abs=2e-3)
    for end_beta in (shape["beta_low"], shape["beta_high"]):
        assert both["q_low"] <= float(weibull_ordered_within(t, event, end_beta, 300.0, 8000.0)) <= both["q_high"]
    assert np.isnan(weibull_projection([100.0, 300.0], [True, False], 0.0, 1000.0)["q"])   # one ordering


def test_the_weibull_projections_interval_covers_the_true_chance_about_95_percent_of_the_time():
    """Campaigns of 21 runs like claim (e)'s corner (Weibull 0.66, median wait ~ 1700 t, watches
    cut off at 300-3000), carried to t = 8000: the interval over shape and scale covers the
    true chance 1 - exp(-lam 8000^beta) in 90-99 % of 200 campaigns."""
    rng = np.random.default_rng(5)
    beta, lam = 0.66, (1 / 3000.0) ** 0.66
    true = 1 - np.exp(-lam * 8000.0 ** beta)
    covered = 0
    for _ in range(200):
        wait = (rng.exponential(1.0, 21) / lam) ** (1 / beta)
        end = rng.uniform(300, 3000, 21)
        both = weibull_projection(np.minimum(wait, end), wait < end, 0.0, 8000.0)
        covered += both["q_low"] <= true <= both["q_high"]
    assert 0.90 <= covered / 200 <= 0.99


def test_the_kaplan_meier_steps_of_a_small_case_are_the_hand_computed_ones():
    """Runs watched 1 (ordered), 2 (cut off), 3 (ordered), 4 (cut off): S falls to 3/4 at t = 1
    (1 of 4 at risk) and to 3/8 at t = 3 (1 of 2), with Greenwood's sums 1/12 and 1/12 + 1/2
    on log(-log S); without cut-off runs the steps are the fraction not yet ordered."""
    km = kaplan_meier([1.0, 2.0, 3.0, 4.0], [True, False, True, False])
    assert km.t.tolist() == [1.0, 3.0] and km.at_risk.tolist() == [4, 2]
    np.testing.assert_allclose(km.still_disordered, [0.75, 0.375])
    for s, g, low, high in zip(km.still_disordered, [1 / 12, 1 / 12 + 1 / 2], km.low, km.high):
        spread = 1.959964 * np.sqrt(g) / abs(np.log(s))
        assert low == pytest.approx(s ** np.exp(spread)) and high == pytest.approx(s ** np.exp(-spread))
        assert 0 < low < s < high < 1
    waits = np.random.default_rng(3).exponential(100.0, 30)
    km = kaplan_meier(waits, np.ones(30, bool))
    np.testing.assert_allclose(km.still_disordered, [(waits > t).mean() for t in km.t])
    assert np.isnan(km.low.iloc[-1])           # S = 0 at the last: no interval
    assert kaplan_meier([5.0, 6.0], [False, False]).empty


def test_the_survival_figure_is_drawn_from_a_runs_table(tmp_path, capsys):
    """predict_ordering.py survival: the band's Kaplan-Meier table printed, one PNG written
    (no PDF), its steps those of kaplan_meier on the band's runs alone."""
    runs = pd.concat([_runs(["ordered", "jammed", "disordered", "ordered"], [100.0, 3.0, np.nan, 900.0],
                            [300.0, 23.0, 2000.0, 1100.0]),
                      _runs(["ordered"], [50.0], [300.0], force=4e4)])              # another force
    runs.to_csv(tmp_path / "runs.csv", index=False)
    km = report_tool("predict_ordering").survival(str(tmp_path / "runs.csv"), 1e5, 0.619, 0.624, 8000.0,
                                                 str(tmp_path / "surv"))
    assert km.t.tolist() == [100.0, 900.0] and km.at_risk.tolist() == [3, 2]
    np.testing.assert_allclose(km.still_disordered, [2 / 3, 1 / 3])
    assert (tmp_path / "surv.png").stat().st_size > 1000 and not (tmp_path / "surv.pdf").exists()
    assert "still_disordered" in capsys.readouterr().out


def test_ordering_predicted_under_the_weibull_hazard_is_checked_under_it(tmp_path, capsys):
    """predict ... weibull: each run's chance from its t_from to T_TO under the band's Weibull
    fit (beta and lam in the file, the interval weibull_projection's); check then takes each
    run's chance over the part watched under the same hazard, not at a constant rate."""
    tool = report_tool("predict_ordering")
    earlier = _runs(["ordered", "ordered", "disordered", "disordered"], [100.0, 500.0, np.nan, np.nan],
                    [300.0, 800.0, 1000.0, 2000.0])
    earlier.to_csv(tmp_path / "earlier.csv", index=False)
    predicted = tool.predict(str(tmp_path / "earlier.csv"), 1e5, 0.619, 0.624, 3000.0, str(tmp_path / "p.csv"),
                             "weibull")
    watched, ordered = np.array([100.0, 500.0, 1000.0, 2000.0]), np.array([True, True, False, False])
    beta = hazard_shape(watched, ordered)["beta"]
    lam = 2 / np.sum(watched ** beta)
    assert predicted.t_from.tolist() == [1000.0, 2000.0]
    np.testing.assert_allclose(predicted.beta, beta)
    np.testing.assert_allclose(predicted.lam, lam)
    np.testing.assert_allclose(predicted.p_order, 1 - np.exp(-lam * (3000.0 ** beta - predicted.t_from ** beta)))
    assert (predicted.p_order_low < predicted.p_order).all() and (predicted.p_order < predicted.p_order_high).all()
    later = earlier.copy()
    later.loc[later.t_end == 1000.0, "t_end"] = 1500.0          # the first taken on to 1500 only
    later.loc[later.t_end == 2000.0, ["regime", "t_transition", "t_end"]] = "ordered", 2500.0, 2600.0
    later.to_csv(tmp_path / "later.csv", index=False)
    checked = tool.check(str(tmp_path / "p.csv"), str(tmp_path / "later.csv"))
    assert checked.ordered.tolist() == [False, True]
    np.testing.assert_allclose(checked.p_watched, 1 - np.exp(-lam * (np.array([1500.0, 2600.0]) ** beta
                                                                     - np.array([1000.0, 2000.0]) ** beta)),
                               rtol=1e-5)      # beta as the file has it, to six decimals
    np.testing.assert_allclose(checked.p_window[1], predicted.p_order[1], rtol=1e-5)
    with pytest.raises(SystemExit):
        tool.predict(str(tmp_path / "earlier.csv"), 1e5, 0.619, 0.624, 3000.0, str(tmp_path / "q.csv"), "gamma")


def test_ordering_predicted_from_one_rate_is_checked_over_the_time_each_run_was_watched(tmp_path, capsys):
    """reports/reproduction/predict_ordering.py: the band's rate pooled over its cells (one
    ordering in 1000 t), each run still disordered given its chance to order before T_TO; then
    the runs taken on: an ordering counts only inside the time watched, an arrest ends the
    watch, a run stopped short counts for the part it reached."""
    tool = report_tool("predict_ordering")
    earlier = pd.concat([_runs(["ordered", "disordered"], [100.0, np.nan], [300.0, 300.0], phi=0.619),
                         _runs(["disordered", "disordered"], [np.nan, np.nan], [300.0, 300.0], phi=0.621),
                         _runs(["disordered"], [np.nan], [300.0], phi=0.64),            # outside the band
                         _runs(["disordered"], [np.nan], [300.0], force=4e4)])          # another force
    earlier.to_csv(tmp_path / "earlier.csv", index=False)
    predicted = tool.predict(str(tmp_path / "earlier.csv"), 1e5, 0.619, 0.624, 1000.0, str(tmp_path / "p.csv"))
    rate = 1 / (100.0 + 3 * 300.0)
    assert predicted[["phi", "seed"]].values.tolist() == [[0.619, 2], [0.621, 1], [0.621, 2]]
    np.testing.assert_allclose(predicted.p_order, 1 - np.exp(-rate * 700.0))
    assert (predicted.rate_low < rate).all() and (predicted.rate_high > rate).all()

    later = earlier.copy()
    taken_on = {(0.619, 2): ("ordered", 500.0, 1000.0),     # orders in the time watched
                (0.621, 1): ("jammed", 400.0, 420.0),       # arrests at 400: watched to there
                (0.621, 2): ("disordered", np.nan, 650.0)}  # stopped short at 650
    for (phi, seed), (regime, t_tr, t_end) in taken_on.items():
        row = (later.phi == phi) & (later.seed == seed) & (later.study_force == 1e5)
        later.loc[row, ["regime", "t_transition", "t_end"]] = regime, t_tr, t_end
    later.to_csv(tmp_path / "later.csv", index=False)
    capsys.readouterr()
    checked = tool.check(str(tmp_path / "p.csv"), str(tmp_path / "later.csv"))
    assert checked.watched_to.tolist() == [1000.0, 400.0, 650.0]
    assert checked.ordered.tolist() == [True, False, False]
    p = 1 - np.exp(-rate * np.array([700.0, 100.0, 350.0]))
    np.testing.assert_allclose(checked.p_watched, p)
    pmf = count_distribution(p)
    out = capsys.readouterr().out
    assert f"P(N >= 1) = {pmf[1:].sum():.3g}" in out
    # the run that ordered, stopped at 1000 = T_TO here, counts the same over its whole window;
    # one stopped at 600, after its jump at 500, counts over its 700 t all the same
    np.testing.assert_allclose(checked.p_window, p)
    later.loc[(later.phi == 0.619) & (later.seed == 2) & (later.study_force == 1e5), "t_end"] = 600.0
    later.to_csv(tmp_path / "later.csv", index=False)
    checked = tool.check(str(tmp_path / "p.csv"), str(tmp_path / "later.csv"))
    assert checked.watched_to.tolist() == [600.0, 400.0, 650.0]
    np.testing.assert_allclose(checked.p_watched, 1 - np.exp(-rate * np.array([300.0, 100.0, 350.0])))
    np.testing.assert_allclose(checked.p_window, p)
    assert (f"with each run that ordered counted over its whole window: {p.sum():.2f} (none: p = {pmf[0]:.3g}); "
            f"1 came" in capsys.readouterr().out)


def test_creep_gives_back_a_known_slope_and_its_error():
    """creep.py's slope: v = 10 (1 + 0.03 (t - 300) / 1000) + noise comes back as +3 % per
    1000 t, within its error; the same series without the trend gives a slope within 3 errors
    of zero, and a steeper one a larger slope."""
    creep = report_tool("creep").creep
    rng = np.random.default_rng(5)
    time = np.arange(0.0, 1000.0, 0.5)
    noise = rng.normal(0.0, 0.5, time.size)
    slope, err = creep(time, 10 * (1 + 0.03 * (time - 300) / 1000) + noise, 300.0)
    assert 0 < err < 0.01 and abs(slope - 0.03) < 3 * err
    flat, flat_err = creep(time, 10 + noise, 300.0)
    assert abs(flat) < 3 * flat_err
    steep, _ = creep(time, 10 * (1 + 0.1 * (time - 300) / 1000) + noise, 300.0)
    assert steep > slope + 5 * err


def test_creep_weighted_mean_weighs_by_the_errors():
    """creep.py's pooled slope: 0.01 ± 0.001 and 0.03 ± 0.002 give (0.01 * 4 + 0.03) / 5 =
    0.014 ± 0.001 / sqrt(1.25), chi2 = (0.004 / 0.001)^2 + (0.016 / 0.002)^2 = 80."""
    weighted_mean = report_tool("creep").weighted_mean
    mean, err, chi2 = weighted_mean(pd.Series([0.01, 0.03]), pd.Series([0.001, 0.002]))
    assert mean == pytest.approx(0.014) and err == pytest.approx(0.001 / np.sqrt(1.25))
    assert chi2 == pytest.approx(80.0)


def test_creep_late_window_tests_only_the_series_after_t_from():
    """creep.py's late window: v rising by 20 % over t < 300 and flat after it passes the
    stationarity test from t = 300 with the flat part's mean; one still rising by 3 % per
    1000 t after 300 fails it by the drift between its halves."""
    tool = report_tool("creep")
    criteria = tool.Criteria()
    rng = np.random.default_rng(6)
    time = np.arange(0.0, 1000.0, 0.5)
    noise = rng.normal(0.0, 0.5, time.size)
    settled = 10 * (1 + 0.2 * np.minimum(time - 300, 0) / 300) + noise
    late = tool.late_window(time, settled, 300.0, criteria)
    assert late["late_transient_reason"] == "" and late["late_window_start"] >= 300
    assert abs(late["v_late"] - 10) < 3 * late["v_late_sem"] and late["v_late_sem"] < 0.05
    rising = tool.late_window(time, settled + 0.3 * np.maximum(time - 300, 0) / 1000, 300.0, criteria)
    assert "drifts by" in rising["late_transient_reason"] and rising["late_drift_se"] > 3


def test_creep_late_windows_replace_only_the_band_runs_given():
    """creep.py's with_late_windows: the run its table names (a disordered start) takes the late
    window's v, eta and verdict; the same cell's ordered start and other runs keep theirs."""
    tool = report_tool("creep")
    runs = pd.DataFrame({"start": ["disordered", "ordered", "disordered"], "phi": [0.619, 0.619, 0.621],
                         "study_force": [1e5] * 3, "seed": [3, 3, 3], "v_shear_mean": [21.8, 90.0, 19.3],
                         "v_shear_sem": [0.04] * 3, "eta": [4580.0, 1111.0, 5183.0], "eta_sem": [8.0, 3.0, 12.0],
                         "drift": [4.2, 0.1, 0.5], "stationary": [False, True, True], "transient_reason": ["drifts", "", ""]})
    table = pd.DataFrame({"phi": [0.619], "study_force": [1e5], "seed": [3], "v_late": [21.9], "v_late_sem": [0.05],
                          "eta_late": [4565.0], "eta_late_sem": [9.7], "late_drift_se": [1.0], "late_transient_reason": [""]})
    late = tool.with_late_windows(runs, table)
    assert late.loc[0, "eta"] == 4565.0 and bool(late.loc[0, "stationary"]) and late.loc[0, "drift"] == 1.0
    assert late.loc[1:].equals(runs.loc[1:]) and runs.loc[0, "eta"] == 4580.0
