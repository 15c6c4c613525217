"""Relaxation of a start to small overlaps: FIRE (Bitzek et al., PRL 97, 170201, 2006).

Energy U = sum over touching grain-grain, grain-bead and grain-wall pairs of
delta^2 / 2 (unit stiffness: only the minimum matters, not its time scale).
Beads and walls are fixed; the grains move until the largest overlap falls
below `tol`.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .neighbours import _min_image, build_lists, needs_rebuild

FIRE_N_MIN = 5
FIRE_F_INC = 1.1
FIRE_F_DEC = 0.5
FIRE_ALPHA0 = 0.1
FIRE_F_ALPHA = 0.99
FIRE_DT0 = 0.02
FIRE_DT_MAX = 0.2
MAX_MOVE = 0.05       # largest step of one grain in one iteration, d


@njit(cache=True)
def overlap_forces(position, bead_position, gg_start, gg_j, gb_start, gb_b, force,
                   lx, ly, wall_lo, wall_hi, walls, radius, bead_radius):
    """force = -dU/dx for U = sum delta^2 / 2; returns the largest overlap delta."""
    force[:, :] = 0.0
    worst = 0.0
    n = position.shape[0]
    for i in range(n):
        for k in range(gg_start[i], gg_start[i + 1]):
            j = gg_j[k]
            dx = _min_image(position[i, 0] - position[j, 0], lx)
            dy = _min_image(position[i, 1] - position[j, 1], ly)
            dz = position[i, 2] - position[j, 2]
            r = np.sqrt(dx * dx + dy * dy + dz * dz)
            d = 2.0 * radius - r
            if d > 0.0:
                worst = max(worst, d)
                s = d / max(r, 1e-12)
                force[i, 0] += s * dx
                force[i, 1] += s * dy
                force[i, 2] += s * dz
                force[j, 0] -= s * dx
                force[j, 1] -= s * dy
                force[j, 2] -= s * dz
        for k in range(gb_start[i], gb_start[i + 1]):
            b = gb_b[k]
            dx = _min_image(position[i, 0] - bead_position[b, 0], lx)
            dy = _min_image(position[i, 1] - bead_position[b, 1], ly)
            dz = position[i, 2] - bead_position[b, 2]
            r = np.sqrt(dx * dx + dy * dy + dz * dz)
            d = radius + bead_radius - r
            if d > 0.0:
                worst = max(worst, d)
                s = d / max(r, 1e-12)
                force[i, 0] += s * dx
                force[i, 1] += s * dy
                force[i, 2] += s * dz
        if walls:
            d = radius - (position[i, 2] - wall_lo)
            if d > 0.0:
                worst = max(worst, d)
                force[i, 2] += d
            d = radius - (wall_hi - position[i, 2])
            if d > 0.0:
                worst = max(worst, d)
                force[i, 2] -= d
    return worst


@njit(cache=True)
def fire_relax(position, bead_position, lx, ly, wall_lo, wall_hi, walls, radius, bead_radius,
               skin, tol, max_iter):
    """Move grains (in place) until the largest overlap < tol; return (iterations, largest overlap)."""
    n = position.shape[0]
    cutoff = radius + max(radius, bead_radius) + skin
    velocity = np.zeros((n, 3))
    force = np.zeros((n, 3))
    ref = position.copy()
    gg_start, gg_j, gb_start, gb_b = build_lists(position, bead_position, lx, ly, wall_lo, wall_hi, cutoff)
    worst = overlap_forces(position, bead_position, gg_start, gg_j, gb_start, gb_b, force,
                           lx, ly, wall_lo, wall_hi, walls, radius, bead_radius)
    dt = FIRE_DT0
    alpha = FIRE_ALPHA0
    n_pos = 0
    for it in range(max_iter):
        if worst < tol:
            return it, worst
        # semi-implicit Euler, then FIRE's velocity mixing
        for i in range(n):
            for a in range(3):
                velocity[i, a] += dt * force[i, a]
        power = 0.0
        v2 = 0.0
        f2 = 0.0
        for i in range(n):
            for a in range(3):
                power += force[i, a] * velocity[i, a]
                v2 += velocity[i, a] ** 2
                f2 += force[i, a] ** 2
        if power > 0.0:
            mix = alpha * np.sqrt(v2 / max(f2, 1e-300))
            for i in range(n):
                for a in range(3):
                    velocity[i, a] = (1.0 - alpha) * velocity[i, a] + mix * force[i, a]
            n_pos += 1
            if n_pos > FIRE_N_MIN:
                dt = min(dt * FIRE_F_INC, FIRE_DT_MAX)
                alpha *= FIRE_F_ALPHA
        else:
            n_pos = 0
            dt *= FIRE_F_DEC
            alpha = FIRE_ALPHA0
            velocity[:, :] = 0.0
        for i in range(n):
            step2 = (velocity[i, 0] ** 2 + velocity[i, 1] ** 2 + velocity[i, 2] ** 2) * dt * dt
            shrink = 1.0
            if step2 > MAX_MOVE * MAX_MOVE:
                shrink = MAX_MOVE / np.sqrt(step2)
            for a in range(3):
                position[i, a] += shrink * dt * velocity[i, a]
            position[i, 0] %= lx
            position[i, 1] %= ly
        if needs_rebuild(position, ref, 0.0, lx, ly, skin, cutoff, wall_lo, wall_hi, np.inf, -np.inf):
            gg_start, gg_j, gb_start, gb_b = build_lists(position, bead_position, lx, ly, wall_lo, wall_hi, cutoff)
            ref[:, :] = position
        worst = overlap_forces(position, bead_position, gg_start, gg_j, gb_start, gb_b, force,
                               lx, ly, wall_lo, wall_hi, walls, radius, bead_radius)
    return max_iter, worst
