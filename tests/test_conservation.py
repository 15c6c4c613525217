"""Conservation laws: energy with damping and friction off (error O(dt^2)), momentum always."""
import numpy as np

from conftest import free_model, make_state
from engine.integrate import advance


def _gas(n=60, box=5.0, speed=10.0, seed=3):
    rng = np.random.default_rng(seed)
    pos = []
    while len(pos) < n:   # random non-overlapping positions
        p = rng.uniform([0, 0, 0], [box, box, box])
        if all(np.linalg.norm(_min_image(p - q, box)) > 1.05 for q in pos):
            pos.append(p)
    vel = rng.normal(0.0, speed, (n, 3))
    vel -= vel.mean(axis=0)
    omega = rng.normal(0.0, speed, (n, 3))
    return np.array(pos), vel, omega


def _min_image(d, box):
    d = d.copy()
    d[:2] -= box * np.round(d[:2] / box)
    return d


def _energy(state, model, box):
    ke = 0.5 * np.sum(state.velocity ** 2) + 0.5 * 0.1 * np.sum(state.omega ** 2)
    d = state.position[:, None, :] - state.position[None, :, :]
    d[..., :2] -= box * np.round(d[..., :2] / box)
    delta = 1.0 - np.linalg.norm(d, axis=2)
    np.fill_diagonal(delta, 0.0)
    pe = 0.25 * model.k_n * np.sum(np.where(delta > 0, delta, 0.0) ** 2)   # each pair counted twice
    return ke + pe


def _compressed_layer(n=5, spacing=0.99, speed=0.5, seed=4):
    """A periodic square layer of grains, each pressed on its four neighbours: with small
    random velocities no contact opens or closes, so the motion is smooth and chaos-free
    and the integrator's own error is what remains."""
    rng = np.random.default_rng(seed)
    ix, iy = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    pos = np.column_stack([ix.ravel() * spacing, iy.ravel() * spacing, np.full(n * n, 2.0)])
    vel = rng.normal(0.0, speed, (n * n, 3))
    vel -= vel.mean(axis=0)
    return pos, vel, n * spacing


def _energy_spread(dt, t_end=0.02):
    """Root mean square of E(t) / E(0) - 1 over every step, damping and friction off."""
    pos, vel, box = _compressed_layer()
    model = free_model(lx=box, ly=box, dt=dt, gamma_n=0.0, mu=0.0)
    state = make_state(model, pos, vel)
    e0 = _energy(state, model, box)
    errors = []
    for _ in range(int(round(t_end / dt))):
        advance(model, state, 1)
        errors.append(_energy(state, model, box) / e0 - 1.0)
    return float(np.sqrt(np.mean(np.square(errors)))), state


def test_energy_error_is_second_order_in_dt():
    dts = np.array([4e-5, 2e-5, 1e-5])
    runs = [_energy_spread(dt) for dt in dts]
    spreads = np.array([r[0] for r in runs])
    for _, s in runs:      # 25 grains, 4 contacts each, all listed (each pair once: skip copies, j < i)
        rows = np.repeat(np.arange(s.n_grains), np.diff(s.gg_start))
        assert np.count_nonzero(s.gg_j > rows) == 50
    slope = np.polyfit(np.log(dts), np.log(spreads), 1)[0]
    assert spreads[-1] < 1e-6
    assert 1.8 < slope < 2.2, (slope, spreads)


def test_momentum_conserved_with_damping_and_friction():
    box = 5.0
    pos, vel, omega = _gas(box=box)
    model = free_model(lx=box, ly=box, dt=1e-5)      # default gamma_n and mu
    state = make_state(model, pos, vel, omega)
    p0 = state.velocity.sum(axis=0)
    advance(model, state, 2000)
    assert state.n_rebuilds > 0
    assert np.abs(state.velocity.sum(axis=0) - p0).max() < 1e-10 * np.abs(vel).sum()
    # and the collisions did happen: damping took energy out
    ke = 0.5 * np.sum(state.velocity ** 2)
    assert ke < 0.5 * np.sum(vel ** 2)
