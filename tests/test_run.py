"""Whole runs through the command line: output file, determinism, checkpoint and resume."""
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from engine.cli import main

TINY = ["--lx", "4", "--ly", "4", "--lz", "4", "--phi", "0.5", "--force", "2e3", "--sample-every", "0.01",
        "--profile-every", "0.05", "--quiet"]


def _run(tmp_path, name, *extra):
    out = tmp_path / name
    assert main(["run", "--out", str(out), *TINY, *extra]) == 0
    return xr.load_dataset(out)


def test_output_schema_has_units_everywhere(tmp_path):
    ds = _run(tmp_path, "a.nc", "--t-max", "0.1", "--snapshot-times", "0", "0.05")
    for name in ["v_shear", "x_plate", "S_k", "S_peak", "psi6", "kinetic_energy", "max_overlap",
                 "contact_number", "profile_vx", "profile_density", "snapshot_position", "grain_position_initial",
                 "bottom_bead_position", "top_bead_position_initial", "grain_position_final",
                 "grain_velocity_final", "grain_omega_final"]:
        assert "units" in ds[name].attrs, name
    assert ds.time.attrs["units"] == "t"
    assert ds.sizes["time"] == 11 and ds.time.values[-1] == pytest.approx(0.1)
    assert list(ds.snapshot_time.values) == [0.0, 0.05]
    for key in ["phi", "phi_prime", "force", "seed", "n_grains", "plate_mass", "dt", "lx", "ly", "lz", "k_n",
                "gamma_n", "k_t", "mu", "engine_version", "source_revision", "wall_time_s", "steps_per_second"]:
        assert key in ds.attrs, key
    assert ds.attrs["n_grains"] == ds.sizes["grain"] == round(0.5 * 64 / (np.pi / 6))
    assert ds.v_shear.values[-1] > 0          # the plate is pulled along +x
    # the profiles: plate-speed flow at the top, rest at the bottom
    vx = ds.profile_vx.values[-1]
    assert np.nanmax(vx) > 0


def test_same_seed_same_bits(tmp_path):
    a = _run(tmp_path, "a.nc", "--t-max", "0.05")
    b = _run(tmp_path, "b.nc", "--t-max", "0.05")
    c = _run(tmp_path, "c.nc", "--t-max", "0.05", "--seed", "2")
    for name in ["v_shear", "grain_position_final", "grain_omega_final"]:
        np.testing.assert_array_equal(a[name].values, b[name].values)
    assert not np.array_equal(a.grain_position_final.values, c.grain_position_final.values)


def test_kill_and_resume_equals_uninterrupted(tmp_path):
    args = [*TINY, "--t-max", "10", "--checkpoint-every", "0.5", "--sample-every", "0.05", "--profile-every", "1"]
    ref = _run(tmp_path, "ref.nc", *args[len(TINY):])
    out = tmp_path / "killed.nc"
    ckpt = tmp_path / "ckpt" / "killed.npz"
    cmd = [sys.executable, "-m", "engine", "run", "--out", str(out), "--checkpoint", str(ckpt), *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not ckpt.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ckpt.exists() and not out.exists()       # no partial output, a whole checkpoint
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    res = xr.load_dataset(out)
    assert not ckpt.exists()                          # cleaned up once the output is whole
    for name in ["v_shear", "x_plate", "S_k", "psi6", "max_overlap", "profile_vx", "grain_position_final",
                 "grain_velocity_final", "grain_omega_final"]:
        np.testing.assert_array_equal(res[name].values, ref[name].values, err_msg=name)


BAD = [
    (["--phi", "0.8"], "phi"),
    (["--phi", "0"], "phi"),
    (["--force", "-1"], "force"),
    (["--dt", "1e-3"], "dt"),
    (["--lx", "3"], "lx"),
    (["--mu", "-0.1"], "mu"),
    (["--start", "crystal"], "start"),
    (["--t-max", "0"], "t_max"),
    (["--snapshot-times", "5"], "snapshot_times"),
    (["--no-such-option", "1"], "unrecognized"),
]


@pytest.mark.parametrize("extra, word", BAD)
def test_bad_input_is_refused_before_any_work(tmp_path, extra, word):
    out = tmp_path / "bad.nc"
    base = ["--t-max", "1"] if "--t-max" not in extra else []
    r = subprocess.run([sys.executable, "-m", "engine", "run", "--out", str(out), *base, *extra],
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert word in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_two_threads_are_deterministic_and_agree_with_one(tmp_path):
    a = _run(tmp_path, "t2a.nc", "--t-max", "0.05", "--threads", "2")
    b = _run(tmp_path, "t2b.nc", "--t-max", "0.05", "--threads", "2")
    c = _run(tmp_path, "t1.nc", "--t-max", "0.05", "--threads", "1")
    np.testing.assert_array_equal(a.grain_position_final.values, b.grain_position_final.values)
    np.testing.assert_array_equal(a.v_shear.values, b.v_shear.values)
    # another thread count sums forces in another order: equal to round-off, not bit for bit
    np.testing.assert_allclose(a.grain_position_final.values, c.grain_position_final.values, rtol=0, atol=1e-9)


def test_unpackable_cell_is_recorded_for_the_sweep(tmp_path):
    out = tmp_path / "dense.nc"
    args = ["run", "--out", str(out), "--lx", "4", "--ly", "4", "--lz", "4", "--phi", "0.72",
            "--relax-max-iter", "500", "--t-max", "1", "--quiet"]
    assert main(args) == 3 and not out.exists()          # plain run: an error, nothing written
    assert main([*args, "--record-failure"]) == 0
    ds = xr.load_dataset(out)
    assert ds.attrs["status"] == "unpackable" and "phi = 0.72" in ds.attrs["message"]
    assert ds.attrs["phi"] == 0.72 and "v_shear" not in ds


def test_compile_then_fresh_processes_prepare_a_start():
    """`python -m engine compile` fills the cache, and fresh processes load from it the FIRE
    relaxation, which calls parallel list builds: twice, in this session, such a process
    crashed before Numba's thread pool was started on import (numba/numba#8578; whether it
    crashes depends on the process that wrote the cache, so this test may not catch it)."""
    assert main(["compile"]) == 0
    code = ("from engine.params import Params; from engine.start import initial_state; "
            "initial_state(Params(phi=0.5, lx=8, ly=8, lz=6).validate())")
    for _ in range(2):
        assert subprocess.run([sys.executable, "-c", code]).returncode == 0
