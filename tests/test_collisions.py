"""Two-grain collisions against the analytic spring-dashpot solution (docs/model.md's checks)."""
import numpy as np
import pytest
from scipy.integrate import quad

from conftest import free_model, make_state

K_N, GAMMA_N, M_EFF = 2e5, 50.0, 0.5
OMEGA = np.sqrt(K_N / M_EFF - GAMMA_N ** 2 / 4)


def test_model_md_constants():
    """The numbers docs/model.md derives from k_n and gamma_n."""
    t_c = np.pi / OMEGA
    assert OMEGA == pytest.approx(631.96, abs=0.01)
    assert t_c == pytest.approx(4.971e-3, rel=1e-3)
    assert np.exp(-GAMMA_N * t_c / 2) == pytest.approx(0.8831, abs=1e-4)


def test_head_on_restitution_and_contact_time(step_until_separated):
    dt = 1e-6
    model = free_model(dt=dt)
    state = make_state(model, [[4.0, 5.0, 5.0], [5.0005, 5.0, 5.0]], velocity=[[1.0, 0, 0], [-1.0, 0, 0]])
    steps, state = step_until_separated(model, state)
    t_contact = steps * dt
    v = state.by_grain(state.velocity)        # by grain number (slots are renumbered at list builds)
    e = -(v[0, 0] - v[1, 0]) / 2.0
    assert t_contact == pytest.approx(4.971e-3, rel=5e-3)
    assert e == pytest.approx(0.8831, rel=5e-3)
    # no tangential motion appears in a head-on collision
    assert np.abs(v[:, 1:]).max() == 0.0
    assert np.abs(state.omega).max() == 0.0


def _normal_force(t, v0):
    """|F_n|(t) of the damped oscillator delta = (v0 / omega) exp(-gamma t / 2) sin(omega t)."""
    a = v0 / OMEGA * np.exp(-GAMMA_N * t / 2)
    delta = a * np.sin(OMEGA * t)
    ddelta = a * (OMEGA * np.cos(OMEGA * t) - GAMMA_N / 2 * np.sin(OMEGA * t))
    return abs(K_N * delta + GAMMA_N * M_EFF * ddelta)


def test_oblique_sliding_collision_follows_coulomb():
    """A head-on approach of a spinning grain: the contact slides throughout, so the
    tangential impulse is mu * integral |F_n| dt (|F_n| with its damping part), equal and
    opposite on the two grains, and both spins change by -R J / I. (Spin rather than a
    tangential centre velocity keeps the normal from tilting during the contact.)"""
    from conftest import overlap
    from engine.integrate import advance
    dt, mu, v_n, spin = 1e-6, 0.1, 1.0, 8.0
    model = free_model(dt=dt, mu=mu)
    state = make_state(model, [[4.0, 5.0, 5.0], [5.0000001, 5.0, 5.0]], velocity=[[v_n, 0, 0], [0, 0, 0]],
                       omega=[[0, 0, spin], [0, 0, 0]])
    for _ in range(20000):
        advance(model, state, 1)
        if overlap(state) < -1e-3:
            break
    t_c = np.pi / OMEGA
    impulse = mu * quad(_normal_force, 0, t_c, args=(v_n,), limit=200)[0]
    m, radius, inertia = 1.0, 0.5, 0.1
    v, w = state.by_grain(state.velocity), state.by_grain(state.omega)
    # contact velocity +R w y  ->  friction on grain 0 along -y, on grain 1 along +y
    assert v[0, 1] == pytest.approx(-impulse / m, rel=5e-3)
    assert v[1, 1] == pytest.approx(impulse / m, rel=5e-3)
    # torque -R n x F_t on both grains (n = -x, F_t on 0 along -y): both spin about -z
    assert w[0, 2] - spin == pytest.approx(-radius * impulse / inertia, rel=5e-3)
    assert w[1, 2] == pytest.approx(w[0, 2] - spin, rel=1e-9)
    # total linear momentum is conserved; the normal rebound is the frictionless one
    assert abs(v[0, 1] + v[1, 1]) < 1e-12
    e = (v[1, 0] - v[0, 0]) / v_n
    assert e == pytest.approx(0.8831, rel=5e-3)
    # and the contact really slid: the contact-point velocity kept its sign
    v_contact = (v[0, 1] - v[1, 1]) + radius * (w[0, 2] + w[1, 2])
    assert v_contact > 0


def test_sticking_contact_obeys_spring():
    """Below the Coulomb cap the tangential force is -k_t s exactly (first step of a slow shear)."""
    from engine.integrate import advance
    dt = 1e-6
    model = free_model(dt=dt, mu=10.0, gamma_n=0.0)
    state = make_state(model, [[4.0, 5.0, 5.0], [4.99, 5.0, 5.0]], velocity=[[0, 1e-3, 0], [0, 0, 0]])
    advance(model, state, 1)
    # one step: s = v_t dt, in the tangent plane; F_t = F - (F . n) n = -k_t s
    s = state.gg_shear[0]
    n = state.position[0] - state.position[1]
    n /= np.linalg.norm(n)
    assert s[1] == pytest.approx(1e-3 * 1e-6, rel=1e-6)
    assert abs(s @ n) < 1e-12 * np.linalg.norm(s)
    f = state.force[0]
    f_t = f - (f @ n) * n
    np.testing.assert_allclose(f_t, -5.7e4 * s, rtol=1e-6, atol=1e-6 * 5.7e4 * np.linalg.norm(s))
