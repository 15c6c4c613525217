"""The top plate: with nothing under it, it accelerates at exactly F / M."""
import numpy as np
import pytest

from conftest import free_model, make_state
from engine.geometry import Plates
from engine.integrate import advance
from engine.state import V_PLATE, X_PLATE


def test_empty_box_plate_accelerates_at_f_over_m():
    rng = np.random.default_rng(0)
    top = np.column_stack([rng.uniform(0, 8, 50), rng.uniform(0, 8, 50), np.full(50, 8.5)])
    bottom = top.copy()
    bottom[:, 2] = -0.5
    plates = Plates(bottom=bottom, top_base=top)
    force, mass, dt, steps = 4e4, 300.0, 1e-4, 1000
    model = free_model(lx=8.0, ly=8.0, dt=dt, plates=plates, walls=True, force=force, plate_mass=mass)
    state = make_state(model, np.empty((0, 3)))
    advance(model, state, steps)
    t = steps * dt
    assert state.plate[V_PLATE] == pytest.approx(force / mass * t, rel=1e-12)
    assert state.plate[X_PLATE] == pytest.approx(0.5 * force / mass * t ** 2, rel=1e-12)
    # the beads moved with it (modulo the box); y and z did not move
    offset = np.mod(state.bead_position[50:, 0] - top[:, 0] - state.plate[X_PLATE] + 4.0, 8.0) - 4.0
    np.testing.assert_allclose(offset, 0.0, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(state.bead_position[50:, 1:], top[:, 1:])
    np.testing.assert_array_equal(state.bead_position[:50], bottom)


def test_grain_drag_on_plate_is_newtons_third_law():
    """One grain touching a moving top bead: the plate's x force is minus the grain's."""
    top = np.array([[4.0, 4.0, 5.0]])
    plates = Plates(bottom=np.empty((0, 3)), top_base=top)
    model = free_model(lx=8.0, ly=8.0, dt=1e-5, plates=plates, walls=False, force=0.0, plate_mass=3.0)
    state = make_state(model, [[3.3, 4.0, 4.4]], velocity=[[0.0, 0.0, 1.0]])
    state.plate[V_PLATE] = -2.0
    p0 = state.velocity[0, 0] * 1.0 + state.plate[V_PLATE] * 3.0
    advance(model, state, 300)
    p1 = state.velocity[0, 0] * 1.0 + state.plate[V_PLATE] * 3.0
    assert state.plate[V_PLATE] != -2.0          # the grain did push the plate
    assert p1 == pytest.approx(p0, abs=1e-12 * 6)
