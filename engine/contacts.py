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
            meff, k_n, gamma_n, k_t, mu, dt, s1, s2, s3, update):
    """Force on i (fx, fy, fz), t = n x F_t (torque on i is -R_i t) and the pair's new shear
    displacement s. Scalars only: an array argument would cost reference counting per contact,
    and with several threads that count is contended."""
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
        s1 += vtr1 * dt
        s2 += vtr2 * dt
        s3 += vtr3 * dt
    # LAMMPS's shrmag = |s| only decides below whether |s| > 0: its square decides the same
    shrmag2 = s1 ** 2 + s2 ** 2 + s3 ** 2
    if update:
        rsht = (s1 * delx + s2 * dely + s3 * delz) * rsqinv
        s1 -= rsht * delx
        s2 -= rsht * dely
        s3 -= rsht * delz
    fs1 = -k_t * s1
    fs2 = -k_t * s2
    fs3 = -k_t * s3
    fs = np.sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3)
    fn = mu * abs(ccel * r)
    if fs > fn:
        if shrmag2 != 0.0:
            scale = fn / fs
            s1 *= scale
            s2 *= scale
            s3 *= scale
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
    return fx, fy, fz, t1, t2, t3, s1, s2, s3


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
