"""A run's snapshots as extended XYZ, for OVITO and ASE: one frame per snapshot.

Each frame: the grains (species G, Z = 1) and both plates' beads (species B, Z = 2), radius
1/2 each (ASE, whose species must be chemical symbols, reads Z: grains as H, beads as He);
the box as `Lattice` (lx, ly, and the gap between the backstops in z) with pbc = "T T F"
and `Origin` (OVITO reads it; the box's lowest z is the bottom backstop, below z = 0); the
top plate's beads displaced by the plate's X at the snapshot's time; `Time` in the model's
time unit. The frame at the run's end also has velocities (`velo`): the grains' final
velocities, the top beads' at v_shear, the bottom beads' zero. Units: docs/model.md.
"""
from __future__ import annotations

import os

import numpy as np
import xarray as xr

GRAIN, BEAD = ("G", 1), ("B", 2)      # species and Z
RADIUS = 0.5


def _frame(fh, species, z, position, radius, header: dict, velocity=None) -> None:
    props = "species:S:1:Z:I:1:pos:R:3:radius:R:1" + (":velo:R:3" if velocity is not None else "")
    info = " ".join(f'{k}="{v}"' if isinstance(v, str) else f"{k}={v}" for k, v in header.items())
    fh.write(f"{len(species)}\n{info} Properties={props}\n")
    cols = [position, radius[:, None]] + ([velocity] if velocity is not None else [])
    values = np.hstack(cols)
    for s, number, row in zip(species, z, values):
        fh.write(f"{s} {number} " + " ".join(f"{x:.10g}" for x in row) + "\n")


def write_extxyz(run: xr.Dataset, out: str) -> int:
    """Write every snapshot of `run` to `out` (written whole, then renamed); return the frames."""
    a = run.attrs
    lx, ly = float(a["lx"]), float(a["ly"])
    z_lo, z_hi = float(a["wall_lo"]), float(a["wall_hi"])
    bottom = run.bottom_bead_position.values
    top0 = run.top_bead_position_initial.values
    times = run.snapshot_time.values
    x_plate = np.interp(times, run.time.values, run.x_plate.values)
    v_plate = float(run.v_shear.values[-1])
    t_end = float(a.get("t_end", run.time.values[-1]))
    n_g = run.sizes["grain"]
    n_b = len(bottom) + len(top0)
    species = [GRAIN[0]] * n_g + [BEAD[0]] * n_b
    z = [GRAIN[1]] * n_g + [BEAD[1]] * n_b
    radius = np.full(len(species), RADIUS)
    header = {"Lattice": f"{lx:g} 0 0 0 {ly:g} 0 0 0 {z_hi - z_lo:g}", "Origin": f"0 0 {z_lo:g}",
              "pbc": "T T F"}
    tmp = f"{out}.tmp{os.getpid()}"
    try:
        with open(tmp, "w") as fh:
            for k, t in enumerate(times):
                top = top0.copy()
                top[:, 0] = np.mod(top[:, 0] + x_plate[k], lx)
                position = np.concatenate([run.snapshot_position.values[k], bottom, top])
                velocity = None
                if abs(t - t_end) <= 0.5 * float(a["dt"]):       # the end state: velocities known
                    v_top = np.zeros_like(top0)
                    v_top[:, 0] = v_plate
                    velocity = np.concatenate([run.grain_velocity_final.values, np.zeros_like(bottom), v_top])
                _frame(fh, species, z, position, radius, {**header, "Time": float(t)}, velocity)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return len(times)
