"""What a run is made of: `Model` (constants and fixed geometry) and `State` (arrays that evolve).

Python objects end here: kernels receive their fields as arrays and scalars.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .geometry import Plates
from .params import BEAD_RADIUS, GRAIN_INERTIA, GRAIN_MASS, GRAIN_RADIUS, Params

# indices into State.plate
X_PLATE, V_PLATE, F_GRAINS_ON_PLATE, X_PLATE_AT_BUILD = range(4)


@dataclass
class Model:
    """Constants of one run (docs/model.md), in the units of params.py."""
    lx: float
    ly: float
    wall_lo: float          # backstop planes; with walls=False grains are free in z
    wall_hi: float
    walls: bool
    k_n: float
    gamma_n: float
    k_t: float
    mu: float
    dt: float
    skin: float
    plate_mass: float
    applied_force: float
    plates: Plates
    radius: float = GRAIN_RADIUS
    bead_radius: float = BEAD_RADIUS
    mass: float = GRAIN_MASS
    inertia: float = GRAIN_INERTIA

    @classmethod
    def from_params(cls, p: Params, plates: Plates, walls: bool = True) -> "Model":
        return cls(lx=p.lx, ly=p.ly, wall_lo=p.wall_lo, wall_hi=p.wall_hi, walls=walls,
                   k_n=p.k_n, gamma_n=p.gamma_n, k_t=p.k_t, mu=p.mu, dt=p.dt, skin=p.skin,
                   plate_mass=p.plate_mass, applied_force=p.force, plates=plates)

    @property
    def bead_mass_top(self) -> float:
        return self.plate_mass / max(1, self.plates.n_top)

    @property
    def cutoff(self) -> float:
        """List cutoff r_c + skin."""
        return self.radius + max(self.radius, self.bead_radius) + self.skin

    def rebuild_geometry(self) -> tuple[float, float, float, float]:
        """(z_bot, z_top, reach_bot, reach_top) of neighbours.needs_rebuild: the planes of the
        affine shear profile (mean bead heights, or the walls), and the heights within
        which a grain may reach a plate's beads."""
        pl = self.plates
        z_bot = float(pl.bottom[:, 2].mean()) if pl.n_bottom else self.wall_lo
        z_top = float(pl.top_base[:, 2].mean()) if pl.n_top else self.wall_hi
        reach_bot = float(pl.bottom[:, 2].max()) + self.cutoff if pl.n_bottom else -np.inf
        reach_top = float(pl.top_base[:, 2].min()) - self.cutoff if pl.n_top else np.inf
        return z_bot, z_top, reach_bot, reach_top


@dataclass
class State:
    """Everything that evolves, so that a checkpoint of it resumes bit for bit."""
    position: np.ndarray        # (N, 3) d; x and y wrapped into [0, l) at each list build
    velocity: np.ndarray        # (N, 3) d / t
    omega: np.ndarray           # (N, 3) 1 / t
    force: np.ndarray           # (N, 3) m d / t^2, at the current positions
    torque: np.ndarray          # (N, 3) m d^2 / t^2
    plate: np.ndarray           # (4,) X_PLATE, V_PLATE, F_GRAINS_ON_PLATE, X_PLATE_AT_BUILD
    bead_position: np.ndarray   # (n_bottom + n_top, 3) current bead positions
    ref_position: np.ndarray    # (N, 3) grain positions at the last list build
    grain_id: np.ndarray        # (N,) original number of the grain in each slot (slots are
                                # renumbered in cell order at list builds)
    list_blocks: np.ndarray     # (threads + 1,) the rows of each thread's block of the lists
    gg_start: np.ndarray        # grain-grain list (neighbours.py): rows, partners,
    gg_j: np.ndarray
    gg_image: np.ndarray        # periodic image shifts,
    gg_shear: np.ndarray        # and shear history s (d) per slot
    gb_start: np.ndarray        # grain-bead list, the same
    gb_b: np.ndarray
    gb_image: np.ndarray
    gb_shear: np.ndarray
    step: int = 0
    n_rebuilds: int = 0

    @property
    def n_grains(self) -> int:
        return self.position.shape[0]

    def by_grain(self, values: np.ndarray) -> np.ndarray:
        """Per-slot values rearranged by original grain number (for output)."""
        out = np.empty_like(values)
        out[self.grain_id] = values
        return out

    def wrapped_position(self, lx: float, ly: float) -> np.ndarray:
        """Grain positions by original grain number, x and y in [0, l) (between list builds
        they may stray a skin out of the box)."""
        p = self.by_grain(self.position)
        p[:, 0] %= lx
        p[:, 1] %= ly
        return p

    def to_arrays(self) -> dict:
        return {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_arrays(cls, d) -> "State":
        d = dict(d)
        if "list_blocks" not in d:      # a checkpoint from before thread blocks: its half lists are one block
            d["list_blocks"] = np.array([0, len(d["position"])], np.int64)
        kw = {f.name: np.array(d[f.name]) for f in dataclasses.fields(cls)}
        kw["step"] = int(kw["step"])
        kw["n_rebuilds"] = int(kw["n_rebuilds"])
        return cls(**kw)

    @classmethod
    def at_rest(cls, position: np.ndarray, model: Model) -> "State":
        """Grains at `position`, all velocities zero, plate at X = 0; lists not built yet."""
        n = len(position)
        z = np.zeros((n, 3))
        empty_i = np.zeros(n + 1, np.int64)
        return cls(position=np.ascontiguousarray(position, dtype=np.float64), velocity=z.copy(),
                   omega=z.copy(), force=z.copy(), torque=z.copy(), plate=np.zeros(4),
                   bead_position=model.plates.bead_positions(0.0, model.lx),
                   ref_position=np.array(position, dtype=np.float64),
                   grain_id=np.arange(n), list_blocks=np.array([0, n], np.int64),
                   gg_start=empty_i.copy(), gg_j=np.zeros(0, np.int64), gg_image=np.zeros((0, 2)),
                   gg_shear=np.zeros((0, 3)), gb_start=empty_i.copy(), gb_b=np.zeros(0, np.int64),
                   gb_image=np.zeros((0, 2)), gb_shear=np.zeros((0, 3)))
