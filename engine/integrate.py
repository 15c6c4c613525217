"""Velocity Verlet for grains (LAMMPS `fix nve/sphere`) and the top plate (x only).

One step: half-kick v, w, V with the old forces; drift x, X; rebuild the
lists if the skin is used up; forces at the half-step velocities (shear
history advanced inside); half-kick again. The plate obeys
M dV/dt = F + (x force of the grains on its beads); its y and z are fixed.

Grains are renumbered in cell order (z slowest) at each list build: neighbours
sit close in memory, and a block of numbers is a slab in z. `State.grain_id`
keeps each grain's original number for the output.

Threads: see forces.py; a step has two parallel regions (the pair forces, then
finishing the forces with the kicks, the drift and the rebuild test).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .forces import buffers, finish_and_move, pair_forces, row_blocks
from .neighbours import build_lists_with_images, carry_history, cell_order, needs_rebuild, rebuild_due
from .state import F_GRAINS_ON_PLATE, V_PLATE, X_PLATE, X_PLATE_AT_BUILD, Model, State


@njit(cache=True)
def _wrap(x, length):
    """x in [0, length) for x in (-length, 2 length): exactly Python's x % length there."""
    if x >= length:
        return x - length
    if x < 0.0:
        return x + length
    return x


@njit(cache=True)
def _place_top_beads(bead_position, top_base_x, n_bottom, plate, lx):
    """Top beads at the plate's X: wrapped into the box as at the last list build, then
    carried on by X - X_build, so that the lists' periodic images stay valid."""
    x_build = plate[X_PLATE_AT_BUILD]
    moved = plate[X_PLATE] - x_build
    for b in range(top_base_x.shape[0]):
        bead_position[n_bottom + b, 0] = (top_base_x[b] + x_build) % lx + moved


@njit(cache=True)
def _permute(a, order):
    a[:, :] = a[order]


@njit(cache=True)
def _rebuild(position, velocity, omega, force, torque, grain_id, ref_position, bead_position, top_base_x, n_bottom,
             plate, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear, lx, ly, z_lo, z_hi, cutoff):
    """Wrap grains and beads into the box, renumber the grains in cell order, build new
    lists, carry the shear histories over."""
    for i in range(position.shape[0]):
        position[i, 0] = _wrap(position[i, 0], lx)
        position[i, 1] = _wrap(position[i, 1], ly)
    plate[X_PLATE_AT_BUILD] = plate[X_PLATE]
    _place_top_beads(bead_position, top_base_x, n_bottom, plate, lx)
    order = cell_order(position, lx, ly, z_lo, z_hi, cutoff)
    for a in (position, velocity, omega, force, torque):
        _permute(a, order)
    grain_id[:] = grain_id[order]
    ng_start, ng_j, ng_image, nb_start, nb_b, nb_image = build_lists_with_images(
        position, bead_position, lx, ly, z_lo, z_hi, cutoff)
    ng_shear = carry_history(gg_start, gg_j, gg_shear, ng_start, ng_j, order, True)
    nb_shear = carry_history(gb_start, gb_b, gb_shear, nb_start, nb_b, order, False)
    ref_position[:, :] = position
    return ng_start, ng_j, ng_image, ng_shear, nb_start, nb_b, nb_image, nb_shear


@njit(cache=True, parallel=True)
def _kick_drift(position, velocity, omega, force, torque, dtf_m, dtf_i, dt):
    """The opening half-kick and the drift of a chunk's first step. Positions are not
    wrapped here but at list builds (see _rebuild)."""
    for i in prange(position.shape[0]):
        for a in range(3):
            velocity[i, a] += dtf_m * force[i, a]
            omega[i, a] += dtf_i * torque[i, a]
            position[i, a] += dt * velocity[i, a]


@njit(cache=True)
def run_steps(n_steps, position, velocity, omega, force, torque, force_buf, torque_buf, plate_part, far_last,
              plate, bead_position, top_base_x, n_bottom, grain_id,
              ref_position, gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear,
              lx, ly, wall_lo, wall_hi, walls, radius, bead_radius, mass, inertia,
              plate_mass, bead_mass_top, applied_force, k_n, gamma_n, k_t, mu, dt, skin, cutoff,
              z_bot, z_top, reach_bot, reach_top):
    """Advance n_steps; return the (possibly rebuilt) lists and the number of rebuilds.
    Two parallel regions a step: the pair forces, then finishing the forces together with
    the half-kicks, the drift and the rebuild test."""
    if n_steps == 0:
        return gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear, 0
    dtf = 0.5 * dt
    dtf_m = dtf / mass
    dtf_i = dtf / inertia
    rebuilds = 0
    n_blocks = force_buf.shape[0]
    bounds = row_blocks(gg_start, gb_start, n_blocks)
    block_d2 = np.zeros(n_blocks)
    block_far = np.zeros(n_blocks, np.bool_)
    # first half-kick and drift of the first step
    _kick_drift(position, velocity, omega, force, torque, dtf_m, dtf_i, dt)
    plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
    plate[X_PLATE] += dt * plate[V_PLATE]
    _place_top_beads(bead_position, top_base_x, n_bottom, plate, lx)
    due = needs_rebuild(position, ref_position, plate[X_PLATE] - plate[X_PLATE_AT_BUILD], lx, ly, skin, cutoff,
                        z_bot, z_top, reach_bot, reach_top)
    for step in range(n_steps):
        if due:
            gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear = _rebuild(
                position, velocity, omega, force, torque, grain_id, ref_position, bead_position, top_base_x,
                n_bottom, plate, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear, lx, ly, wall_lo, wall_hi, cutoff)
            bounds = row_blocks(gg_start, gb_start, n_blocks)
            rebuilds += 1
        pair_forces(position, velocity, omega, force, torque, force_buf, torque_buf, plate_part, far_last, bounds,
                     gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear,
                     bead_position, n_bottom, plate, radius, bead_radius, mass, bead_mass_top, k_n, gamma_n, k_t, mu,
                     dt, True)
        last = step == n_steps - 1
        # second half-kick of this step; unless last, first half-kick and drift of the next
        plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
        if not last:
            plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
            plate[X_PLATE] += dt * plate[V_PLATE]
        kicks = 1 if last else 2
        dx_plate = plate[X_PLATE] - plate[X_PLATE_AT_BUILD]
        finish_and_move(position, velocity, omega, force, torque, force_buf, torque_buf, far_last, bounds,
                         walls, wall_lo, wall_hi, radius, mass, k_n, gamma_n, kicks, dtf_m, dtf_i, dt,
                         ref_position, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top,
                         block_d2, block_far)
        if not last:
            _place_top_beads(bead_position, top_base_x, n_bottom, plate, lx)
            due = rebuild_due(block_d2.max(), block_far.any(), dx_plate, z_bot, z_top, cutoff, skin)
    return gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear, rebuilds


def _top_base_x(model: Model) -> np.ndarray:
    return np.ascontiguousarray(model.plates.top_base[:, 0])


def setup(model: Model, state: State) -> None:
    """Build the lists from scratch (keeping any history they had) and compute forces without advancing s."""
    s = state
    s.bead_position = model.plates.bead_positions(s.plate[X_PLATE], model.lx)
    (s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear) = _rebuild(
        s.position, s.velocity, s.omega, s.force, s.torque, s.grain_id, s.ref_position, s.bead_position,
        _top_base_x(model), model.plates.n_bottom, s.plate, s.gg_start, s.gg_j, s.gg_shear, s.gb_start, s.gb_b,
        s.gb_shear, model.lx, model.ly, model.wall_lo, model.wall_hi, model.cutoff)
    force_buf, torque_buf, plate_part, far_last = buffers(s.n_grains)
    bounds = row_blocks(s.gg_start, s.gb_start, force_buf.shape[0])
    pair_forces(s.position, s.velocity, s.omega, s.force, s.torque, force_buf, torque_buf, plate_part, far_last,
                bounds, s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear,
                s.bead_position, model.plates.n_bottom, s.plate, model.radius, model.bead_radius, model.mass,
                model.bead_mass_top, model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, False)
    n_blocks = force_buf.shape[0]
    finish_and_move(s.position, s.velocity, s.omega, s.force, s.torque, force_buf, torque_buf, far_last, bounds,
                    model.walls, model.wall_lo, model.wall_hi, model.radius, model.mass, model.k_n, model.gamma_n,
                    0, 0.0, 0.0, 0.0, s.ref_position, 0.0, model.lx, model.ly, model.skin,
                    *model.rebuild_geometry(), np.zeros(n_blocks), np.zeros(n_blocks, np.bool_))


def advance(model: Model, state: State, n_steps: int) -> None:
    """Run n_steps of velocity Verlet in place (state must have been through `setup`)."""
    s = state
    out = run_steps(
        n_steps, s.position, s.velocity, s.omega, s.force, s.torque, *buffers(s.n_grains), s.plate, s.bead_position,
        _top_base_x(model), model.plates.n_bottom, s.grain_id,
        s.ref_position, s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear,
        model.lx, model.ly, model.wall_lo, model.wall_hi, model.walls, model.radius, model.bead_radius,
        model.mass, model.inertia, model.plate_mass, model.bead_mass_top, model.applied_force,
        model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, model.skin, model.cutoff,
        *model.rebuild_geometry())
    (s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear, rebuilds) = out
    s.n_rebuilds += rebuilds
    s.step += n_steps
