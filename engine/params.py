"""Run parameters: every number of docs/model.md, with defaults and validation.

Units: grain diameter d = 1, grain mass m = 1, and the time unit in which
k_n = 2e5 etc. hold (docs/model.md). Every value marked [choice] there is a field.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from .readings import READINGS

_DEFAULT_PLATES = READINGS["default"]    # the plate fields' defaults are the default reading

GRAIN_RADIUS = 0.5      # d = 1
GRAIN_MASS = 1.0        # m = 1
GRAIN_INERTIA = 0.4 * GRAIN_MASS * GRAIN_RADIUS ** 2   # (2/5) m R^2 = 0.1
BEAD_RADIUS = 0.5       # plate beads have diameter 1
GRAIN_VOLUME = math.pi / 6.0
# dt must resolve a collision with at least this many steps
MIN_STEPS_PER_COLLISION = 10.0
PHI_MAX = 0.74          # close packing of spheres
STUDY_PLATE_AREA = 16.0 * 16.0   # the study's F values are forces on its 16 x 16 plate


def study_force(force, plate_area):
    """The force on the study's 16 x 16 plate at the shear stress that `force` puts on a plate
    of `plate_area` (the study's F); numbers or arrays."""
    return force / plate_area * STUDY_PLATE_AREA


def box_force(study_force, plate_area):
    """The force on a plate of `plate_area` at the shear stress of the study's F = `study_force`."""
    return study_force / STUDY_PLATE_AREA * plate_area


class ParameterError(ValueError):
    """A parameter is out of range or inconsistent; the message names it."""


@dataclass
class Params:
    """One run. Field metadata: unit and help text (the CLI and file attributes use them)."""
    phi: float = field(default=0.6, metadata={"unit": "1", "help": "packing fraction N (pi/6) / (lx ly lz)"})
    force: float = field(default=4e4, metadata={"unit": "m d / t^2", "help": "constant force F on the top plate, along x"})
    seed: int = field(default=1, metadata={"unit": "1", "help": "random seed of the initial state"})
    t_max: float = field(default=10.0, metadata={"unit": "t", "help": "simulated time of the sheared run"})
    lx: float = field(default=16.0, metadata={"unit": "d", "help": "box length along x (periodic, shear direction)"})
    ly: float = field(default=16.0, metadata={"unit": "d", "help": "box length along y (periodic)"})
    lz: float = field(default=8.0, metadata={"unit": "d", "help": "box height along z (plates)"})
    dt: float = field(default=1e-4, metadata={"unit": "t", "help": "time step"})
    k_n: float = field(default=2e5, metadata={"unit": "m / t^2", "help": "normal spring constant"})
    gamma_n: float = field(default=50.0, metadata={"unit": "1 / t", "help": "normal damping rate"})
    k_t: float = field(default=5.7e4, metadata={"unit": "m / t^2", "help": "tangential spring constant"})
    mu: float = field(default=0.1, metadata={"unit": "1", "help": "Coulomb friction coefficient"})
    plate_mass: float = field(default=_DEFAULT_PLATES["plate_mass"], metadata={"unit": "m", "help": "total mass M of the top plate [choice]"})
    plate_area_fraction: float = field(default=_DEFAULT_PLATES["plate_area_fraction"], metadata={"unit": "1", "help": "projected area fraction a_p of plate beads [choice]"})
    plate_height: float = field(default=_DEFAULT_PLATES["plate_height"], metadata={"unit": "d", "help": "h: bottom beads at z = h + eps, top at lz - h + eps [choice]"})
    plate_jitter: float = field(default=_DEFAULT_PLATES["plate_jitter"], metadata={"unit": "d", "help": "eps uniform in [-jitter, jitter] per bead"})
    reading: str = field(default="default", metadata={"unit": "", "help": "the named reading of the plates (engine/readings.py) the plate values start from; values given beside it win"})
    start: str = field(default="disordered", metadata={"unit": "", "help": "initial state: disordered or ordered"})
    start_temperature: float = field(default=0.0, metadata={"unit": "m d^2 / t^2", "help": "grains start with Maxwell velocities of this temperature (per component), total momentum zero (0: at rest); with F = 0, gamma_n = 0 and mu = 0: the unsheared confined liquid of docs/model.md"})
    overlap_tol: float = field(default=1e-2, metadata={"unit": "d", "help": "largest overlap allowed in the relaxed start"})
    overlap_limit: float = field(default=0.2, metadata={"unit": "d", "help": "end the run if the largest overlap exceeds this: the model's range (0: never)"})
    relax_max_iter: int = field(default=200000, metadata={"unit": "1", "help": "FIRE iterations allowed to relax the start"})
    skin: float = field(default=0.3, metadata={"unit": "d", "help": "Verlet-list skin"})
    sample_every: float = field(default=0.05, metadata={"unit": "t", "help": "interval between samples of the time series"})
    profile_every: float = field(default=1.0, metadata={"unit": "t", "help": "window over which z profiles are averaged"})
    profile_bins: int = field(default=40, metadata={"unit": "1", "help": "number of z bins of the profiles"})
    snapshot_times: tuple = field(default=(), metadata={"unit": "t", "help": "times at which grain positions are saved"})
    snapshot_every: float = field(default=0.0, metadata={"unit": "t", "help": "also save grain positions every this much simulated time (0: only at snapshot_times)"})
    checkpoint_every: float = field(default=0.0, metadata={"unit": "t", "help": "simulated time between checkpoints (0: none; the end state is kept in any case)"})
    arrest_time: float = field(default=0.0, metadata={"unit": "t", "help": "end the run once the plate and grains have been arrested this long (0: never; F > 0 only)"})
    arrest_velocity: float = field(default=0.05, metadata={"unit": "d / t", "help": "arrested: |v_shear| below this (the regime classifier's jam_velocity)"})
    arrest_kinetic_energy: float = field(default=1e-3, metadata={"unit": "m d^2 / t^2", "help": "arrested: grains' translational kinetic energy per grain below this"})
    threads: int = field(default=1, metadata={"unit": "1", "help": "Numba threads"})

    # ----- derived quantities -------------------------------------------------
    @property
    def n_grains(self) -> int:
        return int(round(self.phi * self.lx * self.ly * self.lz / GRAIN_VOLUME))

    @property
    def n_beads_per_plate(self) -> int:
        return int(round(self.plate_area_fraction * self.lx * self.ly / (math.pi / 4.0)))

    @property
    def plate_volume(self) -> float:
        """V_b: the volume of both plates' beads, spheres counted whole (docs/model.md's phi')."""
        return 2 * self.n_beads_per_plate * GRAIN_VOLUME

    @property
    def phi_prime(self) -> float:
        return self.n_grains * GRAIN_VOLUME / (self.lx * self.ly * self.lz - self.plate_volume)

    @property
    def wall_lo(self) -> float:
        return self.plate_height - 0.5

    @property
    def wall_hi(self) -> float:
        return self.lz - self.plate_height + 0.5

    @property
    def shear_stress(self) -> float:
        return self.force / (self.lx * self.ly)

    @property
    def study_force(self) -> float:
        """The force on the study's 16 x 16 plate at this shear stress (the study's F)."""
        return study_force(self.force, self.lx * self.ly)

    @property
    def collision_time(self) -> float:
        """Head-on grain-grain contact duration pi / omega, m_eff = m/2."""
        m_eff = GRAIN_MASS / 2.0
        return math.pi / math.sqrt(self.k_n / m_eff - self.gamma_n ** 2 / 4.0)

    def snapshot_schedule(self) -> list[float]:
        """Every snapshot time, in order: snapshot_times and the multiples of snapshot_every."""
        times = set(float(t) for t in self.snapshot_times)
        if self.snapshot_every > 0:
            k = 0
            while k * self.snapshot_every <= self.t_max + 0.5 * self.dt:
                times.add(round(k * self.snapshot_every, 12))
                k += 1
        return sorted(times)

    @property
    def n_steps(self) -> int:
        return int(round(self.t_max / self.dt))

    @property
    def steps_per_sample(self) -> int:
        return max(1, int(round(self.sample_every / self.dt)))

    # ----- validation ---------------------------------------------------------
    def validate(self) -> "Params":
        """Raise ParameterError naming the first bad parameter and its allowed range."""
        def need(ok, name, allowed):
            if not ok:
                raise ParameterError(f"{name} = {getattr(self, name)!r} is out of range: {allowed}")

        need(0.0 < self.phi < PHI_MAX, "phi", f"must lie in (0, {PHI_MAX})")
        need(self.force >= 0.0, "force", "must be >= 0")
        need(self.t_max > 0.0, "t_max", "must be > 0")
        need(self.dt > 0.0, "dt", "must be > 0")
        for name in ("k_n", "k_t", "plate_mass", "overlap_tol", "skin", "sample_every", "profile_every"):
            need(getattr(self, name) > 0.0, name, "must be > 0")
        need(self.gamma_n >= 0.0, "gamma_n", "must be >= 0")
        need(self.mu >= 0.0, "mu", "must be >= 0")
        need(0.0 <= self.plate_area_fraction <= 4.0, "plate_area_fraction", "must lie in [0, 4]")
        need(self.reading in READINGS, "reading", f"must be one of {', '.join(READINGS)}")
        need(0.0 <= self.plate_jitter <= 0.5, "plate_jitter", "must lie in [0, 0.5]")
        need(-2.0 <= self.plate_height <= 2.0, "plate_height", "must lie in [-2, 2]")
        need(self.start in ("disordered", "ordered"), "start", "must be 'disordered' or 'ordered'")
        need(self.start_temperature >= 0.0, "start_temperature", "must be >= 0")
        need(self.relax_max_iter >= 0, "relax_max_iter", "must be >= 0")
        need(self.profile_bins >= 1, "profile_bins", "must be >= 1")
        need(self.checkpoint_every >= 0.0, "checkpoint_every", "must be >= 0")
        need(self.arrest_time >= 0.0, "arrest_time", "must be >= 0")
        need(self.overlap_limit >= 0.0, "overlap_limit", "must be >= 0")
        for name in ("arrest_velocity", "arrest_kinetic_energy"):
            need(getattr(self, name) > 0.0, name, "must be > 0")
        need(self.threads >= 1, "threads", "must be >= 1")
        need(self.gamma_n ** 2 / 4.0 < self.k_n / (GRAIN_MASS / 2.0), "gamma_n",
             f"must be below 2 sqrt(k_n / m_eff) = {2 * math.sqrt(2 * self.k_n):.4g} (underdamped contacts)")
        t_c = self.collision_time
        need(self.dt <= t_c / MIN_STEPS_PER_COLLISION, "dt",
             f"must be <= t_c / {MIN_STEPS_PER_COLLISION:g} = {t_c / MIN_STEPS_PER_COLLISION:.4g}"
             f" (collision time t_c = {t_c:.4g} for k_n = {self.k_n:g}, gamma_n = {self.gamma_n:g})")
        cutoff = 2 * GRAIN_RADIUS + self.skin
        for name in ("lx", "ly"):
            need(getattr(self, name) >= 3 * cutoff, name,
                 f"must be >= 3 neighbour cells of size 2R + skin = {cutoff:g}, i.e. >= {3 * cutoff:g}")
        need(self.lz - 2 * self.plate_height >= 2.0, "lz", "must leave at least 2 d between the plates' bead planes")
        need(all(0.0 <= t <= self.t_max for t in self.snapshot_times), "snapshot_times",
             f"every time must lie in [0, t_max = {self.t_max:g}]")
        need(self.sample_every >= self.dt, "sample_every", f"must be >= dt = {self.dt:g}")
        need(self.snapshot_every == 0.0 or self.snapshot_every >= self.sample_every, "snapshot_every",
             f"must be 0 or >= sample_every = {self.sample_every:g} (snapshots are taken at samples)")
        # a run ends on a sample, so that extending it gives the samples of one longer run
        need(self.n_steps % self.steps_per_sample == 0, "t_max",
             f"must be a whole number of sampling intervals (sample_every = {self.steps_per_sample * self.dt:g})")
        need(self.n_grains >= 1, "phi", "gives no grain in this box")
        return self

    # ----- (de)serialisation ---------------------------------------------------
    def as_attrs(self) -> dict:
        """Flat dict for netCDF attributes (tuples become lists of float)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(map(float, v)) if isinstance(v, tuple) else v
        return out

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def from_reading(cls, reading: str, **values) -> "Params":
        """A run whose plate values start from the named reading; `values` win over it."""
        if reading not in READINGS:
            raise ParameterError(f"reading = {reading!r} is unknown: must be one of {', '.join(READINGS)}")
        return cls(**{**READINGS[reading], "reading": reading, **values})

    @classmethod
    def from_dict(cls, d: dict) -> "Params":
        unknown = sorted(set(d) - set(cls.field_names()))
        if unknown:
            raise ParameterError(f"unknown parameter(s): {', '.join(unknown)}; known: {', '.join(cls.field_names())}")
        d = dict(d)
        if "snapshot_times" in d:
            d["snapshot_times"] = tuple(float(t) for t in d["snapshot_times"])
        return cls(**d)
