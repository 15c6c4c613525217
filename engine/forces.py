"""The threaded step: every pair's contact force (contacts.contact), the backstops, and
the kicks and drift of each grain, in one parallel region.

Each thread owns one block of rows (a slab in y, since grains are numbered in cell
order, y slowest; blocks balanced by estimated work, neighbours.balanced_blocks). A pair
inside a block sits in the row of its lower-numbered grain and the thread adds its force to both
grains; a pair across blocks sits in both grains' rows and each thread adds the force on
its own grain (the two copies of its shear history stay exact negatives of each other).
So a thread writes only its own grains' forces, torques and histories, and a given thread
count gives the same bits.

Positions, velocities and spins are read from one set of arrays and the moved ones are
written to another (the caller swaps them each step): a thread may move its grains while
another still reads them as partners, so one region a step needs no barrier.

The loops sit inside the parallel region itself, with no call that takes an array: each
such call counts references on its arrays, and from several threads at once those counts
are contended.
"""
from __future__ import annotations

from numba import njit, prange

from .contacts import contact, wall_force
from .neighbours import displacement_measures

FORCES_ONLY = 0     # `moves`: compute forces and torques only
CLOSE_STEP = 1      # and the step's closing half-kick
NEXT_STEP = 2       # and the closing half-kick, the next step's opening one and its drift


@njit(cache=True, parallel=True)
def step_forces(x, v, w, x_new, v_new, w_new, force, torque, bounds,
                gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear,
                bead_position, n_bottom, v_plate, radius, bead_radius, mass, bead_mass_top, k_n, gamma_n, k_t, mu,
                dt, update, walls, wall_lo, wall_hi, moves, zeroed, dtf_m, dtf_i,
                ref_position, dx_plate, lx, ly, z_bot, z_top, reach_bot, reach_top, plate_part, block_d2):
    """Contact forces and torques of every grain-grain and grain-bead pair (beads do not
    rotate; bottom beads are immobile, m_eff = m; top beads move at the plate's velocity,
    m_eff = m M_b / (m + M_b), M_b = M / n_top) and the backstops' force, from x, v, w.
    Separations are x_i - x_j - image, the periodic image fixed at the list build; a pair
    out of contact loses its history. Each block's x force of the
    grains on the top plate goes to plate_part[t]. Then, by `moves`: nothing; v_new, w_new
    = v, w + half-kick (x_new = x); or v_new, w_new = v, w + two half-kicks, x_new = x + dt
    v_new, and each block's largest displacement measures (neighbours.needs_rebuild, with
    the plate displaced by dx_plate) in block_d2[t]; then force and torque are left zero,
    ready for the next call with `zeroed` (which skips zeroing them)."""
    meff_gg = mass * mass / (mass + mass)
    meff_top = mass * bead_mass_top / (mass + bead_mass_top)
    reach_gg = (2.0 * radius) ** 2
    reach_gb = (radius + bead_radius) ** 2
    for t in prange(bounds.shape[0] - 1):
        first = bounds[t]
        last = bounds[t + 1]
        if not zeroed:
            for i in range(first, last):
                for a in range(3):
                    force[i, a] = 0.0
                    torque[i, a] = 0.0
        plate_fx = 0.0
        for i in range(first, last):
            xi = x[i, 0]
            yi = x[i, 1]
            zi = x[i, 2]
            for k in range(gg_start[i], gg_start[i + 1]):
                j = gg_j[k]
                delx = xi - x[j, 0] - gg_image[k, 0]
                dely = yi - x[j, 1] - gg_image[k, 1]
                delz = zi - x[j, 2]
                rsq = delx * delx + dely * dely + delz * delz
                if rsq >= reach_gg:
                    gg_shear[k, 0] = 0.0
                    gg_shear[k, 1] = 0.0
                    gg_shear[k, 2] = 0.0
                    continue
                fx, fy, fz, t1, t2, t3, s1, s2, s3 = contact(
                    delx, dely, delz, rsq, radius, radius,
                    v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2], w[i, 0], w[i, 1], w[i, 2],
                    w[j, 0], w[j, 1], w[j, 2], meff_gg, k_n, gamma_n, k_t, mu, dt,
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
                if j >= first and j < last:
                    force[j, 0] -= fx
                    force[j, 1] -= fy
                    force[j, 2] -= fz
                    torque[j, 0] -= radius * t1
                    torque[j, 1] -= radius * t2
                    torque[j, 2] -= radius * t3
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
                    v[i, 0] - (v_plate if top else 0.0), v[i, 1], v[i, 2], w[i, 0], w[i, 1], w[i, 2], 0.0, 0.0, 0.0,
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
        plate_part[t] = plate_fx
        if walls:
            for i in range(first, last):
                force[i, 2] += wall_force(x[i, 2], v[i, 2], wall_lo, wall_hi, radius, mass, k_n, gamma_n)
        if moves == CLOSE_STEP:
            for i in range(first, last):
                for a in range(3):
                    x_new[i, a] = x[i, a]
                    v_new[i, a] = v[i, a] + dtf_m * force[i, a]
                    w_new[i, a] = w[i, a] + dtf_i * torque[i, a]
        elif moves == NEXT_STEP:
            d2 = 0.0
            d2_bot = 0.0
            d2_top = 0.0
            for i in range(first, last):
                for a in range(3):
                    f = dtf_m * force[i, a]
                    q = dtf_i * torque[i, a]
                    force[i, a] = 0.0      # ready for the next step's sums
                    torque[i, a] = 0.0
                    vi = v[i, a] + f + f
                    v_new[i, a] = vi
                    w_new[i, a] = w[i, a] + q + q
                    x_new[i, a] = x[i, a] + dt * vi
                a2, b2, c2 = displacement_measures(x_new[i, 0], x_new[i, 1], x_new[i, 2], ref_position[i, 0],
                                                   ref_position[i, 1], ref_position[i, 2], dx_plate, lx, ly,
                                                   z_bot, z_top, reach_bot, reach_top)
                d2 = max(d2, a2)
                d2_bot = max(d2_bot, b2)
                d2_top = max(d2_top, c2)
            block_d2[t, 0] = d2
            block_d2[t, 1] = d2_bot
            block_d2[t, 2] = d2_top
