"""Observables of one configuration (docs/model.md, 'Observables').

- S(k) = |sum_j exp(i k . x_j)|^2 / N at k = (0, 0, k_z): the study's S_k at
  k_z = 2 pi / d, and its peak over a scan of k_z (layering);
- mean |psi6| over grains: psi6_j = (1/n_j) sum exp(6 i theta_jl) over the
  2D neighbours l of j in its layer (|dz| < layer_dz, in-plane distance <
  psi6_cutoff); 1 for a triangular crystal, about 0.5 for a layered liquid;
- kinetic energy, largest overlap, mean contact number, z profiles.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .neighbours import _min_image, build_lists

PSI6_CUTOFF = 1.4       # d: between the first (1) and second (sqrt 3) shell of a triangular layer
PSI6_LAYER_DZ = 0.45    # d: half of the ~0.9 d layer spacing


@njit(cache=True)
def structure_factor(z, kz):
    """S(k_z) for each k_z in kz, from grain heights z."""
    n = z.shape[0]
    out = np.empty(kz.shape[0])
    for m in range(kz.shape[0]):
        c = 0.0
        s = 0.0
        for j in range(n):
            c += np.cos(kz[m] * z[j])
            s += np.sin(kz[m] * z[j])
        out[m] = (c * c + s * s) / n
    return out


@njit(cache=True)
def _psi6_from_pairs(position, start, partner, lx, ly, layer_dz, cutoff):
    n = position.shape[0]
    re = np.zeros(n)
    im = np.zeros(n)
    count = np.zeros(n, np.int64)
    cut2 = cutoff * cutoff
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            j = partner[k]
            dz = position[i, 2] - position[j, 2]
            if abs(dz) >= layer_dz:
                continue
            dx = _min_image(position[i, 0] - position[j, 0], lx)
            dy = _min_image(position[i, 1] - position[j, 1], ly)
            if dx * dx + dy * dy >= cut2:
                continue
            theta = np.arctan2(dy, dx)
            c = np.cos(6.0 * theta)
            s = np.sin(6.0 * theta)   # the bond seen from j is theta + pi: same 6-fold phase
            re[i] += c
            im[i] += s
            re[j] += c
            im[j] += s
            count[i] += 1
            count[j] += 1
    total = 0.0
    m = 0
    for i in range(n):
        if count[i] > 0:
            total += np.sqrt(re[i] ** 2 + im[i] ** 2) / count[i]
            m += 1
    return total / m if m > 0 else 0.0


def mean_psi6(position, lx, ly, layer_dz=PSI6_LAYER_DZ, cutoff=PSI6_CUTOFF):
    """Mean |psi6| over grains that have at least one in-layer neighbour."""
    position = np.array(position, dtype=np.float64)
    position[:, 0] %= lx
    position[:, 1] %= ly
    reach = float(np.hypot(cutoff, layer_dz))
    start, partner, _, _ = build_lists(position, np.empty((0, 3)), lx, ly,
                                       float(position[:, 2].min()), float(position[:, 2].max()) + 1e-9, reach)
    return _psi6_from_pairs(position, start, partner, lx, ly, layer_dz, cutoff)


@njit(cache=True)
def contact_stats(position, bead_position, gg_start, gg_j, gb_start, gb_b, lx, ly,
                  wall_lo, wall_hi, walls, radius, bead_radius):
    """(largest overlap, grain-grain contacts, grain-bead contacts, grain-wall contacts).
    A pair listed in both its rows (across threads' blocks) is counted once."""
    worst = 0.0
    n_gg = 0
    n_gb = 0
    n_gw = 0
    for i in range(position.shape[0]):
        for k in range(gg_start[i], gg_start[i + 1]):
            j = gg_j[k]
            if j < i:
                continue
            dx = _min_image(position[i, 0] - position[j, 0], lx)
            dy = _min_image(position[i, 1] - position[j, 1], ly)
            dz = position[i, 2] - position[j, 2]
            d = 2.0 * radius - np.sqrt(dx * dx + dy * dy + dz * dz)
            if d > 0.0:
                n_gg += 1
                worst = max(worst, d)
        for k in range(gb_start[i], gb_start[i + 1]):
            b = gb_b[k]
            dx = _min_image(position[i, 0] - bead_position[b, 0], lx)
            dy = _min_image(position[i, 1] - bead_position[b, 1], ly)
            dz = position[i, 2] - bead_position[b, 2]
            d = radius + bead_radius - np.sqrt(dx * dx + dy * dy + dz * dz)
            if d > 0.0:
                n_gb += 1
                worst = max(worst, d)
        if walls:
            for d in (radius - (position[i, 2] - wall_lo), radius - (wall_hi - position[i, 2])):
                if d > 0.0:
                    n_gw += 1
                    worst = max(worst, d)
    return worst, n_gg, n_gb, n_gw


def translational_kinetic_energy(velocity, mass):
    """Translational kinetic energy of the grains, m d^2 / t^2."""
    return 0.5 * mass * float(np.sum(velocity ** 2))


def kinetic_energy(velocity, omega, mass, inertia):
    """Translational plus rotational kinetic energy of the grains, m d^2 / t^2."""
    return translational_kinetic_energy(velocity, mass) + 0.5 * inertia * float(np.sum(omega ** 2))


@njit(cache=True)
def accumulate_profiles(z, vx, z_lo, z_hi, count, sum_vx):
    """Add one sample to the per-bin grain count and sum of v_x."""
    nb = count.shape[0]
    width = (z_hi - z_lo) / nb
    for i in range(z.shape[0]):
        b = int(np.floor((z[i] - z_lo) / width))
        if 0 <= b < nb:
            count[b] += 1
            sum_vx[b] += vx[i]
