"""The ordering rate of a cell's disordered starts: exact Poisson intervals, each run watched
until it orders, arrests or ends, and the rate of exponential waiting times given back."""
import numpy as np
import pandas as pd
import pytest

from engine.analysis.ordering import ordering_rates, poisson_rate_interval, watched_until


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
