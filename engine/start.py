"""Initial states: plates, grains placed (random or layered), relaxed to small overlaps."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import grain_z_range, layered_positions, make_plates, random_positions
from .integrate import setup
from .params import Params
from .relax import fire_relax
from .state import Model, State


# relaxation stage 1 ends when no overlap is deeper than this (d)
CAGE_SAFE_OVERLAP = 0.02
STAGE1_MAX_ITER = 10000
# after reaching overlap_tol, relax on towards this for at most this many more iterations (cheap below jamming)
OVERLAP_AIM = 1e-4
EXTRA_RELAX_ITER = 20000


class PackingError(RuntimeError):
    """The start could not be relaxed to the overlap tolerance."""


@dataclass
class StartInfo:
    relax_iterations: int
    relax_max_overlap: float
    # stage 1 left a deep overlap, so it went again from the same placement, relaxed first without the beads
    relaxed_without_beads_first: bool = False


def initial_state(p: Params) -> tuple[Model, State, StartInfo]:
    """Plates and grains for `p`, relaxed until the largest overlap is below p.overlap_tol, at rest."""
    rng = np.random.default_rng(p.seed)
    plates = make_plates(p, rng)
    model = Model.from_params(p, plates)
    placed = random_positions(p, rng) if p.start == "disordered" else layered_positions(p, rng)
    position = placed.copy()
    beads = plates.bead_positions(0.0, p.lx)
    # Stage 1: flat walls keep grain centres above the highest bead centre of each plate
    # until no overlap is deep: a grain pushed from a random start into a hole below the
    # beads would be caged there by the backstop. Stage 2: the true backstops, so that
    # grains may settle into the plates' holes (docs/model.md), down to overlap_tol.
    z_lo, z_hi = grain_z_range(p)
    relax = lambda pos, b, lo, hi, tol, n_iter: fire_relax(pos, b, p.lx, p.ly, lo, hi, True, model.radius,
                                                           model.bead_radius, p.skin, tol, n_iter)
    cage_safe = max(CAGE_SAFE_OVERLAP, p.overlap_tol)
    stage1 = lambda pos, b, n_iter: relax(pos, b, z_lo - model.radius, z_hi + model.radius, cage_safe, n_iter)
    stage1_iter = min(p.relax_max_iter // 2, STAGE1_MAX_ITER)
    iterations, worst = stage1(position, beads, stage1_iter)
    without_beads_first = worst >= cage_safe
    if without_beads_first:
        # Stage 1 stuck: the random start's deep overlaps pushed a grain below a bead's centre, and
        # that bead holds it against the wall (dense plates far in, e.g. a_p = 1.25 at h = -0.425,
        # phi = 0.608). Go again from the same placement, relaxed first without the beads, so that
        # nothing presses a grain down among them; then with the beads, every bead centre below every
        # grain's. (A start whose stage 1 passes is the same as before this fallback.)
        position = placed.copy()
        more, _ = stage1(position, beads[:0], stage1_iter)
        iterations += more
        more, worst = stage1(position, beads, stage1_iter)
        iterations += more
    more, worst = relax(position, beads, p.wall_lo, p.wall_hi, p.overlap_tol, max(0, p.relax_max_iter - iterations))
    iterations += more
    if worst < p.overlap_tol and OVERLAP_AIM < p.overlap_tol:
        more, worst = relax(position, beads, p.wall_lo, p.wall_hi, OVERLAP_AIM, EXTRA_RELAX_ITER)
        iterations += more
    if worst >= p.overlap_tol:
        raise PackingError(
            f"could not pack phi = {p.phi:g} ({p.n_grains} grains, {p.start} start, plate_height = "
            f"{p.plate_height:g}): after {iterations} FIRE iterations the largest overlap is {worst:.3g} d, "
            f"above overlap_tol = {p.overlap_tol:g} d. Lower phi, raise --overlap-tol, or raise --relax-max-iter.")
    state = State.at_rest(position, model)
    if p.start_temperature > 0.0:
        velocity = rng.normal(0.0, p.start_temperature ** 0.5, position.shape)
        state.velocity[:] = velocity - velocity.mean(axis=0)
    setup(model, state)
    return model, state, StartInfo(relax_iterations=int(iterations), relax_max_overlap=float(worst),
                                   relaxed_without_beads_first=bool(without_beads_first))
