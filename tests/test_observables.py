"""Structure factor and in-layer order of known configurations."""
import numpy as np
import pytest

from engine.observables import mean_psi6, structure_factor


def test_structure_factor_of_layers_and_gas():
    rng = np.random.default_rng(0)
    n = 2000
    layered = rng.integers(0, 8, n).astype(float)          # layers at z = 0, 1, ..., 7 (d)
    assert structure_factor(layered, np.array([2 * np.pi]))[0] == pytest.approx(n, rel=1e-9)
    gas = rng.uniform(0, 8, n)
    s_gas = [structure_factor(rng.uniform(0, 8, n), np.array([2 * np.pi]))[0] for _ in range(50)]
    assert np.mean(s_gas) == pytest.approx(1.0, abs=0.4)      # <S> = 1 for an ideal gas
    # layers with spacing 0.9 d peak at k = 2 pi / 0.9, not at 2 pi
    z = 0.9 * rng.integers(0, 9, n)
    kz = 2 * np.pi / np.linspace(1.3, 0.7, 121)
    s = structure_factor(z, kz)
    assert kz[np.argmax(s)] == pytest.approx(2 * np.pi / 0.9, rel=0.01)
    assert structure_factor(gas, kz).max() < 0.05 * s.max()


def _triangular_layers(nx=16, ny=18, planes=3, jitter=0.0, seed=0):
    rng = np.random.default_rng(seed)
    lx, ly = float(nx), ny * np.sqrt(3) / 2
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = (ix + 0.5 * (iy % 2)).ravel()
    y = (iy * np.sqrt(3) / 2).ravel()
    pts = [np.column_stack([x, y, np.full(x.size, 1.0 + 0.9 * k)]) for k in range(planes)]
    pos = np.concatenate(pts)
    pos += rng.normal(0, jitter, pos.shape)
    pos[:, 0] %= lx
    pos[:, 1] %= ly
    return pos, lx, ly


def test_psi6_is_one_for_triangular_layers_and_low_for_a_layered_liquid():
    pos, lx, ly = _triangular_layers()
    assert mean_psi6(pos, lx, ly) == pytest.approx(1.0, abs=1e-9)
    rng = np.random.default_rng(1)
    liquid = pos.copy()
    liquid[:, 0] = rng.uniform(0, lx, len(pos))
    liquid[:, 1] = rng.uniform(0, ly, len(pos))
    assert mean_psi6(liquid, lx, ly) < 0.7
    # a warm crystal stays well above the liquid
    warm, _, _ = _triangular_layers(jitter=0.05)
    assert mean_psi6(warm, lx, ly) > 0.85
