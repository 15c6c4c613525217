"""The stationary part of a run's time series, its mean and an honest standard error.

The MD standard, pymbar's `timeseries` module (Chodera, J. Chem. Theory Comput. 12, 1799,
2016): the start t0 of the stationary part is the one that keeps the most independent
samples, N_eff = (N - t0) / g, where g = 1 + 2 tau is the statistical inefficiency of the
series from t0 on (tau: its integrated autocorrelation time, in samples), as pymbar's
`detect_equilibration` does. Two departures from it, both because a run's last stretch is
not evidence enough: t0 is sought only where at least `min_fraction` of the series remains
(pymbar alone picked the last 11 samples of a series wandering slowly, where g of so few
samples came out 1.1), and the two halves of the stationary part must agree within their
errors (`drift`), or a series still creeping up would pass as stationary with a large g.
The standard error of the mean is s / sqrt(N_eff).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

logging.getLogger("pymbar").setLevel(logging.ERROR)     # its banners on import (JAX, a caution)
from pymbar import timeseries  # noqa: E402

# t0 is searched on about this many candidates (pymbar's nskip), which keeps a series of
# 10^4 samples to a fraction of a second
T0_CANDIDATES = 200


@dataclass(frozen=True)
class Stationary:
    t_start: float          # time of the first stationary sample
    n_samples: int          # samples from t_start on
    inefficiency: float     # g = 1 + 2 tau, in samples
    n_independent: float    # n_samples / g
    mean: float
    sem: float              # standard error of the mean, std / sqrt(n_independent)
    drift: float            # (mean of 2nd half - mean of 1st half) / their combined error
    duration: float         # time covered by the stationary part


NOT_ENOUGH = Stationary(math.nan, 0, math.nan, 0.0, math.nan, math.nan, math.nan, 0.0)


def mean_and_sem(x: np.ndarray) -> tuple[float, float, float]:
    """(mean, standard error, g) of a correlated series."""
    if len(x) < 2:
        return float(np.mean(x)) if len(x) else math.nan, math.nan, math.nan
    sd = float(np.std(x, ddof=1))
    if sd == 0.0:
        return float(x[0]), 0.0, 1.0
    g = max(1.0, float(timeseries.statistical_inefficiency(x, fast=False)))
    return float(np.mean(x)), sd * math.sqrt(g / len(x)), g


def _equilibration_start(x: np.ndarray, last: int) -> int:
    """pymbar's detect_equilibration with its candidates for t0 limited to 0 ... last."""
    nskip = max(1, (last + 1) // T0_CANDIDATES)
    best, best_neff = 0, -1.0
    for t in range(0, last + 1, nskip):
        g = timeseries.statistical_inefficiency(x[t:], fast=True)
        neff = (len(x) - t + 1) / g           # as pymbar counts it
        if neff > best_neff:
            best, best_neff = t, neff
    return best


def stationary_part(time: np.ndarray, x: np.ndarray, t_from: float | None = None,
                    min_fraction: float = 0.25) -> Stationary:
    """The stationary part of x(time) from t_from on (default: the whole series), at least
    `min_fraction` of the series from t_from on."""
    time = np.asarray(time, float)
    x = np.asarray(x, float)
    keep = time >= (time[0] if t_from is None else t_from)
    time, x = time[keep], x[keep]
    if len(x) < 8:
        return NOT_ENOUGH
    last = min(len(x) - 8, int((1.0 - min_fraction) * (len(x) - 1)))
    t0 = 0 if np.std(x) == 0.0 else _equilibration_start(x, last)
    y = x[t0:]
    mean, sem, g = mean_and_sem(y)
    half = len(y) // 2
    m1, s1, _ = mean_and_sem(y[:half])
    m2, s2, _ = mean_and_sem(y[half:])
    spread = math.hypot(s1, s2)
    drift = (m2 - m1) / spread if spread > 0 else (0.0 if m1 == m2 else math.inf)
    return Stationary(t_start=float(time[t0]), n_samples=len(y), inefficiency=g, n_independent=len(y) / g,
                      mean=mean, sem=sem, drift=float(drift), duration=float(time[-1] - time[t0]))


@dataclass(frozen=True)
class Criteria:
    """When the stationary part of a run is long enough to be trusted (config: `stationarity`)."""
    min_independent: float = 20.0   # independent samples in it
    min_fraction: float = 0.25      # of the time since the last regime change (also the
                                    # shortest stationary part stationary_part considers)
    max_drift: float = 3.0          # |drift| allowed between its two halves, in standard errors

    @classmethod
    def from_config(cls, cfg: dict) -> "Criteria":
        return cls(**{k: cfg[k] for k in cls.__dataclass_fields__ if k in cfg})

    def judge(self, time: np.ndarray, x: np.ndarray, t_from: float) -> tuple[Stationary, str]:
        """The stationary part of x(time) from t_from on (the last regime change, or any later
        start), and '' if it is stationary enough over the time since t_from, else the reason."""
        st = stationary_part(time, x, t_from, self.min_fraction)
        return st, self.why_transient(st, span=float(time[-1] - t_from))

    def why_transient(self, s: Stationary, span: float) -> str:
        """'' if `s` is stationary enough over a stretch of time `span`; else the reason."""
        if s.n_samples == 0:
            return "too few samples"
        reasons = []
        if s.n_independent < self.min_independent:
            reasons.append(f"{s.n_independent:.1f} independent samples < {self.min_independent:g}")
        if span > 0 and s.duration < self.min_fraction * span:
            reasons.append(f"stationary for {s.duration:.3g} of {span:.3g} (< {self.min_fraction:g})")
        if abs(s.drift) > self.max_drift:
            reasons.append(f"drifts by {s.drift:+.1f} standard errors between its halves")
        return "; ".join(reasons)
