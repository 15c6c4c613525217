"""The regime classifier on synthetic series of known regime."""
import numpy as np
import pytest

from engine.analysis.regimes import DISORDERED, JAMMED, ORDERED, Thresholds, cell_regime, classify

T = np.linspace(0, 100, 1001)
RNG = np.random.default_rng(0)


def noise(scale):
    return RNG.normal(0, scale, T.size)


def test_steady_disordered_flow():
    v = 40 * (1 - np.exp(-T / 3)) + noise(1.0)
    c = classify(T, v, 0.56 + noise(0.01))
    assert c.regime == DISORDERED and np.isnan(c.t_transition)


def test_ordering_jump_is_found_with_its_time():
    jump = 62.0
    psi6 = np.where(T < jump, 0.56, 0.9) + noise(0.02)
    v = np.where(T < jump, 45.0, 70.0) + noise(1.0)
    c = classify(T, v, psi6, Thresholds(smooth=5))
    assert c.regime == ORDERED
    assert c.t_transition == pytest.approx(jump, abs=1.0)


def test_arrest_is_found_with_its_time():
    stop = 30.0
    v = np.where(T < stop, 5 * (1 - T / stop), 0.0) + noise(0.003)
    c = classify(T, v, 0.55 + noise(0.01), Thresholds(jam_velocity=0.05))
    assert c.regime == JAMMED
    assert c.t_transition == pytest.approx(stop, abs=0.5)


def test_a_run_the_engine_stopped_as_arrested_is_jammed():
    """Its series ends soon after the arrest, too soon for the final-window rule."""
    short = T < 40
    v = np.where(T[short] < 38, 5.0, 0.0)
    c = classify(T[short], v, 0.55 + noise(0.01)[short], t_arrest=38.0)
    assert c.regime == JAMMED and c.t_transition == 38.0
    assert classify(T[short], v, 0.55 + noise(0.01)[short]).regime == DISORDERED


def test_a_brief_order_fluctuation_is_not_ordering():
    psi6 = 0.56 + noise(0.01)
    psi6[500:520] = 0.9
    assert classify(T, 40 + noise(1), psi6).regime == DISORDERED


def test_cell_regime_majority():
    assert cell_regime([DISORDERED, DISORDERED, JAMMED]) == DISORDERED
    assert cell_regime([DISORDERED, JAMMED]) == JAMMED
    assert cell_regime([]) == "failed"
