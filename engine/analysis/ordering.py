"""How long a disordered start flows before it orders, cell by cell, as a rate.

A disordered start is watched from t = 0 until it orders (its t_transition), arrests (its
t_transition: a jammed run can no longer order) or ends (t_end, still disordered). If it
orders at a constant rate k in a cell, as a memoryless nucleation would, n orderings in a
total watched time T give k = n / T at the likelihood's maximum, whatever the runs' lengths,
and the exact (Garwood) interval of a Poisson count bounds it. Then 1 - exp(-k t) of the
cell's runs order by t: what runs as long as the study's (t = 8000) would show. The constant
rate is an assumption, not a finding: hazard_shape tests it against a rate that rises (an
induction time) or falls with time, which few events tell apart only loosely; and
risk_set_test asks whether some property of the runs (their walls' room) picks the ones that
order, whatever the rate does with time; split_test whether fewer order after a time than
one rate gives; kaplan_meier the fraction still disordered against time, free of any model;
weibull_projection the Weibull fit carried past the times watched, with an interval that
counts both of its parameters' errors.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize_scalar
from scipy.stats import binom, chi2

from .regimes import DISORDERED, JAMMED, ORDERED

LEVEL = 0.95        # the rate's interval: central, two-sided
BETA_SEARCH = (math.log(0.02), math.log(20.0))     # the Weibull shape searched over, in log beta


def poisson_rate_interval(n: int, watched: float, level: float = LEVEL) -> tuple[float, float]:
    """Exact (Garwood) central interval of the rate of n events in `watched` time."""
    alpha = 1.0 - level
    low = 0.5 * chi2.ppf(alpha / 2, 2 * n) / watched if n > 0 else 0.0
    high = 0.5 * chi2.ppf(1 - alpha / 2, 2 * (n + 1)) / watched
    return float(low), float(high)


def ordered_within(rate: float, duration) -> np.ndarray:
    """The chance that a run still disordered orders within `duration` more, at a constant rate."""
    return 1.0 - np.exp(-rate * np.asarray(duration, float))


def count_distribution(p) -> np.ndarray:
    """P(N = n), n = 0..len(p), of the number N of independent events with chances p
    (the Poisson binomial distribution), by convolving one event at a time."""
    pmf = np.ones(1)
    for q in np.asarray(p, float):
        pmf = np.convolve(pmf, [1.0 - q, q])
    return pmf


def hazard_shape(watched, ordered, level: float = LEVEL) -> dict:
    """Does the ordering rate hold, rise or fall with time? The Weibull hazard
    k(t) = lam beta t^(beta - 1) fitted to the times watched (`ordered`: the run ended by
    ordering, else it was cut off there by arrest or by its end): beta = 1 is the constant rate,
    beta < 1 a rate that falls (runs that have not ordered early mostly never will), beta > 1
    an induction time. lam is profiled out (lam = n / sum t^beta); beta's interval is the
    profile likelihood's (searched over 0.02-20: a limit at either end means none there), and
    p_constant the likelihood-ratio test of beta = 1."""
    t = np.asarray(watched, float)
    event = np.asarray(ordered, bool)
    n = int(event.sum())
    if n < 2:       # one event or none puts no bound on how the rate changes
        return dict(n_ordered=n, beta=np.nan, beta_low=np.nan, beta_high=np.nan, p_constant=np.nan)

    def loglike(beta):      # lam at its best for this beta
        return _weibull_loglike(t, event, weibull_scale(t, event, beta), beta)

    best = minimize_scalar(lambda lb: -loglike(np.exp(lb)), bounds=BETA_SEARCH, method="bounded")
    beta, top = float(np.exp(best.x)), -best.fun
    drop = 0.5 * chi2.ppf(level, 1)

    def limit(far):     # where the profile falls `drop` below its top, between beta and `far`
        if loglike(far) > top - drop:
            return far
        return brentq(lambda b: loglike(b) - (top - drop), min(beta, far), max(beta, far))

    return dict(n_ordered=n, beta=beta, beta_low=limit(0.02), beta_high=limit(20.0),
                p_constant=float(chi2.sf(2 * max(top - loglike(1.0), 0.0), 1)))


def weibull_scale(watched, ordered, beta: float) -> float:
    """The Weibull scale lam at its likelihood's best for shape beta: n / sum t^beta over the
    times watched (n orderings)."""
    return int(np.asarray(ordered, bool).sum()) / np.sum(np.asarray(watched, float) ** beta)


def weibull_chance(lam, beta, t_from, t_to):
    """The chance that a run still disordered at t_from orders by t_to under the Weibull hazard
    of scale lam and shape beta: 1 - exp(-lam (t_to^beta - t_from^beta)); arrays broadcast."""
    return 1.0 - np.exp(-lam * (np.asarray(t_to, float) ** beta - np.asarray(t_from, float) ** beta))


def _weibull_loglike(t: np.ndarray, event: np.ndarray, lam: float, beta: float) -> float:
    """The log-likelihood of runs watched for times t (event: ended by ordering, else cut off
    there) under the Weibull hazard lam beta t^(beta - 1), survival exp(-lam t^beta)."""
    n = int(event.sum())
    return n * np.log(lam * beta) + (beta - 1) * np.log(t[event]).sum() - lam * np.sum(t ** beta)


def kaplan_meier(watched, ordered, level: float = LEVEL) -> pd.DataFrame:
    """The fraction still disordered against t, whatever the rate does (Kaplan-Meier): at each
    time t_i where d_i runs order, of n_i watched disordered at least that long (the risk set;
    arrests and ends leave it uncounted as orderings), S falls by the factor 1 - d_i / n_i.
    Its interval is Greenwood's on log(-log S) (it stays inside 0-1); none where S is 0 or 1."""
    t = np.asarray(watched, float)
    event = np.asarray(ordered, bool)
    z = float(np.sqrt(chi2.ppf(level, 1)))
    rows, s, greenwood = [], 1.0, 0.0
    for ti in np.unique(t[event]):
        n, d = int((t >= ti).sum()), int((event & (t == ti)).sum())
        s *= 1.0 - d / n
        greenwood = greenwood + d / (n * (n - d)) if n > d else math.inf
        if 0.0 < s < 1.0 and math.isfinite(greenwood):
            spread = z * math.sqrt(greenwood) / abs(math.log(s))
            low, high = s ** math.exp(spread), s ** math.exp(-spread)
        else:
            low = high = math.nan
        rows.append(dict(t=float(ti), at_risk=n, n_ordered=d, still_disordered=s, low=low, high=high))
    return pd.DataFrame(rows, columns=["t", "at_risk", "n_ordered", "still_disordered", "low", "high"])


def weibull_ordered_within(watched, ordered, beta: float, t_from: float, t_to) -> np.ndarray:
    """The chance that a run still disordered at t_from orders by t_to under the Weibull
    hazard of shape beta, its scale lam fitted at that shape (lam = n / sum t^beta, as
    hazard_shape profiles it): 1 - exp(-lam (t_to^beta - t_from^beta)). An extrapolation
    past the times watched; lam's own error is not in it (weibull_projection counts it). t_to
    may be an array of times."""
    return weibull_chance(weibull_scale(watched, ordered, beta), beta, t_from, t_to)


def weibull_projection(watched, ordered, t_from: float, t_to: float, level: float = LEVEL) -> dict:
    """The chance q that a run still disordered at t_from orders by t_to under the Weibull
    hazard fitted to the runs (weibull_ordered_within at the fitted shape), with q's profile
    likelihood interval over shape and scale together: for each q the likelihood is maximised
    over beta with lam = -ln(1 - q) / (t_to^beta - t_from^beta), and the interval is where it
    stays within chi2_1(level) / 2 of its top. Unlike the chances at beta's interval ends (lam
    refitted there), this counts lam's own error. An extrapolation past the times watched all
    the same. q_low = 0 or q_high = 1: no limit on that side."""
    t = np.asarray(watched, float)
    event = np.asarray(ordered, bool)
    shape = hazard_shape(t, event, level)
    if not np.isfinite(shape["beta"]):
        return dict(q=np.nan, q_low=np.nan, q_high=np.nan)
    span = lambda beta: t_to ** beta - t_from ** beta

    def profile(log_c):     # c = -ln(1 - q) = lam * span(beta), the cumulative hazard to add
        c = math.exp(log_c)
        best = minimize_scalar(lambda lb: -_weibull_loglike(t, event, c / span(math.exp(lb)), math.exp(lb)),
                               bounds=BETA_SEARCH, method="bounded")
        return -best.fun

    beta = shape["beta"]
    log_c_best = math.log(weibull_scale(t, event, beta) * span(beta))
    floor = profile(log_c_best) - 0.5 * chi2.ppf(level, 1)

    def limit(step):        # log c where the profile falls to the floor, stepping out by `step`
        far = log_c_best + step
        while profile(far) > floor:
            if abs(far - log_c_best) > 30:
                return math.copysign(math.inf, step)
            far += step
        return brentq(lambda lc: profile(lc) - floor, min(log_c_best, far), max(log_c_best, far))

    q = lambda log_c: -math.expm1(-math.exp(log_c))
    return dict(q=q(log_c_best), q_low=q(limit(-1.0)), q_high=q(limit(1.0)))


def risk_set_test(watched, ordered, covariate, n_draws: int = 200_000, seed: int = 0) -> dict:
    """Does a covariate of the runs pick the ones that order, whatever the rate does with time?
    At each ordering the runs at risk are those watched disordered at least that long (the one
    that ordered among them). If every run has the same hazard, of any shape in time, the run
    that orders is equally likely to be any run at risk (the null of Cox's partial likelihood
    and the log-rank test): comparing runs over the same stretch of time, not rates over
    unequal watches, keeps a rate that falls with time from posing as a difference between
    runs watched for different lengths. Score: the covariate of the run that ordered minus its
    risk set's mean, summed over the orderings; z = score / its null sd; p (two-sided) from
    n_draws draws of the null, each ordering's run drawn from its own risk set (seeded: the
    same p every time)."""
    t = np.asarray(watched, float)
    x = np.asarray(covariate, float)
    events = np.flatnonzero(np.asarray(ordered, bool))
    rng = np.random.default_rng(seed)
    score, variance, null = 0.0, 0.0, np.zeros(n_draws)
    for i in events:
        at_risk = x[t >= t[i]]
        score += x[i] - at_risk.mean()
        variance += at_risk.var()
        null += rng.choice(at_risk, n_draws) - at_risk.mean()
    tolerance = 1e-12 * max(1.0, abs(score))       # the observed score itself counts as extreme
    p = float(np.mean(np.abs(null) >= abs(score) - tolerance)) if len(events) else math.nan
    z = score / math.sqrt(variance) if variance > 0 else math.nan
    return dict(n_ordered=len(events), score=float(score), z=float(z), p=p)


def split_test(watched, ordered, t_split: float, level: float = LEVEL) -> dict:
    """Did the rate change at t_split? The time watched before and after t_split (each run's
    min(watched, t_split) and the rest), the orderings in each, the rate after with its exact
    interval, and p: given the orderings, the chance that at most as many fall after t_split
    as came there if one constant rate held throughout (each ordering then falls after with
    chance after / total watched; binomial). Small p: the rate fell after t_split."""
    t = np.asarray(watched, float)
    event = np.asarray(ordered, bool)
    before = float(np.minimum(t, t_split).sum())
    after = float(t.sum()) - before
    n = int(event.sum())
    n_after = int((event & (t > t_split)).sum())
    low, high = poisson_rate_interval(n_after, after, level) if after > 0 else (math.nan, math.nan)
    p = float(binom.cdf(n_after, n, after / (before + after))) if n else math.nan
    return dict(watched_before=before, watched_after=after, n_before=n - n_after, n_after=n_after,
                rate_after=n_after / after if after > 0 else math.nan, rate_after_low=low,
                rate_after_high=high, p_fewer_after=p)


def watched_until(runs: pd.DataFrame) -> np.ndarray:
    """Each run's time flowing disordered: to its ordering or arrest, else to its end."""
    ended = runs.regime.isin([ORDERED, JAMMED]).to_numpy()
    return np.where(ended, runs.t_transition.to_numpy(float), runs.t_end.to_numpy(float))


def disordered_starts(runs: pd.DataFrame) -> pd.DataFrame:
    """The runs (runs.csv's columns) from a disordered start that ran, to an ordering, an
    arrest or their end, each with its time watched (`watched`)."""
    starts = runs[(runs.start == DISORDERED) & runs.regime.isin([DISORDERED, ORDERED, JAMMED])].copy()
    starts["watched"] = watched_until(starts)
    return starts


def ordering_rates(runs: pd.DataFrame, t_horizon: float) -> pd.DataFrame:
    """Per (phi, study_force) cell of disordered starts (runs.csv's columns): runs, orderings,
    arrests, time watched, the ordering rate with its interval, and the fraction ordered by
    `t_horizon` that the rate and its interval give."""
    rows = []
    for (phi, force), cell in disordered_starts(runs).groupby(["phi", "study_force"], sort=True):
        n = int((cell.regime == ORDERED).sum())
        watched = float(cell.watched.sum())
        low, high = poisson_rate_interval(n, watched)
        rate = n / watched
        rows.append(dict(phi=phi, study_force=force, n_runs=len(cell), n_ordered=n,
                         n_arrested=int((cell.regime == JAMMED).sum()), watched=watched,
                         longest=float(cell.watched.max()), rate=rate, rate_low=low, rate_high=high,
                         **{f"ordered_by_{t_horizon:g}": float(ordered_within(rate, t_horizon)),
                            f"ordered_by_{t_horizon:g}_low": float(ordered_within(low, t_horizon)),
                            f"ordered_by_{t_horizon:g}_high": float(ordered_within(high, t_horizon))}))
    return pd.DataFrame(rows)
