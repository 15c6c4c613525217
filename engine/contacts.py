"""Contact forces: Silbert L3 (Hookean with shear history and Coulomb cap), as LAMMPS
`pair gran/hooke/history kn kt gamma_n 0 mu 0`, operation for operation.

For a pair i, j with del = x_i - x_j, r = |del|, n = del / r, delta = R_i + R_j - r:
  F_n     = k_n delta n - gamma_n m_eff (v_ij . n) n
  v_t     = v_ij - (v_ij . n) n - (R_i w_i + R_j w_j) x n
  s      <- s + v_t dt;  s <- s - (s . n) n            (only when `update`)
  F_t     = -k_t s, capped: |F_t| <= mu |F_n| (s rescaled with it)
  force on i: F_n + F_t; on j: -(F_n + F_t); torque on i: -R_i n x F_t, on j: -R_j n x F_t.
Units: force m d / t^2, torque m d^2 / t^2.
"""
from __future__ import annotations

import numpy as np
from numba import njit



@njit(cache=True)
def contact(delx, dely, delz, rsq, radi, radj, vr1, vr2, vr3, wi1, wi2, wi3, wj1, wj2, wj3,
            meff, k_n, gamma_n, k_t, mu, dt, shear, k, update):
    """Force on i (fx, fy, fz) and t = n x F_t (torque on i is -R_i t), advancing shear[k]."""
    r = np.sqrt(rsq)
    rinv = 1.0 / r
    rsqinv = 1.0 / rsq
    vnnr = vr1 * delx + vr2 * dely + vr3 * delz
    vn1 = delx * vnnr * rsqinv
    vn2 = dely * vnnr * rsqinv
    vn3 = delz * vnnr * rsqinv
    vt1 = vr1 - vn1
    vt2 = vr2 - vn2
    vt3 = vr3 - vn3
    wr1 = (radi * wi1 + radj * wj1) * rinv
    wr2 = (radi * wi2 + radj * wj2) * rinv
    wr3 = (radi * wi3 + radj * wj3) * rinv
    damp = meff * gamma_n * vnnr * rsqinv
    ccel = k_n * (radi + radj - r) * rinv - damp
    vtr1 = vt1 - (delz * wr2 - dely * wr3)
    vtr2 = vt2 - (delx * wr3 - delz * wr1)
    vtr3 = vt3 - (dely * wr1 - delx * wr2)
    if update:
        shear[k, 0] += vtr1 * dt
        shear[k, 1] += vtr2 * dt
        shear[k, 2] += vtr3 * dt
    shrmag = np.sqrt(shear[k, 0] ** 2 + shear[k, 1] ** 2 + shear[k, 2] ** 2)
    if update:
        rsht = (shear[k, 0] * delx + shear[k, 1] * dely + shear[k, 2] * delz) * rsqinv
        shear[k, 0] -= rsht * delx
        shear[k, 1] -= rsht * dely
        shear[k, 2] -= rsht * delz
    fs1 = -k_t * shear[k, 0]
    fs2 = -k_t * shear[k, 1]
    fs3 = -k_t * shear[k, 2]
    fs = np.sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3)
    fn = mu * abs(ccel * r)
    if fs > fn:
        if shrmag != 0.0:
            scale = fn / fs
            shear[k, 0] *= scale
            shear[k, 1] *= scale
            shear[k, 2] *= scale
            fs1 *= scale
            fs2 *= scale
            fs3 *= scale
        else:
            fs1 = 0.0
            fs2 = 0.0
            fs3 = 0.0
    fx = delx * ccel + fs1
    fy = dely * ccel + fs2
    fz = delz * ccel + fs3
    t1 = rinv * (dely * fs3 - delz * fs2)
    t2 = rinv * (delz * fs1 - delx * fs3)
    t3 = rinv * (delx * fs2 - dely * fs1)
    return fx, fy, fz, t1, t2, t3


@njit(cache=True)
def grain_grain_forces(first_row, last_row, position, velocity, omega, force, torque, force_far, torque_far,
                       gg_start, gg_j, gg_image, gg_shear, radius, mass, k_n, gamma_n, k_t, mu, dt, update):
    """Add the contact forces and torques of the pairs in rows first_row..last_row-1 of the
    grain-grain list, on both grains; a partner j >= last_row gets its share in
    force_far/torque_far instead. Resets the history of separated pairs. Separations are
    x_i - x_j - image (the periodic image fixed at the list build)."""
    # one loop nest, no call per row: a call per row would pay reference counting on every array
    meff = mass * mass / (mass + mass)
    rad_sum2 = (2.0 * radius) ** 2
    for i in range(first_row, last_row):
        xi = position[i, 0]
        yi = position[i, 1]
        zi = position[i, 2]
        for k in range(gg_start[i], gg_start[i + 1]):
            j = gg_j[k]
            delx = xi - position[j, 0] - gg_image[k, 0]
            dely = yi - position[j, 1] - gg_image[k, 1]
            delz = zi - position[j, 2]
            rsq = delx * delx + dely * dely + delz * delz
            if rsq >= rad_sum2:
                gg_shear[k, 0] = 0.0
                gg_shear[k, 1] = 0.0
                gg_shear[k, 2] = 0.0
                continue
            fx, fy, fz, t1, t2, t3 = contact(
                delx, dely, delz, rsq, radius, radius,
                velocity[i, 0] - velocity[j, 0], velocity[i, 1] - velocity[j, 1], velocity[i, 2] - velocity[j, 2],
                omega[i, 0], omega[i, 1], omega[i, 2], omega[j, 0], omega[j, 1], omega[j, 2],
                meff, k_n, gamma_n, k_t, mu, dt, gg_shear, k, update)
            force[i, 0] += fx
            force[i, 1] += fy
            force[i, 2] += fz
            torque[i, 0] -= radius * t1
            torque[i, 1] -= radius * t2
            torque[i, 2] -= radius * t3
            if j < last_row:
                force[j, 0] -= fx
                force[j, 1] -= fy
                force[j, 2] -= fz
                torque[j, 0] -= radius * t1
                torque[j, 1] -= radius * t2
                torque[j, 2] -= radius * t3
            else:
                force_far[j, 0] -= fx
                force_far[j, 1] -= fy
                force_far[j, 2] -= fz
                torque_far[j, 0] -= radius * t1
                torque_far[j, 1] -= radius * t2
                torque_far[j, 2] -= radius * t3


@njit(cache=True)
def grain_bead_forces(first_row, last_row, position, velocity, omega, force, torque, gb_start, gb_b,
                      gb_image, gb_shear, bead_position, n_bottom, plate_velocity, bead_mass_top,
                      radius, bead_radius, mass, k_n, gamma_n, k_t, mu, dt, update):
    """Add the grain-bead contact forces of grains first_row..last_row-1; return their x
    force on the top plate.

    Bottom beads are immobile (infinite mass: m_eff = m); top beads move with
    velocity (plate_velocity, 0, 0), m_eff = m M_b / (m + M_b), M_b = M / n_top.
    Beads do not rotate.
    """
    meff_bottom = mass
    meff_top = mass * bead_mass_top / (mass + bead_mass_top)
    rad_sum2 = (radius + bead_radius) ** 2
    plate_fx = 0.0
    for i in range(first_row, last_row):
        for k in range(gb_start[i], gb_start[i + 1]):
            b = gb_b[k]
            delx = position[i, 0] - bead_position[b, 0] - gb_image[k, 0]
            dely = position[i, 1] - bead_position[b, 1] - gb_image[k, 1]
            delz = position[i, 2] - bead_position[b, 2]
            rsq = delx * delx + dely * dely + delz * delz
            if rsq >= rad_sum2:
                gb_shear[k, 0] = 0.0
                gb_shear[k, 1] = 0.0
                gb_shear[k, 2] = 0.0
                continue
            top = b >= n_bottom
            vbx = plate_velocity if top else 0.0
            fx, fy, fz, t1, t2, t3 = contact(
                delx, dely, delz, rsq, radius, bead_radius,
                velocity[i, 0] - vbx, velocity[i, 1], velocity[i, 2],
                omega[i, 0], omega[i, 1], omega[i, 2], 0.0, 0.0, 0.0,
                meff_top if top else meff_bottom, k_n, gamma_n, k_t, mu, dt, gb_shear, k, update)
            force[i, 0] += fx
            force[i, 1] += fy
            force[i, 2] += fz
            torque[i, 0] -= radius * t1
            torque[i, 1] -= radius * t2
            torque[i, 2] -= radius * t3
            if top:
                plate_fx -= fx
    return plate_fx


@njit(cache=True)
def wall_force(z, vz, z_lo, z_hi, radius, mass, k_n, gamma_n):
    """z force of the flat frictionless backstops at z_lo and z_hi on a grain at height z:
    k_n delta n_z - gamma_n m v_z for each touching wall (m_eff = m)."""
    fz = 0.0
    d_lo = radius - (z - z_lo)
    if d_lo > 0.0:
        fz += k_n * d_lo - gamma_n * mass * vz
    d_hi = radius - (z_hi - z)
    if d_hi > 0.0:
        fz += -k_n * d_hi - gamma_n * mass * vz
    return fz
