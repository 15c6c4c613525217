"""The stationarity detector on synthetic series of known start and autocorrelation time."""
import numpy as np
import pytest

from engine.analysis.merge import combine_seeds
from engine.analysis.stationarity import Criteria, stationary_part

RAMP = 400          # samples of transient: a linear decay from 6 sigma to 0
N = 2000            # stationary samples after it
TAU = 5.0           # autocorrelation time of the AR(1) noise, in samples
G_TRUE = (1 + np.exp(-1 / TAU)) / (1 - np.exp(-1 / TAU))    # statistical inefficiency, 10.03
MEAN = 10.0


def _series(rng, n=N, ramp=RAMP, height=6.0):
    a = np.exp(-1 / TAU)
    noise = np.empty(ramp + n)
    noise[0] = rng.normal()
    kicks = rng.normal(0, np.sqrt(1 - a * a), ramp + n)
    for i in range(1, ramp + n):
        noise[i] = a * noise[i - 1] + kicks[i]
    k = np.arange(ramp + n)
    trend = np.where(k < ramp, height * (1 - k / ramp), 0.0)
    return k * 0.5, MEAN + trend + noise          # sampled every 0.5 t


@pytest.fixture(scope="module")
def many():
    rng = np.random.default_rng(7)
    return [stationary_part(*_series(rng)) for _ in range(300)]


def test_start_of_the_stationary_part_is_found(many):
    """The ramp ends at sample 400 (t = 200); its last stretch is within the noise, so the
    start may come a little early; it must not come late by more than a few correlation times."""
    starts = np.array([s.t_start for s in many]) / 0.5
    assert abs(np.median(starts) - RAMP) < 100
    assert np.mean((starts > RAMP - 150) & (starts < RAMP + 30 * TAU)) > 0.9


def test_statistical_inefficiency_is_recovered(many):
    g = np.array([s.inefficiency for s in many])
    assert np.median(g) == pytest.approx(G_TRUE, rel=0.15)
    assert all(s.n_independent == pytest.approx(s.n_samples / s.inefficiency) for s in many)


def test_the_error_bar_covers_the_true_mean_at_the_expected_rate(many):
    """One standard error covers the true mean in 68 % of series (300 series: +-3 sigma of the
    binomial is +-8 %); two in 95 %."""
    z = np.array([(s.mean - MEAN) / s.sem for s in many])
    assert 0.60 < np.mean(np.abs(z) < 1) < 0.76
    assert 0.90 < np.mean(np.abs(z) < 2) < 0.99


def test_a_series_still_rising_is_transient():
    """v_shear still accelerating at the end of the run, as in a run too short."""
    rng = np.random.default_rng(1)
    t = np.arange(2000) * 0.05
    v = 40 * (1 - np.exp(-t / 200)) + rng.normal(0, 0.1, t.size)
    s = stationary_part(t, v)
    assert Criteria().why_transient(s, span=t[-1] - t[0]) != ""


def test_a_stationary_series_passes_and_a_short_one_does_not():
    rng = np.random.default_rng(2)
    t, x = _series(rng)
    s = stationary_part(t, x)
    assert Criteria().why_transient(s, span=t[-1]) == ""
    short = stationary_part(t[:RAMP + 60], x[:RAMP + 60])
    assert "independent samples" in Criteria().why_transient(short, span=t[RAMP + 59])


def test_a_constant_series_has_zero_error():
    s = stationary_part(np.arange(100.0), np.full(100, 3.0))
    assert s.mean == 3.0 and s.sem == 0.0 and s.t_start == 0.0


def test_seeds_combine_with_the_largest_of_scatter_pooled_scatter_and_own_errors():
    eta = np.array([10.0, 12.0, 14.0])
    # own errors small: the seed-to-seed scatter decides
    assert combine_seeds(eta, np.full(3, 0.1)) == pytest.approx((12.0, 2.0 / np.sqrt(3), "seeds"))
    # own errors large: they decide
    assert combine_seeds(eta, np.full(3, 5.0)) == pytest.approx((12.0, 5.0 / np.sqrt(3), "runs"))
    # the grid's pooled relative scatter (here 50 %) above both
    assert combine_seeds(eta, np.full(3, 0.1), 0.5) == pytest.approx((12.0, 6.0 / np.sqrt(3), "pooled seeds"))
    # one run: its own error, or the pooled scatter where the grid has one
    assert combine_seeds(eta[:1], np.array([0.7])) == (10.0, 0.7, "runs")
    assert combine_seeds(eta[:1], np.array([0.7]), 0.05) == pytest.approx((10.0, 0.7, "runs"))
    assert combine_seeds(eta[:1], np.array([0.1]), 0.05) == pytest.approx((10.0, 0.5, "pooled seeds"))
