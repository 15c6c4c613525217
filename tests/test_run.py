"""Whole runs through the command line: output file, determinism, checkpoint and resume."""
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from engine.cli import main

BOX = ["--lx", "4", "--ly", "4", "--lz", "4", "--phi", "0.5", "--sample-every", "0.01", "--profile-every", "0.05",
       "--quiet"]
TINY = [*BOX, "--force", "2e3"]


def _cli(tmp_path, name, *args):
    out = tmp_path / name
    assert main(["run", "--out", str(out), *args]) == 0
    return out


def _run(tmp_path, name, *extra):
    return xr.load_dataset(_cli(tmp_path, name, *TINY, *extra))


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
    assert ckpt.exists() and not (tmp_path / "ckpt" / "killed.npz.prev").exists()   # the end state alone
    for name in ["v_shear", "x_plate", "S_k", "psi6", "max_overlap", "profile_vx", "grain_position_final",
                 "grain_velocity_final", "grain_omega_final"]:
        np.testing.assert_array_equal(res[name].values, ref[name].values, err_msg=name)


DATA_ATTRS_THAT_MAY_DIFFER = {"wall_time_s", "steps_per_second", "grain_steps_per_second", "created"}


def assert_same_run(a, b):
    """Same variables, same values bit for bit, same attributes but the wall-clock ones."""
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    for name in a.coords:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    keys = (set(a.attrs) | set(b.attrs)) - DATA_ATTRS_THAT_MAY_DIFFER
    assert {k: str(a.attrs.get(k)) for k in keys} == {k: str(b.attrs.get(k)) for k in keys}


def test_raising_t_max_extends_the_run_bit_for_bit(tmp_path):
    """A run to t = 0.3, then the same command with t_max = 0.6 (and a snapshot added beyond
    the old end), equals one run to t = 0.6; the extension simulates only the new part."""
    extend = ["--checkpoint-every", "0.1", "--profile-every", "0.04"]
    short = _run(tmp_path, "ext.nc", "--t-max", "0.3", "--snapshot-times", "0", "0.3", *extend)
    assert short.attrs["n_steps"] == 3000 and short.attrs["t_end"] == pytest.approx(0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # the end state must be taken up, not set aside
        longer = _run(tmp_path, "ext.nc", "--t-max", "0.6", "--snapshot-times", "0", "0.3", "0.6", *extend)
    assert not list(tmp_path.glob("*.unusable*"))
    one = _run(tmp_path, "one.nc", "--t-max", "0.6", "--snapshot-times", "0", "0.3", "0.6", *extend)
    assert_same_run(longer, one)
    assert longer.sizes["time"] == 61 and longer.sizes["snapshot_time"] == 3
    np.testing.assert_array_equal(longer.v_shear.values[:31], short.v_shear.values)


def test_a_log_shows_progress_at_every_checkpoint(tmp_path, capsys):
    """Where stderr is no terminal (a Snakemake log), a run logs a progress line at each
    checkpoint, with where it stands and the time left; --quiet keeps it silent."""
    args = [a for a in TINY if a != "--quiet"]
    out = tmp_path / "log.nc"
    assert main(["run", "--out", str(out), *args, "--t-max", "0.4", "--checkpoint-every", "0.1"]) == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("t = ")]
    assert [ln.split(" of ")[0] for ln in lines] == ["t = 0.1", "t = 0.2", "t = 0.3"]
    assert all(" of 0.4 " in ln and "min left" in ln for ln in lines)
    _run(tmp_path, "quiet.nc", "--t-max", "0.4", "--checkpoint-every", "0.1")
    assert "t = " not in capsys.readouterr().err


def test_a_run_already_past_t_max_is_written_from_its_checkpoint(tmp_path):
    """Lowering t_max below what was run (a campaign's shorter stage after a longer one)
    undoes nothing: the file is the run as far as it went, the checkpoint stays as it was,
    and raising t_max again goes on from it."""
    _run(tmp_path, "low.nc", "--t-max", "0.2")
    ckpt = tmp_path / "low.nc.checkpoint.npz"
    saved = ckpt.read_bytes()
    with pytest.warns(UserWarning, match="beyond t_max = 0.1"):
        low = _run(tmp_path, "low.nc", "--t-max", "0.1")
    assert ckpt.read_bytes() == saved and not list(tmp_path.glob("*.unusable*"))
    assert main(["from-checkpoint", str(ckpt), "--out", str(tmp_path / "as_saved.nc")]) == 0
    assert_same_run(low, xr.load_dataset(tmp_path / "as_saved.nc"))
    ref = _run(tmp_path, "ref.nc", "--t-max", "0.2")
    assert low.attrs["t_end"] == pytest.approx(0.2) and low.attrs["stop_reason"] == "checkpoint"
    np.testing.assert_array_equal(low.v_shear.values, ref.v_shear.values)
    np.testing.assert_array_equal(low.grain_position_final.values, ref.grain_position_final.values)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        longer = _run(tmp_path, "low.nc", "--t-max", "0.3")
    assert_same_run(longer, _run(tmp_path, "one.nc", "--t-max", "0.3"))


def test_a_previous_checkpoint_past_t_max_is_written_from_where_the_checkpoint_is_unreadable(tmp_path):
    """The checkpoint damaged, the previous one beside it holding the run beyond t_max: the
    damaged one is set aside and the file is the run as the previous one holds it, which is kept."""
    ref = _run(tmp_path, "low.nc", "--t-max", "0.2")
    ckpt = tmp_path / "low.nc.checkpoint.npz"
    prev = tmp_path / "low.nc.checkpoint.npz.prev"
    prev.write_bytes(ckpt.read_bytes())
    ckpt.write_bytes(b"not a checkpoint")
    with pytest.warns(UserWarning) as caught:
        low = _run(tmp_path, "low.nc", "--t-max", "0.1")
    said = [str(w.message) for w in caught]
    assert any(m.startswith(f"checkpoint {ckpt} cannot be read") for m in said)
    assert any(m.startswith(f"checkpoint {prev} holds this run at t = 0.2, beyond t_max = 0.1") for m in said)
    assert (tmp_path / "low.nc.checkpoint.npz.unusable1").read_bytes() == b"not a checkpoint"
    assert prev.exists() and low.attrs["stop_reason"] == "checkpoint"
    np.testing.assert_array_equal(low.v_shear.values, ref.v_shear.values)
    np.testing.assert_array_equal(low.grain_position_final.values, ref.grain_position_final.values)


def test_stress_and_study_force_give_the_same_run_as_force(tmp_path):
    """In the 4 x 4 box F = 2000 is sigma = 125, and F = 32000 on the study's 16 x 16 plate."""
    base = [*BOX, "--t-max", "0.05"]
    by_force = xr.load_dataset(_cli(tmp_path, "f.nc", *base, "--force", "2000"))
    by_stress = xr.load_dataset(_cli(tmp_path, "s.nc", *base, "--stress", "125"))
    by_study = xr.load_dataset(_cli(tmp_path, "p.nc", *base, "--study-force", "32000"))
    for other in (by_stress, by_study):
        assert_same_run(by_force, other)
    assert by_force.attrs["force"] == 2000 and by_force.attrs["shear_stress"] == 125
    assert by_force.attrs["study_force"] == 32000
    r = subprocess.run([sys.executable, "-m", "engine", "run", "--out", str(tmp_path / "x.nc"), "--force", "1",
                        "--stress", "1"], capture_output=True, text=True)
    assert r.returncode == 2 and "--force" in r.stderr and "--stress" in r.stderr


ARREST = ["--lx", "5", "--ly", "5", "--lz", "5", "--phi", "0.68", "--force", "50", "--sample-every", "0.02",
          "--profile-every", "0.2", "--arrest-time", "1", "--quiet"]


def test_an_arrested_run_stops_early_and_says_why(tmp_path):
    """A dense pack under a small force: the plate moves, stops, and the run ends one
    arrest_time after it stopped, long before t_max. Extending it changes nothing."""
    out = tmp_path / "arrest.nc"
    assert main(["run", "--out", str(out), *ARREST, "--t-max", "6"]) == 0
    ds = xr.load_dataset(out)
    assert ds.attrs["stop_reason"] == "arrested"
    t_arrest, t_end = ds.attrs["t_arrest"], ds.attrs["t_end"]
    assert 0.2 < t_arrest < 4 and t_end == pytest.approx(t_arrest + 1.0, abs=0.021)
    assert ds.time.values[-1] == pytest.approx(t_end) and ds.v_shear.max() > 0.05
    quiet = ds.time >= t_arrest
    assert (np.abs(ds.v_shear[quiet]) < 0.05).all()
    assert (ds.translational_kinetic_energy[quiet] < 1e-3 * ds.attrs["n_grains"]).all()
    assert (ds.translational_kinetic_energy <= ds.kinetic_energy).all()
    csv = tmp_path / "summary.csv"
    assert main(["summarise", str(out), "--csv", str(csv)]) == 0
    row = pd.read_csv(csv).iloc[0]
    assert row.regime == "jammed" and row.t_transition == pytest.approx(t_arrest, abs=0.011)
    assert row.t_end == pytest.approx(t_end)
    assert row.plate_height == ds.attrs["plate_height"] and row.plate_area_fraction == ds.attrs["plate_area_fraction"]
    assert main(["run", "--out", str(out), *ARREST, "--t-max", "8"]) == 0
    longer = xr.load_dataset(out)
    assert longer.attrs["t_end"] == t_end
    np.testing.assert_array_equal(longer.v_shear.values, ds.v_shear.values)


def test_a_grain_spinning_in_place_does_not_keep_an_arrested_run_going():
    """The arrest test reads the grains' translational kinetic energy: a jammed pack with one
    grain spinning in a cage (rotational energy above the bar) is arrested; samples from
    before the translational part was recorded (NaN) are judged by the whole energy."""
    from engine.params import Params
    from engine.record import Record
    from engine.simulation import arrested_since
    p = Params(force=50.0, arrest_time=1.0, sample_every=0.5, arrest_kinetic_energy=1e-3)
    n, t = 100, np.arange(0.0, 5.01, 0.5)                     # 11 samples, the plate stops at t = 1
    moved = t < 1.0
    rec = Record()
    rec.series["time"] = list(t)
    rec.series["v_shear"] = list(np.where(moved, 2.0, 1e-3))
    rec.series["translational_kinetic_energy"] = list(np.where(moved, 5.0, 1e-5 * n))
    rec.series["kinetic_energy"] = list(np.where(moved, 6.0, 1e-2 * n))     # the spinning grain
    assert arrested_since(p, rec, n) == 1.0
    known = rec.series["translational_kinetic_energy"]
    unknown_until = lambda k: [float("nan")] * k + known[k:]
    rec.series["translational_kinetic_energy"] = unknown_until(9)
    assert arrested_since(p, rec, n) is None                  # known quiet from t = 4.5 only: not 1 t yet
    rec.series["translational_kinetic_energy"] = unknown_until(6)
    assert arrested_since(p, rec, n) == 3.0


def test_a_plate_that_never_moved_is_not_arrested(tmp_path):
    """Early stopping needs a plate that moved: at F = 0 nothing stops the run."""
    out = tmp_path / "still.nc"
    assert main(["run", "--out", str(out), *ARREST, "--force", "0", "--t-max", "1.5"]) == 0
    ds = xr.load_dataset(out)
    assert ds.attrs["stop_reason"] == "t_max" and ds.attrs["t_end"] == pytest.approx(1.5)


def test_a_force_beyond_the_models_range_ends_the_run_and_says_so(tmp_path):
    """F = 1e8 on a 4 x 4 plate: grains would pass through each other. The run stops at the
    first sample past overlap_limit, names the overlap, F and k_n, and its file says so; the
    merge reports the cell and uses none of it."""
    from engine.analysis.merge import merge_runs
    from engine.analysis.regimes import Thresholds
    out = tmp_path / "big.nc"
    args = ["run", "--out", str(out), *BOX, "--force", "1e8", "--t-max", "0.3"]
    r = subprocess.run([sys.executable, "-m", "engine", *args], capture_output=True, text=True)
    assert r.returncode == 4
    assert "largest overlap" in r.stderr and "F = 1e+08" in r.stderr and "k_n = 200000" in r.stderr
    ds = xr.load_dataset(out)
    assert ds.attrs["status"] == "overlap_exceeded" and ds.attrs["stop_reason"] == "overlap_limit"
    assert ds.attrs["t_end"] < 0.3 and float(ds.max_overlap[-1]) > 0.2 >= float(ds.max_overlap[-2])
    assert main([*args, "--record-failure"]) == 0                # in a sweep: the file tells
    _, runs, table = merge_runs([dict(start="disordered", phi="0.500", force="100000000", seed="1")], [str(out)],
                                Thresholds())
    assert runs.status[0] == "overlap_exceeded" and "largest overlap" in table.problems[0]
    assert table.regime[0] == "failed" and np.isnan(table.eta_mean[0])


BAD = [
    (["--phi", "0.8"], "phi"),
    (["--phi", "0"], "phi"),
    (["--force", "-1"], "force"),
    (["--dt", "1e-3"], "dt"),
    (["--lx", "3"], "lx"),
    (["--mu", "-0.1"], "mu"),
    (["--start", "crystal"], "start"),
    (["--t-max", "0"], "t_max"),
    (["--t-max", "1.03"], "t_max"),
    (["--arrest-time", "-1"], "arrest_time"),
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


def test_a_run_file_from_its_checkpoint_is_the_run_file_at_that_time(tmp_path):
    """`from-checkpoint` gives the run as it stands in its checkpoint (for a run that a sweep
    is extending, whose file Snakemake removed): the same series and end state as the run's
    own file at that time, the checkpoint untouched, so the run extends from it as before."""
    ck = tmp_path / "run.npz"
    own = xr.load_dataset(_cli(tmp_path, "own.nc", *TINY, "--t-max", "0.2", "--checkpoint", str(ck),
                               "--checkpoint-every", "0.1", "--snapshot-times", "0", "0.1"))
    before = ck.read_bytes()
    assert main(["from-checkpoint", str(ck), "--out", str(tmp_path / "peek.nc")]) == 0
    assert ck.read_bytes() == before
    peek = xr.load_dataset(tmp_path / "peek.nc")
    for name in ["v_shear", "psi6", "kz_peak", "profile_vx", "snapshot_position", "grain_position_final"]:
        np.testing.assert_array_equal(peek[name].values, own[name].values)
    assert peek.attrs["t_max"] == pytest.approx(0.2) and peek.attrs["stop_reason"] == "checkpoint"
    assert own.attrs["stop_reason"] == "t_max"
    assert main(["from-checkpoint", str(tmp_path / "own.nc"), "--out", str(tmp_path / "x.nc")]) == 2
    # summarise reads a checkpoint as the run where it stands
    for name, source in [("own.csv", tmp_path / "own.nc"), ("ck.csv", ck)]:
        assert main(["summarise", str(source), "--csv", str(tmp_path / name)]) == 0
    own_row, ck_row = (pd.read_csv(tmp_path / n).iloc[0] for n in ("own.csv", "ck.csv"))
    assert ck_row.t_end == own_row.t_end and ck_row.v_shear_mean == own_row.v_shear_mean


def test_draw_runs_reads_a_run_file_and_a_checkpoint_alike(tmp_path):
    """reports/reproduction/draw_runs.py (a screening's few long runs): a run file and the
    checkpoint of a run in progress each give one row of runs.csv, named by the file given,
    the checkpoint's as `summarise` reads it; Fig. 1 is drawn and no PDF is left."""
    from conftest import ROOT, report_tool
    done = _cli(tmp_path, "seed1.nc", *TINY, "--seed", "1", "--t-max", "0.2")
    ck = tmp_path / "seed2.npz"
    _cli(tmp_path, "seed2.nc", *TINY, "--seed", "2", "--t-max", "0.2", "--checkpoint", str(ck),
         "--checkpoint-every", "0.1")
    assert main(["summarise", str(ck), "--csv", str(tmp_path / "ck.csv")]) == 0
    out = tmp_path / "drawn"
    report_tool("draw_runs").main(str(ROOT / "config" / "reproduction.yaml"), str(out), [str(done), str(ck)])
    runs = pd.read_csv(out / "runs.csv").sort_values("seed")
    assert runs.path.tolist() == ["seed1.nc", "seed2.npz"] and runs.seed.tolist() == [1, 2]
    assert runs.t_end.tolist() == pytest.approx([0.2, 0.2])
    ck_row = pd.read_csv(tmp_path / "ck.csv").iloc[0]
    assert runs.iloc[1].v_shear_mean == pytest.approx(ck_row.v_shear_mean, nan_ok=True)
    assert (out / "fig1_vshear.png").exists() and (out / "fig1_order.png").exists()
    assert not list(out.glob("*.pdf"))
