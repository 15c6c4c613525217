"""Small systems built directly from Model and State, without plates or walls unless asked."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from engine.geometry import no_plates
from engine.integrate import advance, setup
from engine.state import Model, State


def free_model(lx=10.0, ly=10.0, dt=1e-5, k_n=2e5, gamma_n=50.0, k_t=5.7e4, mu=0.1, skin=0.3,
               plates=None, walls=False, wall_lo=-1.0, wall_hi=9.0, plate_mass=300.0, force=0.0):
    return Model(lx=lx, ly=ly, wall_lo=wall_lo, wall_hi=wall_hi, walls=walls, k_n=k_n, gamma_n=gamma_n,
                 k_t=k_t, mu=mu, dt=dt, skin=skin, plate_mass=plate_mass, applied_force=force,
                 plates=plates if plates is not None else no_plates())


def make_state(model, position, velocity=None, omega=None):
    s = State.at_rest(np.array(position, dtype=float), model)
    if velocity is not None:
        s.velocity[:] = velocity
    if omega is not None:
        s.omega[:] = omega
    setup(model, s)
    return s


def report_tool(name):
    """A script of reports/reproduction (not a package) loaded as a module, to test its functions."""
    import importlib.util
    path = Path(__file__).parents[1] / "reports" / "reproduction" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def overlap(state, i=0, j=1, lx=10.0):
    d = state.position[i] - state.position[j]
    d[0] -= lx * np.round(d[0] / lx)
    return 1.0 - np.linalg.norm(d)


@pytest.fixture
def step_until_separated():
    """Advance one step at a time through a two-grain collision; return (contact_steps, state)."""
    def run(model, state, max_steps=100000):
        touching = 0
        started = False
        for _ in range(max_steps):
            advance(model, state, 1)
            if overlap(state, lx=model.lx) > 0:
                started = True
                touching += 1
            elif started:
                return touching, state
        raise AssertionError("collision did not end")
    return run


ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
WORKFLOW_FILES = ["Snakefile", "workflow", "config", "profiles"]


def copy_workflow(dest: Path) -> Path:
    """A copy of the workflow (not of results/) and of tests/config/tiny.yaml, in dest."""
    for item in WORKFLOW_FILES:
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)
    shutil.copy(ROOT / "tests" / "config" / "tiny.yaml", dest / "config" / "tiny.yaml")
    return dest


@pytest.fixture
def workdir(tmp_path):
    """A copy of the workflow, so tests never touch the user's results."""
    return copy_workflow(tmp_path)


def smk(workdir, *args, timeout=900):
    """Snakemake in `workdir`, output captured."""
    return subprocess.run([*SNAKEMAKE, *args], cwd=workdir, capture_output=True, text=True, timeout=timeout)


def run_cell_directly(cfg: dict, phi, force, seed, out) -> None:
    """`python -m engine run` of one cell with the options the sweep gives it (the config's
    engine section and its arrest settings), to compare with the sweep's file."""
    r = cfg["regimes"]
    settings = {**cfg["engine"], "arrest_time": r["arrest_time"], "arrest_velocity": r["jam_velocity"],
                "arrest_kinetic_energy": r["arrest_kinetic_energy"]}
    opts = []
    for key, value in settings.items():
        opts += ["--" + key.replace("_", "-"), *map(str, value if isinstance(value, list) else [value])]
    subprocess.run([sys.executable, "-m", "engine", "run", "--phi", str(phi), "--force", str(force), "--seed", str(seed),
                    *opts, "--quiet", "--out", str(out)], check=True)
