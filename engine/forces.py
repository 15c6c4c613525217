"""The threaded force pass: every pair's contact force (contacts.contact), the backstops,
and the end of a step for each grain.

Each thread owns one block of rows (a slab in z, since grains are numbered in cell
order; blocks balanced by pair count). A pair sits in the row of its lower-numbered
grain, so its partner is in the same block or a later one: the thread adds forces
directly to the grains of its own block and into its buffer for partners in later
blocks (the pairs across a slab boundary). Then each thread adds the earlier threads'
buffers to its own grains, in thread order. Shear histories belong to their row, so
nothing races, and a given thread count gives the same bits.

The loops sit inside the parallel regions themselves, with no call that takes an
array: each such call counts references on its arrays, and from several threads at
once those counts are contended (a region that only merges the buffers took 47 us with
such a call and 13 us without, on 2 threads).
"""
from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from .contacts import contact, wall_force
from .neighbours import displacement_measures
from .state import F_GRAINS_ON_PLATE, V_PLATE


def buffers(n_grains: int):
    """Per-thread buffers for the current Numba thread count: forces and torques on later
    blocks' grains, each thread's plate force, and the highest grain each buffered."""
    t = numba.get_num_threads()
    return (np.zeros((t, n_grains, 3)), np.zeros((t, n_grains, 3)), np.zeros(t),
            np.full(t, -1, np.int64))


@njit(cache=True)
def row_blocks(gg_start, gb_start, n_blocks):
    """Row boundaries that split the pairs of both lists into n_blocks nearly equal parts."""
    n = gg_start.shape[0] - 1
    total = gg_start[n] + gb_start[n]
    bounds = np.empty(n_blocks + 1, np.int64)
    bounds[0] = 0
    i = 0
    for b in range(1, n_blocks):
        target = total * b // n_blocks
        while i < n and gg_start[i] + gb_start[i] < target:
            i += 1
        bounds[b] = i
    bounds[n_blocks] = n
    return bounds


@njit(cache=True, parallel=True)
def pair_forces(position, velocity, omega, force, torque, force_buf, torque_buf, plate_part, far_last, bounds,
                gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear,
                bead_position, n_bottom, plate, radius, bead_radius, mass, bead_mass_top, k_n, gamma_n, k_t, mu,
                dt, update):
    """Contact forces and torques of every grain-grain and grain-bead pair (beads do not
    rotate; bottom beads are immobile, m_eff = m; top beads move at the plate's velocity,
    m_eff = m M_b / (m + M_b), M_b = M / n_top). Separations are x_i - x_j - image, the
    periodic image fixed at the list build; a pair out of contact loses its history.
    Sets the grains' x force on the top plate."""
    n_blocks = bounds.shape[0] - 1
    v_plate = plate[V_PLATE]
    meff_gg = mass * mass / (mass + mass)
    meff_top = mass * bead_mass_top / (mass + bead_mass_top)
    reach_gg = (2.0 * radius) ** 2
    reach_gb = (radius + bead_radius) ** 2
    for t in prange(n_blocks):
        first = bounds[t]
        last = bounds[t + 1]
        for i in range(first, last):
            for a in range(3):
                force[i, a] = 0.0
                torque[i, a] = 0.0
        far = -1
        plate_fx = 0.0
        for i in range(first, last):
            xi = position[i, 0]
            yi = position[i, 1]
            zi = position[i, 2]
            for k in range(gg_start[i], gg_start[i + 1]):
                j = gg_j[k]
                delx = xi - position[j, 0] - gg_image[k, 0]
                dely = yi - position[j, 1] - gg_image[k, 1]
                delz = zi - position[j, 2]
                rsq = delx * delx + dely * dely + delz * delz
                if rsq >= reach_gg:
                    gg_shear[k, 0] = 0.0
                    gg_shear[k, 1] = 0.0
                    gg_shear[k, 2] = 0.0
                    continue
                fx, fy, fz, t1, t2, t3, s1, s2, s3 = contact(
                    delx, dely, delz, rsq, radius, radius,
                    velocity[i, 0] - velocity[j, 0], velocity[i, 1] - velocity[j, 1],
                    velocity[i, 2] - velocity[j, 2], omega[i, 0], omega[i, 1], omega[i, 2],
                    omega[j, 0], omega[j, 1], omega[j, 2], meff_gg, k_n, gamma_n, k_t, mu, dt,
                    gg_shear[k, 0], gg_shear[k, 1], gg_shear[k, 2], update)
                gg_shear[k, 0] = s1
                gg_shear[k, 1] = s2
                gg_shear[k, 2] = s3
                force[i, 0] += fx
                force[i, 1] += fy
                force[i, 2] += fz
                torque[i, 0] -= radius * t1
                torque[i, 1] -= radius * t2
                torque[i, 2] -= radius * t3
                if j < last:
                    force[j, 0] -= fx
                    force[j, 1] -= fy
                    force[j, 2] -= fz
                    torque[j, 0] -= radius * t1
                    torque[j, 1] -= radius * t2
                    torque[j, 2] -= radius * t3
                else:
                    force_buf[t, j, 0] -= fx
                    force_buf[t, j, 1] -= fy
                    force_buf[t, j, 2] -= fz
                    torque_buf[t, j, 0] -= radius * t1
                    torque_buf[t, j, 1] -= radius * t2
                    torque_buf[t, j, 2] -= radius * t3
                    far = max(far, j)
        for i in range(first, last):
            xi = position[i, 0]
            yi = position[i, 1]
            zi = position[i, 2]
            for k in range(gb_start[i], gb_start[i + 1]):
                b = gb_b[k]
                delx = xi - bead_position[b, 0] - gb_image[k, 0]
                dely = yi - bead_position[b, 1] - gb_image[k, 1]
                delz = zi - bead_position[b, 2]
                rsq = delx * delx + dely * dely + delz * delz
                if rsq >= reach_gb:
                    gb_shear[k, 0] = 0.0
                    gb_shear[k, 1] = 0.0
                    gb_shear[k, 2] = 0.0
                    continue
                top = b >= n_bottom
                fx, fy, fz, t1, t2, t3, s1, s2, s3 = contact(
                    delx, dely, delz, rsq, radius, bead_radius,
                    velocity[i, 0] - (v_plate if top else 0.0), velocity[i, 1], velocity[i, 2],
                    omega[i, 0], omega[i, 1], omega[i, 2], 0.0, 0.0, 0.0,
                    meff_top if top else mass, k_n, gamma_n, k_t, mu, dt,
                    gb_shear[k, 0], gb_shear[k, 1], gb_shear[k, 2], update)
                gb_shear[k, 0] = s1
                gb_shear[k, 1] = s2
                gb_shear[k, 2] = s3
                force[i, 0] += fx
                force[i, 1] += fy
                force[i, 2] += fz
                torque[i, 0] -= radius * t1
                torque[i, 1] -= radius * t2
                torque[i, 2] -= radius * t3
                if top:
                    plate_fx -= fx
        far_last[t] = far
        plate_part[t] = plate_fx
    plate_fx = 0.0
    for t in range(n_blocks):
        plate_fx += plate_part[t]
    plate[F_GRAINS_ON_PLATE] = plate_fx


@njit(cache=True, parallel=True)
def finish_and_move(position, velocity, omega, force, torque, force_buf, torque_buf, far_last, bounds,
                    walls, wall_lo, wall_hi, radius, mass, k_n, gamma_n, kicks, dtf_m, dtf_i, dt,
                    ref_position, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top, block_d2, block_far):
    """Each thread, for the grains of its block: adds the earlier blocks' buffered forces
    (emptying the buffers) and the backstops' force; then, with kicks = 1, this step's
    closing half-kick, or, with kicks = 2, that and the next step's opening half-kick, the
    drift and the displacement measures of the rebuild test (per-block maxima in block_d2,
    block_far). One parallel region for all of it: on few cores, each region's start costs."""
    for t in prange(bounds.shape[0] - 1):
        first = bounds[t]
        last = bounds[t + 1]
        for u in range(t):
            for i in range(first, min(last, far_last[u] + 1)):
                for a in range(3):
                    force[i, a] += force_buf[u, i, a]
                    torque[i, a] += torque_buf[u, i, a]
                    force_buf[u, i, a] = 0.0
                    torque_buf[u, i, a] = 0.0
        if walls:
            for i in range(first, last):
                force[i, 2] += wall_force(position[i, 2], velocity[i, 2], wall_lo, wall_hi, radius, mass, k_n,
                                          gamma_n)
        d_max2 = 0.0
        far = False
        if kicks == 1:
            for i in range(first, last):
                for a in range(3):
                    velocity[i, a] += dtf_m * force[i, a]
                    omega[i, a] += dtf_i * torque[i, a]
        elif kicks == 2:
            for i in range(first, last):
                for a in range(3):
                    f = dtf_m * force[i, a]
                    q = dtf_i * torque[i, a]
                    v = velocity[i, a] + f + f
                    velocity[i, a] = v
                    omega[i, a] = omega[i, a] + q + q
                    position[i, a] += dt * v
            for i in range(first, last):
                d2, too_far = displacement_measures(position[i, 0], position[i, 1], position[i, 2],
                                                    ref_position[i, 0], ref_position[i, 1], ref_position[i, 2],
                                                    dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top)
                d_max2 = max(d_max2, d2)
                far = far or too_far
        block_d2[t] = d_max2
        block_far[t] = far
