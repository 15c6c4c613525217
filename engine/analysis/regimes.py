"""Regime of one run from its time series: disordered flow, ordered flow, or jammed.

Rules (thresholds from the config's `regimes` section):
- jammed: the run was stopped by the engine as arrested (its `stop_reason`), or
  the plate's mean |v_shear| over the final `final_window` (fraction of the
  run) is below `jam_velocity` (d / t). Arrest time: the engine's, or the
  first sample after which |v_shear| stays below `jam_velocity`.
- ordered flow: not jammed, and the running mean of psi6 (in-layer hexatic
  order; layering alone is not order, docs/model.md) over `smooth` samples rises
  above `order_psi6` and stays above it to the end. Transition time: the first
  such sample.
- disordered flow: everything else.
The viscosity is read from the stationary part of v_shear after the last
regime change (stationarity.py), not here.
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


def classify(time: np.ndarray, v_shear: np.ndarray, psi6: np.ndarray, th: Thresholds = Thresholds(),
             t_arrest: float = float("nan")) -> Classification:
    """The run's regime; `t_arrest`: the time from which the engine found it arrested (it
    then stopped the run), nan if it did not."""
    time = np.asarray(time, float)
    v = np.asarray(v_shear, float)
    if np.isfinite(t_arrest):
        return Classification(JAMMED, float(t_arrest))
    final = time >= time[-1] - th.final_window * (time[-1] - time[0])
    if np.mean(np.abs(v[final])) < th.jam_velocity:
        i = _stays_from(np.abs(v) < th.jam_velocity)
        return Classification(JAMMED, float(time[i]) if i is not None else float(time[final][0]))
    order = _running_mean(np.asarray(psi6, float), th.smooth) > th.order_psi6
    i = _stays_from(order)
    if i is not None:
        return Classification(ORDERED, float(time[i]))
    return Classification(DISORDERED, float("nan"))


def cell_regime(regimes: list[str]) -> str:
    """A cell's regime: the most common among its runs (ties: the denser state, jammed > ordered)."""
    counts = {r: regimes.count(r) for r in REGIMES}
    best = max(counts.values())
    for r in (JAMMED, ORDERED, DISORDERED):
        if counts[r] == best and best > 0:
            return r
    return "failed"
