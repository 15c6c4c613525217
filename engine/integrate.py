"""Velocity Verlet for grains (LAMMPS `fix nve/sphere`) and the top plate (x only).

One step: half-kick v, w, V with the old forces; drift x, X; rebuild the
lists if the skin is used up; forces at the half-step velocities (shear
history advanced inside); half-kick again. The plate obeys
M dV/dt = F + (x force of the grains on its beads); its y and z are fixed.

Grains are renumbered in cell order (y slowest) at each list build: neighbours
sit close in memory, and a block of numbers is a slab in y. `State.grain_id`
keeps each grain's original number for the output.

Threads: one block of grains each (forces.py), fixed at each list build; a step
is one parallel region (forces, the closing half-kick, the next step's opening
half-kick and drift, the rebuild test), then the plate's update.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from .forces import CLOSE_STEP, FORCES_ONLY, NEXT_STEP, step_forces
from .neighbours import balanced_blocks, build_cell_ordered, carry_history, cell_bins, needs_rebuild, rebuild_due
from .state import F_GRAINS_ON_PLATE, V_PLATE, X_PLATE, X_PLATE_AT_BUILD, Model, State


@njit(cache=True)
def _wrap(x, length):
    """x in [0, length) for x in (-length, 2 length): Python's x % length there, except that a
    tiny negative x, for which x + length rounds to length, gives 0 (the list build needs
    positions below length: a grain at length would be binned into cell 0 without the
    image that makes its neighbours there near)."""
    if x >= length:
        return x - length
    if x < 0.0:
        y = x + length
        return y if y < length else 0.0
    return x


@njit(cache=True)
def _wrapped_top_base(top_base_x, plate, lx):
    """The top beads' x at the last list build, wrapped into the box."""
    out = np.empty(top_base_x.shape[0])
    for b in range(top_base_x.shape[0]):
        out[b] = (top_base_x[b] + plate[X_PLATE_AT_BUILD]) % lx
    return out


@njit(cache=True)
def _move_top_beads(bead_position, wrapped_top_base, n_bottom, plate):
    """Top beads at the plate's X: wrapped into the box as at the last list build, then
    carried on by X - X_build, so that the lists' periodic images stay valid."""
    moved = plate[X_PLATE] - plate[X_PLATE_AT_BUILD]
    for b in range(wrapped_top_base.shape[0]):
        bead_position[n_bottom + b, 0] = wrapped_top_base[b] + moved


@njit(cache=True, parallel=True)
def _renumber(order, position, velocity, omega, x_out, v_out, w_out, old_id, grain_id, ref_position, cell_of,
              new_cell):
    """Slot i takes what slot order[i] held: positions (into x_out, and as the new reference
    positions of the rebuild test), velocities, spins (into v_out, w_out), grain numbers
    (from old_id, a copy of grain_id) and cells. Forces and torques are not carried: a
    rebuild is always followed by a force computation. (Written out component by component:
    this loop scales with threads, one over range(3) did not.)"""
    for i in prange(order.shape[0]):
        o = order[i]
        x0 = position[o, 0]
        x1 = position[o, 1]
        x2 = position[o, 2]
        x_out[i, 0] = x0
        x_out[i, 1] = x1
        x_out[i, 2] = x2
        ref_position[i, 0] = x0
        ref_position[i, 1] = x1
        ref_position[i, 2] = x2
        v_out[i, 0] = velocity[o, 0]
        v_out[i, 1] = velocity[o, 1]
        v_out[i, 2] = velocity[o, 2]
        w_out[i, 0] = omega[o, 0]
        w_out[i, 1] = omega[o, 1]
        w_out[i, 2] = omega[o, 2]
        grain_id[i] = old_id[o]
        new_cell[i] = cell_of[o]


@njit(cache=True)
def _rebuild(position, velocity, omega, x_out, v_out, w_out, grain_id, ref_position, bead_position, top_base_x,
             n_bottom, plate, gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear, lx, ly, z_lo, z_hi, cutoff,
             n_blocks):
    """Wrap grains and beads into the box, renumber the grains in cell order (into x_out,
    v_out, w_out), split them into n_blocks blocks, build new lists, carry the shear
    histories over. Also returns the top beads' wrapped base x (_move_top_beads)."""
    for i in range(position.shape[0]):
        position[i, 0] = _wrap(position[i, 0], lx)
        position[i, 1] = _wrap(position[i, 1], ly)
    plate[X_PLATE_AT_BUILD] = plate[X_PLATE]
    top_base = _wrapped_top_base(top_base_x, plate, lx)
    _move_top_beads(bead_position, top_base, n_bottom, plate)
    cell_start, order, cell_of = cell_bins(position, lx, ly, z_lo, z_hi, cutoff)
    bounds, chunks = balanced_blocks(gg_start, gb_start, order, n_blocks)
    new_cell = np.empty_like(cell_of)
    _renumber(order, position, velocity, omega, x_out, v_out, w_out, grain_id.copy(), grain_id, ref_position,
              cell_of, new_cell)
    ng_start, ng_j, ng_image, nb_start, nb_b, nb_image = build_cell_ordered(
        x_out, new_cell, cell_start, bead_position, lx, ly, z_lo, z_hi, cutoff, bounds, chunks)
    ng_shear = carry_history(gg_start, gg_j, gg_shear, ng_start, ng_j, order, True, chunks)
    nb_shear = carry_history(gb_start, gb_b, gb_shear, nb_start, nb_b, order, False, chunks)
    return bounds, ng_start, ng_j, ng_image, ng_shear, nb_start, nb_b, nb_image, nb_shear, top_base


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
def run_steps(n_steps, n_blocks, position, velocity, omega, force, torque, plate, bead_position, top_base_x,
              n_bottom, grain_id, ref_position, bounds, gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image,
              gb_shear, lx, ly, wall_lo, wall_hi, walls, radius, bead_radius, mass, inertia,
              plate_mass, bead_mass_top, applied_force, k_n, gamma_n, k_t, mu, dt, skin, cutoff,
              z_bot, z_top, reach_bot, reach_top):
    """Advance n_steps on n_blocks threads; return the (possibly rebuilt) blocks and lists
    and the number of rebuilds. Lists built for another number of blocks are rebuilt first.
    Positions, velocities and spins alternate between the state's arrays and a second set
    (forces.py); they end in the state's."""
    if n_steps == 0:
        return bounds, gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear, 0
    dtf = 0.5 * dt
    dtf_m = dtf / mass
    dtf_i = dtf / inertia
    rebuilds = 0
    x, v, w = position, velocity, omega
    swapped = False
    x_new = np.empty_like(position)
    v_new = np.empty_like(velocity)
    w_new = np.empty_like(omega)
    plate_part = np.zeros(n_blocks)
    block_d2 = np.zeros((n_blocks, 3))
    # first half-kick and drift of the first step
    _kick_drift(x, v, w, force, torque, dtf_m, dtf_i, dt)
    plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
    plate[X_PLATE] += dt * plate[V_PLATE]
    top_base = _wrapped_top_base(top_base_x, plate, lx)
    _move_top_beads(bead_position, top_base, n_bottom, plate)
    due = bounds.shape[0] != n_blocks + 1 or needs_rebuild(
        x, ref_position, plate[X_PLATE] - plate[X_PLATE_AT_BUILD], lx, ly, skin, cutoff,
        z_bot, z_top, reach_bot, reach_top)
    for step in range(n_steps):
        if due:
            bounds, gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear, top_base = _rebuild(
                x, v, w, x_new, v_new, w_new, grain_id, ref_position, bead_position, top_base_x, n_bottom, plate,
                gg_start, gg_j, gg_shear, gb_start, gb_b, gb_shear, lx, ly, wall_lo, wall_hi, cutoff, n_blocks)
            x, x_new = x_new, x
            v, v_new = v_new, v
            w, w_new = w_new, w
            swapped = not swapped
            rebuilds += 1
        last = step == n_steps - 1
        # the plate's position after this step, predicted with the last step's grain force:
        # the rebuild test inside step_forces needs it before this step's force is known
        v_guess = plate[V_PLATE] + 2.0 * dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
        dx_guess = plate[X_PLATE] + dt * v_guess - plate[X_PLATE_AT_BUILD]
        moves = CLOSE_STEP if last else NEXT_STEP
        # from the second step on, the forces are zero already: the last region's NEXT_STEP
        # pass left them so (a rebuild in between does not touch them)
        step_forces(x, v, w, x_new, v_new, w_new, force, torque, bounds,
                    gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear,
                    bead_position, n_bottom, plate[V_PLATE], radius, bead_radius, mass, bead_mass_top,
                    k_n, gamma_n, k_t, mu, dt, True, walls, wall_lo, wall_hi, moves, step > 0,
                    dtf_m, dtf_i, ref_position, dx_guess, lx, ly, z_bot, z_top, reach_bot, reach_top,
                    plate_part, block_d2)
        x, x_new = x_new, x
        v, v_new = v_new, v
        w, w_new = w_new, w
        swapped = not swapped
        plate[F_GRAINS_ON_PLATE] = plate_part.sum()
        # second half-kick of this step; unless last, first half-kick and drift of the next
        plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
        if not last:
            plate[V_PLATE] += dtf * (applied_force + plate[F_GRAINS_ON_PLATE]) / plate_mass
            plate[X_PLATE] += dt * plate[V_PLATE]
            _move_top_beads(bead_position, top_base, n_bottom, plate)
            dx_plate = plate[X_PLATE] - plate[X_PLATE_AT_BUILD]
            due = rebuild_due(block_d2[:, 0].max(), block_d2[:, 1].max(), block_d2[:, 2].max(),
                              abs(dx_plate - dx_guess), dx_plate, z_bot, z_top, cutoff, skin)
    if swapped:
        position[:, :] = x
        velocity[:, :] = v
        omega[:, :] = w
    return bounds, gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear, rebuilds


def _top_base_x(model: Model) -> np.ndarray:
    return np.ascontiguousarray(model.plates.top_base[:, 0])


def setup(model: Model, state: State) -> None:
    """Build the lists from scratch for the current Numba thread count (keeping any history
    they had) and compute forces without advancing s."""
    s = state
    s.bead_position = model.plates.bead_positions(s.plate[X_PLATE], model.lx)
    n_blocks = numba.get_num_threads()
    x, v, w = np.empty_like(s.position), np.empty_like(s.velocity), np.empty_like(s.omega)
    (s.list_blocks, s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image,
     s.gb_shear, _) = _rebuild(
        s.position, s.velocity, s.omega, x, v, w, s.grain_id, s.ref_position, s.bead_position, _top_base_x(model),
        model.plates.n_bottom, s.plate, s.gg_start, s.gg_j, s.gg_shear, s.gb_start, s.gb_b, s.gb_shear,
        model.lx, model.ly, model.wall_lo, model.wall_hi, model.cutoff, n_blocks)
    s.position, s.velocity, s.omega = x, v, w
    plate_part = np.zeros(n_blocks)
    step_forces(s.position, s.velocity, s.omega, s.position, s.velocity, s.omega, s.force, s.torque,
                s.list_blocks, s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image,
                s.gb_shear, s.bead_position, model.plates.n_bottom, s.plate[V_PLATE], model.radius,
                model.bead_radius, model.mass, model.bead_mass_top, model.k_n, model.gamma_n, model.k_t, model.mu,
                model.dt, False, model.walls, model.wall_lo, model.wall_hi, FORCES_ONLY, False, 0.0, 0.0,
                s.ref_position, 0.0, model.lx, model.ly, *model.rebuild_geometry(), plate_part,
                np.zeros((n_blocks, 3)))
    s.plate[F_GRAINS_ON_PLATE] = plate_part.sum()


def advance(model: Model, state: State, n_steps: int, n_blocks: int | None = None) -> None:
    """Run n_steps of velocity Verlet in place (state must have been through `setup`), the
    grains split into n_blocks thread blocks (default: the current Numba thread count; the
    blocks are shared out among the threads there are)."""
    s = state
    out = run_steps(
        n_steps, n_blocks or numba.get_num_threads(), s.position, s.velocity, s.omega, s.force, s.torque, s.plate,
        s.bead_position, _top_base_x(model), model.plates.n_bottom, s.grain_id, s.ref_position, s.list_blocks,
        s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear,
        model.lx, model.ly, model.wall_lo, model.wall_hi, model.walls, model.radius, model.bead_radius,
        model.mass, model.inertia, model.plate_mass, model.bead_mass_top, model.applied_force,
        model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, model.skin, model.cutoff,
        *model.rebuild_geometry())
    (s.list_blocks, s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear,
     rebuilds) = out
    s.n_rebuilds += rebuilds
    s.step += n_steps
