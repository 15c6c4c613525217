"""Regime of one run from its time series: disordered flow, ordered flow, or jammed.

Rules (thresholds from the config's `regimes` section):
- jammed: the plate's mean |v_shear| over the final `final_window` (fraction of
  the run) is below `jam_velocity` (d / t). Arrest time: the first sample
  after which |v_shear| stays below `jam_velocity`.
- ordered flow: not jammed, and the running mean of psi6 (in-layer hexatic
  order; layering alone is not order, MODEL.md) over `smooth` samples rises
  above `order_psi6` and stays above it to the end. Transition time: the first
  such sample.
- disordered flow: everything else.
The stationary window for the viscosity is the final `final_window` of the
run, or the part after the transition if that is shorter.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DISORDERED, ORDERED, JAMMED = "disordered", "ordered", "jammed"
REGIMES = (DISORDERED, ORDERED, JAMMED)


@dataclass(frozen=True)
class Thresholds:
    jam_velocity: float = 0.05     # d / t
    order_psi6: float = 0.7
    final_window: float = 0.5      # fraction of the run
    smooth: int = 5                # samples in the running mean of psi6

    @classmethod
    def from_config(cls, cfg: dict) -> "Thresholds":
        return cls(**{k: cfg[k] for k in cls.__dataclass_fields__ if k in cfg})


@dataclass(frozen=True)
class Classification:
    regime: str
    t_transition: float            # ordering or arrest time; nan for steady disordered flow
    window_start: float            # start of the stationary window
    v_shear_mean: float            # mean v_shear over the window


def _stays_from(mask: np.ndarray) -> int | None:
    """First index i such that mask[i:] is all True, or None."""
    if len(mask) == 0 or not mask[-1]:
        return None
    bad = np.nonzero(~mask)[0]
    return int(bad[-1] + 1) if len(bad) else 0


def _running_mean(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or len(x) < n:
        return x.astype(float)
    c = np.cumsum(np.insert(x.astype(float), 0, 0.0))
    head = c[1:n] / np.arange(1, n)
    return np.concatenate([head, (c[n:] - c[:-n]) / n])


def classify(time: np.ndarray, v_shear: np.ndarray, psi6: np.ndarray, th: Thresholds = Thresholds()) -> Classification:
    time = np.asarray(time, float)
    v = np.asarray(v_shear, float)
    final = time >= time[-1] - th.final_window * (time[-1] - time[0])
    v_final = float(np.mean(v[final]))
    if np.mean(np.abs(v[final])) < th.jam_velocity:
        i = _stays_from(np.abs(v) < th.jam_velocity)
        t_arrest = float(time[i]) if i is not None else float(time[final][0])
        return Classification(JAMMED, t_arrest, float(time[final][0]), v_final)
    order = _running_mean(np.asarray(psi6, float), th.smooth) > th.order_psi6
    i = _stays_from(order)
    if i is not None:
        t_order = float(time[i])
        start = max(t_order, float(time[final][0]))
        window = time >= start
        return Classification(ORDERED, t_order, start, float(np.mean(v[window])))
    return Classification(DISORDERED, float("nan"), float(time[final][0]), v_final)


def cell_regime(regimes: list[str]) -> str:
    """A cell's regime: the most common among its runs (ties: the denser state, jammed > ordered)."""
    counts = {r: regimes.count(r) for r in REGIMES}
    best = max(counts.values())
    for r in (JAMMED, ORDERED, DISORDERED):
        if counts[r] == best and best > 0:
            return r
    return "failed"
