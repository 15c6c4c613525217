"""The same system in LAMMPS (`pip install lammps mpich`, GRANULAR package): a peer for
cross-checks of forces and flow, and the bar for speed. Optional: nothing else imports it.

Mapping (docs/model.md): pair gran/hooke/history k_n k_t gamma_n 0 mu 0; grains type 1 with
fix nve/sphere; bottom beads type 2, frozen (m_eff = m); top beads type 3, mass M / n_top,
moved as one rigid set by fix aveforce (every bead gets the mean x force plus F / n_top)
with y and z held; bead-bead pairs excluded; flat frictionless backstops by fix wall/gran.
"""
from __future__ import annotations

import glob
import os
import sys
import tempfile

import numpy as np

from .state import V_PLATE, Model, State


def _preload_mpi() -> None:
    """liblammps needs libmpi from the mpich wheel; make the dynamic loader find it."""
    import ctypes
    for d in {os.path.join(sys.prefix, "lib"), os.path.join(sys.base_prefix, "lib")}:
        for lib in sorted(glob.glob(os.path.join(d, "libmpi.so.12*"))):
            ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)
            return


def available() -> tuple[bool, str]:
    try:
        _preload_mpi()
        from lammps import lammps
        lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        ok = lmp.has_package("GRANULAR")
        lmp.close()
        return ok, "" if ok else "LAMMPS lacks the GRANULAR package"
    except Exception as e:      # not installed, or libmpi not found
        return False, f"LAMMPS not usable here ({type(e).__name__}: {e}); pip install lammps mpich"


def _write_data(path: str, model: Model, state: State) -> tuple[int, int, int]:
    n = state.n_grains
    nb, nt = model.plates.n_bottom, model.plates.n_top
    vol = np.pi / 6.0
    r = lambda v: repr(float(v))    # full precision, plain float text
    beads = state.bead_position
    z_lo, z_hi = model.wall_lo - 2.0, model.wall_hi + 2.0
    with open(path, "w") as fh:
        fh.write("granular shear cross-check\n\n")
        fh.write(f"{n + nb + nt} atoms\n3 atom types\n\n")
        fh.write(f"0 {r(model.lx)} xlo xhi\n0 {r(model.ly)} ylo yhi\n{r(z_lo)} {r(z_hi)} zlo zhi\n\nAtoms # sphere\n\n")
        for i in range(n):
            x = state.position[i]
            fh.write(f"{i + 1} 1 {r(2 * model.radius)} {r(model.mass / vol)} {r(x[0])} {r(x[1])} {r(x[2])}\n")
        for b in range(nb):
            x = beads[b]
            fh.write(f"{n + b + 1} 2 {r(2 * model.bead_radius)} {r(1.0 / vol)} {r(x[0])} {r(x[1])} {r(x[2])}\n")
        for b in range(nt):
            x = beads[nb + b]
            fh.write(f"{n + nb + b + 1} 3 {r(2 * model.bead_radius)} {r(model.bead_mass_top / vol)} "
                     f"{r(x[0])} {r(x[1])} {r(x[2])}\n")
        fh.write("\nVelocities\n\n")
        for i in range(n):
            v, w = state.velocity[i], state.omega[i]
            fh.write(f"{i + 1} {r(v[0])} {r(v[1])} {r(v[2])} {r(w[0])} {r(w[1])} {r(w[2])}\n")
        for b in range(nb):
            fh.write(f"{n + b + 1} 0 0 0 0 0 0\n")
        for b in range(nt):
            fh.write(f"{n + nb + b + 1} {r(state.plate[V_PLATE])} 0 0 0 0 0\n")
    return n, nb, nt


class LammpsRun:
    """A LAMMPS instance holding `state` of `model`; `threads` > 1 uses the OPENMP package."""

    def __init__(self, model: Model, state: State, threads: int = 1, skin: float | None = None):
        _preload_mpi()
        from lammps import lammps
        args = ["-log", "none", "-screen", "none", "-nocite"]
        if threads > 1:
            args += ["-sf", "omp", "-pk", "omp", str(threads)]
        os.environ["OMP_NUM_THREADS"] = str(threads)
        self.lmp = lammps(cmdargs=args)
        self.n, nb, nt = state.n_grains, model.plates.n_bottom, model.plates.n_top
        self._dir = tempfile.TemporaryDirectory()
        data = os.path.join(self._dir.name, "start.data")
        _write_data(data, model, state)
        skin = model.skin if skin is None else skin
        cmds = f"""
        units lj
        atom_style sphere
        atom_modify map array
        dimension 3
        boundary p p f
        comm_modify vel yes
        read_data {data}
        group grains type 1
        group bottom type 2
        group top type 3
        neighbor {skin} bin
        neigh_modify delay 0 every 1 check yes exclude type 2 2 exclude type 3 3 exclude type 2 3
        pair_style gran/hooke/history {model.k_n!r} {model.k_t!r} {model.gamma_n!r} 0.0 {model.mu!r} 0
        pair_coeff * *
        timestep {model.dt!r}
        fix grains_nve grains nve/sphere
        fix bottom_frozen bottom freeze
        fix top_nve top nve
        fix top_drive top aveforce {model.applied_force / max(nt, 1)!r} NULL NULL
        fix top_hold top setforce NULL 0.0 0.0
        """
        if model.walls:
            cmds += (f"fix backstops grains wall/gran hooke/history {model.k_n!r} NULL {model.gamma_n!r} NULL 0.0 0 "
                     f"zplane {model.wall_lo!r} {model.wall_hi!r}\n")
        self.lmp.commands_string(cmds)
        self.top_first = self.n + nb          # 0-based index of the first top bead by id order

    def _by_id(self, name: str) -> np.ndarray:
        nlocal = self.lmp.extract_global("nlocal")
        ids = np.array(self.lmp.numpy.extract_atom("id"))[:nlocal]
        arr = np.array(self.lmp.numpy.extract_atom(name))[:nlocal]
        order = np.argsort(ids)
        return arr[order]

    def grain_forces(self) -> np.ndarray:
        """Forces on the grains now, in our grain order."""
        return self._by_id("f")[: self.n].copy()

    def setup_forces(self) -> np.ndarray:
        """Forces on the grains at the starting positions (`run 0`: no shear-history update)."""
        self.lmp.command("run 0 post no")
        return self.grain_forces()

    def run(self, steps: int) -> None:
        self.lmp.command(f"run {steps} pre no post no")

    def first_run(self, steps: int) -> None:
        self.lmp.command(f"run {steps} post no")

    def plate_velocity(self) -> float:
        return float(self._by_id("v")[self.top_first, 0])

    def close(self) -> None:
        self.lmp.close()
        self._dir.cleanup()
