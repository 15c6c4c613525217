"""Velocity Verlet for grains (LAMMPS `fix nve/sphere`) and the top plate (x only).

One step: half-kick v, w, V with the old forces; drift x, X; rebuild the
lists if the skin is used up; forces at the half-step velocities (shear
history advanced inside); half-kick again. The plate obeys
M dV/dt = F + (x force of the grains on its beads); its y and z are fixed.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .contacts import grain_bead_forces, grain_grain_forces, wall_forces
from .neighbours import build_lists, carry_history, needs_rebuild
from .state import F_GRAINS_ON_PLATE, V_PLATE, X_PLATE, X_PLATE_AT_BUILD, Model, State


@njit(cache=True)
def _forces(position, velocity, omega, force, torque, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear,
            bead_position, n_bottom, plate, lx, ly, wall_lo, wall_hi, walls,
            radius, bead_radius, mass, bead_mass_top, k_n, gamma_n, k_t, mu, dt, update):
    force[:, :] = 0.0
    torque[:, :] = 0.0
    grain_grain_forces(position, velocity, omega, force, torque, gg_start, gg_j, gg_shear,
                       lx, ly, radius, mass, k_n, gamma_n, k_t, mu, dt, update)
    plate[F_GRAINS_ON_PLATE] = grain_bead_forces(
        position, velocity, omega, force, torque, gb_start, gb_b, gb_shear, bead_position, n_bottom,
        plate[V_PLATE], bead_mass_top, lx, ly, radius, bead_radius, mass, k_n, gamma_n, k_t, mu, dt, update)
    if walls:
        wall_forces(position, velocity, force, wall_lo, wall_hi, radius, mass, k_n, gamma_n)


@njit(cache=True)
def _rebuild(position, ref_position, bead_position, plate, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear,
             lx, ly, z_lo, z_hi, cutoff):
    ng_start, ng_j, nb_start, nb_b = build_lists(position, bead_position, lx, ly, z_lo, z_hi, cutoff)
    ng_shear = carry_history(gg_start, gg_j, gg_shear, ng_start, ng_j)
    nb_shear = carry_history(gb_start, gb_b, gb_shear, nb_start, nb_b)
    ref_position[:, :] = position
    plate[X_PLATE_AT_BUILD] = plate[X_PLATE]
    return ng_start, ng_j, ng_shear, nb_start, nb_b, nb_shear


@njit(cache=True)
def _place_top_beads(bead_position, top_base_x, n_bottom, x_plate, lx):
    for b in range(top_base_x.shape[0]):
        x = (top_base_x[b] + x_plate) % lx
        bead_position[n_bottom + b, 0] = x


@njit(cache=True)
def run_steps(n_steps, position, velocity, omega, force, torque, plate, bead_position, top_base_x, n_bottom,
              ref_position, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear,
              lx, ly, wall_lo, wall_hi, walls, radius, bead_radius, mass, inertia,
              plate_mass, bead_mass_top, applied_force, k_n, gamma_n, k_t, mu, dt, skin, cutoff):
    """Advance n_steps; return the (possibly rebuilt) lists and the number of rebuilds."""
    n = position.shape[0]
    dtf = 0.5 * dt
    dtf_m = dtf / mass
    dtf_i = dtf / inertia
    rebuilds = 0
    for _ in range(n_steps):
        for i in range(n):
            for a in range(3):
                velocity[i, a] += dtf_m * force[i, a]
                omega[i, a] += dtf_i * torque[i, a]
                position[i, a] += dt * velocity[i, a]
            position[i, 0] %= lx
            position[i, 1] %= ly
        plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
        plate[X_PLATE] += dt * plate[V_PLATE]
        _place_top_beads(bead_position, top_base_x, n_bottom, plate[X_PLATE], lx)
        if needs_rebuild(position, ref_position, plate[X_PLATE] - plate[X_PLATE_AT_BUILD], lx, ly, skin):
            gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear = _rebuild(
                position, ref_position, bead_position, plate, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear,
                lx, ly, wall_lo, wall_hi, cutoff)
            rebuilds += 1
        _forces(position, velocity, omega, force, torque, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear,
                bead_position, n_bottom, plate, lx, ly, wall_lo, wall_hi, walls,
                radius, bead_radius, mass, bead_mass_top, k_n, gamma_n, k_t, mu, dt, True)
        for i in range(n):
            for a in range(3):
                velocity[i, a] += dtf_m * force[i, a]
                omega[i, a] += dtf_i * torque[i, a]
        plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
    return gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear, rebuilds


def setup(model: Model, state: State) -> None:
    """Build the lists from scratch (keeping any history they had) and compute forces without advancing s."""
    s = state
    s.bead_position = model.plates.bead_positions(s.plate[X_PLATE], model.lx)
    (s.gg_start, s.gg_j, s.gg_shear, s.gb_start, s.gb_b, s.gb_shear) = _rebuild(
        s.position, s.ref_position, s.bead_position, s.plate, s.gg_start, s.gg_j, s.gg_shear,
        s.gb_start, s.gb_b, s.gb_shear, model.lx, model.ly, model.wall_lo, model.wall_hi, model.cutoff)
    _forces(s.position, s.velocity, s.omega, s.force, s.torque, s.gg_start, s.gg_j, s.gg_shear,
            s.gb_start, s.gb_b, s.gb_shear, s.bead_position, model.plates.n_bottom, s.plate,
            model.lx, model.ly, model.wall_lo, model.wall_hi, model.walls, model.radius, model.bead_radius,
            model.mass, model.bead_mass_top, model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, False)


def advance(model: Model, state: State, n_steps: int) -> None:
    """Run n_steps of velocity Verlet in place (state must have been through `setup`)."""
    s = state
    out = run_steps(
        n_steps, s.position, s.velocity, s.omega, s.force, s.torque, s.plate, s.bead_position,
        np.ascontiguousarray(model.plates.top_base[:, 0]), model.plates.n_bottom,
        s.ref_position, s.gg_start, s.gg_j, s.gg_shear, s.gb_start, s.gb_b, s.gb_shear,
        model.lx, model.ly, model.wall_lo, model.wall_hi, model.walls, model.radius, model.bead_radius,
        model.mass, model.inertia, model.plate_mass, model.bead_mass_top, model.applied_force,
        model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, model.skin, model.cutoff)
    (s.gg_start, s.gg_j, s.gg_shear, s.gb_start, s.gb_b, s.gb_shear, rebuilds) = out
    s.n_rebuilds += rebuilds
    s.step += n_steps
