"""Velocity Verlet for grains (LAMMPS `fix nve/sphere`) and the top plate (x only).

One step: half-kick v, w, V with the old forces; drift x, X; rebuild the
lists if the skin is used up; forces at the half-step velocities (shear
history advanced inside); half-kick again. The plate obeys
M dV/dt = F + (x force of the grains on its beads); its y and z are fixed.

Grains are renumbered in cell order (z slowest) at each list build: neighbours
sit close in memory, and a block of numbers is a slab in z. `State.grain_id`
keeps each grain's original number for the output.

Threads: the force pass gives each thread one block of rows (a slab, balanced
by pair count); a pair sits in the row of its lower-numbered grain, so its
partner is in the same block or a later one. A thread adds forces directly to
the grains of its own block, and into a buffer for partners in later blocks
(only the pairs across a slab boundary); then each thread adds the earlier
threads' buffers to its own grains, in thread order. Shear histories belong
to their row, so nothing races, and a given thread count gives the same bits.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from .contacts import grain_bead_forces, grain_grain_forces, wall_force
from .neighbours import (build_lists_with_images, carry_history, cell_order, displacement_measures,
                         needs_rebuild, rebuild_due)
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
def _row_blocks(gg_start, gb_start, n_blocks):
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
def _pair_forces(position, velocity, omega, force, torque, force_buf, torque_buf, plate_part, bounds,
                 gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear,
                 bead_position, n_bottom, plate, radius, bead_radius, mass, bead_mass_top, k_n, gamma_n, k_t, mu,
                 dt, update):
    """Contact forces of every pair: thread t adds to the grains of its block directly and
    to force_buf[t] for partners in later blocks (see _finish_and_move). Sets the grains'
    x force on the top plate."""
    n_blocks = bounds.shape[0] - 1
    v_plate = plate[V_PLATE]
    for t in prange(n_blocks):
        for i in range(bounds[t], bounds[t + 1]):
            for a in range(3):
                force[i, a] = 0.0
                torque[i, a] = 0.0
        grain_grain_forces(bounds[t], bounds[t + 1], position, velocity, omega, force, torque,
                           force_buf[t], torque_buf[t], gg_start, gg_j, gg_image, gg_shear,
                           radius, mass, k_n, gamma_n, k_t, mu, dt, update)
        plate_part[t] = grain_bead_forces(
            bounds[t], bounds[t + 1], position, velocity, omega, force, torque, gb_start, gb_b, gb_image,
            gb_shear, bead_position, n_bottom, v_plate, bead_mass_top, radius, bead_radius, mass, k_n, gamma_n,
            k_t, mu, dt, update)
    plate_fx = 0.0
    for t in range(n_blocks):
        plate_fx += plate_part[t]
    plate[F_GRAINS_ON_PLATE] = plate_fx


@njit(cache=True)
def _finish_block(first, last, t, position, velocity, omega, force, torque, force_buf, torque_buf,
                  walls, wall_lo, wall_hi, radius, mass, k_n, gamma_n, kicks, dtf_m, dtf_i, dt,
                  ref_position, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top):
    """_finish_and_move for the grains first..last-1 of block t; returns the block's
    (largest |dr - u|^2, whether a grain moved too far from a plate), zeros unless kicks = 2."""
    for i in range(first, last):
        for u in range(t):
            for a in range(3):
                force[i, a] += force_buf[u, i, a]
                torque[i, a] += torque_buf[u, i, a]
                force_buf[u, i, a] = 0.0
                torque_buf[u, i, a] = 0.0
    if walls:
        for i in range(first, last):
            force[i, 2] += wall_force(position[i, 2], velocity[i, 2], wall_lo, wall_hi, radius, mass, k_n, gamma_n)
    d_max2 = 0.0
    far = False
    if kicks == 1:              # the closing half-kick of a chunk's last step
        for i in range(first, last):
            for a in range(3):
                velocity[i, a] += dtf_m * force[i, a]
                omega[i, a] += dtf_i * torque[i, a]
    elif kicks == 2:            # this step's closing half-kick, the next one's opening, drift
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
    return d_max2, far


@njit(cache=True, parallel=True)
def _finish_and_move(position, velocity, omega, force, torque, force_buf, torque_buf, bounds,
                     walls, wall_lo, wall_hi, radius, mass, k_n, gamma_n, kicks, dtf_m, dtf_i, dt,
                     ref_position, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top, block_d2, block_far):
    """Each thread, for the grains of its block: adds the earlier blocks' buffered forces
    (emptying the buffers) and the backstops' force; then, with kicks = 1, this step's
    closing half-kick, or, with kicks = 2, that and the next step's opening half-kick, the
    drift and the displacement measures of the rebuild test (per-block maxima in block_d2,
    block_far). One parallel region for all of it: on few cores, each region's start costs."""
    for t in prange(bounds.shape[0] - 1):
        block_d2[t], block_far[t] = _finish_block(
            bounds[t], bounds[t + 1], t, position, velocity, omega, force, torque, force_buf, torque_buf,
            walls, wall_lo, wall_hi, radius, mass, k_n, gamma_n, kicks, dtf_m, dtf_i, dt,
            ref_position, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top)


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
def run_steps(n_steps, position, velocity, omega, force, torque, force_buf, torque_buf, plate_part,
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
    bounds = _row_blocks(gg_start, gb_start, n_blocks)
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
            bounds = _row_blocks(gg_start, gb_start, n_blocks)
            rebuilds += 1
        _pair_forces(position, velocity, omega, force, torque, force_buf, torque_buf, plate_part, bounds,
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
        _finish_and_move(position, velocity, omega, force, torque, force_buf, torque_buf, bounds,
                         walls, wall_lo, wall_hi, radius, mass, k_n, gamma_n, kicks, dtf_m, dtf_i, dt,
                         ref_position, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top,
                         block_d2, block_far)
        if not last:
            _place_top_beads(bead_position, top_base_x, n_bottom, plate, lx)
            due = rebuild_due(block_d2.max(), block_far.any(), dx_plate, z_bot, z_top, cutoff, skin)
    return gg_start, gg_j, gg_image, gg_shear, gb_start, gb_b, gb_image, gb_shear, rebuilds


def _buffers(n_grains: int):
    """Per-thread force and torque buffers for the current Numba thread count."""
    t = numba.get_num_threads()
    return np.zeros((t, n_grains, 3)), np.zeros((t, n_grains, 3)), np.zeros(t)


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
    force_buf, torque_buf, plate_part = _buffers(s.n_grains)
    bounds = _row_blocks(s.gg_start, s.gb_start, force_buf.shape[0])
    _pair_forces(s.position, s.velocity, s.omega, s.force, s.torque, force_buf, torque_buf, plate_part, bounds,
                 s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear,
                 s.bead_position, model.plates.n_bottom, s.plate, model.radius, model.bead_radius, model.mass,
                 model.bead_mass_top, model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, False)
    n_blocks = force_buf.shape[0]
    _finish_and_move(s.position, s.velocity, s.omega, s.force, s.torque, force_buf, torque_buf, bounds,
                     model.walls, model.wall_lo, model.wall_hi, model.radius, model.mass, model.k_n, model.gamma_n,
                     0, 0.0, 0.0, 0.0, s.ref_position, 0.0, model.lx, model.ly, model.skin,
                     *model.rebuild_geometry(), np.zeros(n_blocks), np.zeros(n_blocks, np.bool_))


def advance(model: Model, state: State, n_steps: int) -> None:
    """Run n_steps of velocity Verlet in place (state must have been through `setup`)."""
    s = state
    out = run_steps(
        n_steps, s.position, s.velocity, s.omega, s.force, s.torque, *_buffers(s.n_grains), s.plate, s.bead_position,
        _top_base_x(model), model.plates.n_bottom, s.grain_id,
        s.ref_position, s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear,
        model.lx, model.ly, model.wall_lo, model.wall_hi, model.walls, model.radius, model.bead_radius,
        model.mass, model.inertia, model.plate_mass, model.bead_mass_top, model.applied_force,
        model.k_n, model.gamma_n, model.k_t, model.mu, model.dt, model.skin, model.cutoff,
        *model.rebuild_geometry())
    (s.gg_start, s.gg_j, s.gg_image, s.gg_shear, s.gb_start, s.gb_b, s.gb_image, s.gb_shear, rebuilds) = out
    s.n_rebuilds += rebuilds
    s.step += n_steps
