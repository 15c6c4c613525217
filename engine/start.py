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


def initial_state(p: Params) -> tuple[Model, State, StartInfo]:
    """Plates and grains for `p`, relaxed until the largest overlap is below p.overlap_tol, at rest."""
    rng = np.random.default_rng(p.seed)
    plates = make_plates(p, rng)
    model = Model.from_params(p, plates)
    position = random_positions(p, rng) if p.start == "disordered" else layered_positions(p, rng)
    beads = plates.bead_positions(0.0, p.lx)
    # Stage 1: flat walls keep grain centres above the highest bead centre of each plate
    # until no overlap is deep: a grain pushed from a random start into a hole below the
    # beads would be caged there by the backstop. Stage 2: the true backstops, so that
    # grains may settle into the plates' holes (docs/model.md), down to overlap_tol.
    z_lo, z_hi = grain_z_range(p)
    relax = lambda lo, hi, tol, n_iter: fire_relax(position, beads, p.lx, p.ly, lo, hi, True, model.radius,
                                                   model.bead_radius, p.skin, tol, n_iter)
    iterations, worst = relax(z_lo - model.radius, z_hi + model.radius, max(CAGE_SAFE_OVERLAP, p.overlap_tol),
                              min(p.relax_max_iter // 2, STAGE1_MAX_ITER))
    more, worst = relax(p.wall_lo, p.wall_hi, p.overlap_tol, p.relax_max_iter - iterations)
    iterations += more
    if worst < p.overlap_tol and OVERLAP_AIM < p.overlap_tol:
        more, worst = relax(p.wall_lo, p.wall_hi, OVERLAP_AIM, EXTRA_RELAX_ITER)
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
    return model, state, StartInfo(relax_iterations=int(iterations), relax_max_overlap=float(worst))
