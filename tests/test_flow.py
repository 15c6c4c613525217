"""The study's box, 16 x 16 x 8: moderate phi flows, high phi under a small force jams."""
import numpy as np

from engine.integrate import advance
from engine.params import Params
from engine.start import initial_state
from engine.state import V_PLATE


def _v_shear_series(p, every=0.1):
    model, state, _ = initial_state(p.validate())
    steps = int(round(every / p.dt))
    v = []
    for _ in range(int(round(p.t_max / every))):
        advance(model, state, steps)
        v.append(state.plate[V_PLATE])
    return np.array(v)


def test_moderate_phi_flows():
    v = _v_shear_series(Params(phi=0.58, force=4e4, t_max=1.0))
    assert np.all(v[3:] > 10.0)                    # flowing fast, not decaying
    assert v[-1] > 0.8 * v[5]


def test_high_phi_small_force_jams():
    v = _v_shear_series(Params(phi=0.68, force=1e3, t_max=3.0))
    assert v[:10].max() > 0.3                      # it did start moving...
    assert np.abs(v[-5:]).max() < 0.05             # ...and stopped
