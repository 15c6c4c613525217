"""What a run records as it goes: the sampled series, profiles and snapshots."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SERIES = {  # name: (unit, long name)
    "v_shear": ("d / t", "top plate velocity along x"),
    "x_plate": ("d", "top plate displacement along x (unwrapped)"),
    "plate_force_grains": ("m d / t^2", "x force of the grains on the top plate"),
    "S_k": ("1", "structure factor at k = (0, 0, 2 pi / d)"),
    "S_peak": ("1", "largest S(0, 0, k_z) over the k_z scan"),
    "kz_peak": ("1 / d", "k_z of S_peak"),
    "psi6": ("1", "mean |psi6| of grains over their in-layer neighbours"),
    "kinetic_energy": ("m d^2 / t^2", "grains' translational + rotational kinetic energy"),
    "translational_kinetic_energy": ("m d^2 / t^2", "grains' translational kinetic energy (the arrest test's)"),
    "max_overlap": ("d", "largest overlap of any contact (grain, bead or wall)"),
    "contact_number": ("1", "mean contacts per grain, (2 N_gg + N_gb + N_gw) / N"),
}


@dataclass
class Record:
    """Everything sampled so far; checkpointed with the state."""
    series: dict = field(default_factory=lambda: {k: [] for k in ["time", *SERIES]})
    profile_time: list = field(default_factory=list)
    profile_density: list = field(default_factory=list)
    profile_vx: list = field(default_factory=list)
    profile_count: np.ndarray | None = None
    profile_sum_vx: np.ndarray | None = None
    profile_samples: int = 0
    snapshot_time: list = field(default_factory=list)
    snapshot_position: list = field(default_factory=list)
    initial_position: np.ndarray | None = None
    wall_time: float = 0.0        # s of wall clock spent in the time loop, over all sessions
