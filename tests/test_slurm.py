"""The sweep through the SLURM profile on a real (one-node) cluster: the tiny config finishes
with the tables of a local run, and a run cancelled with scancel is submitted again, resumes
from its checkpoint and ends bit for bit as an uninterrupted run.

Needs a cluster: `bash tests/cluster/slurm-up.sh` brings one up (CI does, in .ci/run)."""
import shutil
import subprocess
import time

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from conftest import SNAKEMAKE, copy_workflow, run_cell_directly
from conftest import smk as _smk


def _cluster_is_up() -> str:
    """'' if a SLURM cluster answers with an idle node; else why not."""
    if shutil.which("sinfo") is None:
        return "no sinfo on PATH"
    r = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True, timeout=30)
    if r.returncode != 0:
        return f"sinfo failed: {r.stderr.strip()}"
    if not {"idle", "mix", "alloc"} & set(r.stdout.split()):
        return f"no usable node (sinfo: {r.stdout.strip()})"
    return ""


WHY_NOT = _cluster_is_up()
pytestmark = pytest.mark.skipif(bool(WHY_NOT), reason=f"no SLURM cluster is up ({WHY_NOT}); "
                                                      "bash tests/cluster/slurm-up.sh brings one up")
pytest.importorskip("snakemake_executor_plugin_slurm", reason="pip install -e '.[cluster]'")
PROFILE = ["--profile", "workflow/profiles/slurm"]


def test_the_tiny_sweep_through_slurm_equals_a_local_run(tmp_path_factory):
    on_slurm = copy_workflow(tmp_path_factory.mktemp("slurm"))
    local = copy_workflow(tmp_path_factory.mktemp("local"))
    r = _smk(on_slurm, *PROFILE, "--configfile", "config/tiny.yaml")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "submitted with SLURM jobid" in r.stderr + r.stdout
    # the local sweep only as far as the tables compared (the figures are local rules either way)
    r = _smk(local, "results/tables/viscosity.csv", "--cores", "2", "--configfile", "config/tiny.yaml")
    assert r.returncode == 0, r.stderr[-3000:]
    for table in ["viscosity.csv", "runs.csv"]:
        a = pd.read_csv(on_slurm / "results" / "tables" / table)
        b = pd.read_csv(local / "results" / "tables" / table)
        pd.testing.assert_frame_equal(a.drop(columns=["path"], errors="ignore"), b.drop(columns=["path"], errors="ignore"))


def _running_job(timeout=300) -> str:
    deadline = time.time() + timeout
    while time.time() < deadline:
        out = subprocess.run(["squeue", "-h", "-t", "RUNNING", "-o", "%i"], capture_output=True, text=True).stdout
        if out.split():
            return out.split()[0]
        time.sleep(0.5)
    raise AssertionError("no job started running")


def test_a_cancelled_run_is_resubmitted_and_resumes_bit_for_bit(tmp_path):
    workdir = copy_workflow(tmp_path)
    cfg = yaml.safe_load((workdir / "config" / "tiny.yaml").read_text())
    cfg["engine"].update(t_max=12.0, checkpoint_every=0.5)
    (workdir / "config" / "cancel.yaml").write_text(yaml.safe_dump(cfg))
    target = "results/runs/disordered/phi0.500_F500_seed1.nc"
    checkpoint = workdir / "results" / "checkpoints" / "disordered" / "phi0.500_F500_seed1.npz"
    proc = subprocess.Popen([*SNAKEMAKE, target, *PROFILE, "--configfile", "config/cancel.yaml"], cwd=workdir,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    job = _running_job()
    deadline = time.time() + 300
    while not checkpoint.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.2)
    assert checkpoint.exists() and not (workdir / target).exists(), "the run ended before it could be cancelled"
    subprocess.run(["scancel", job], check=True)
    out, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, out[-3000:]
    log = (workdir / "results" / "logs" / "simulate" / "disordered" / "phi0.500_F500_seed1.log").read_text()
    assert "resuming" in log                                  # the resubmitted job took up the checkpoint
    direct = tmp_path / "direct.nc"
    run_cell_directly(cfg, 0.5, 500, 1, direct)
    a, b = xr.load_dataset(workdir / target), xr.load_dataset(direct)
    for var in b.data_vars:
        np.testing.assert_array_equal(a[var].values, b[var].values, err_msg=var)
