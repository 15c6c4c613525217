"""Checkpoints cannot trap a run: a damaged one, or one of other parameters, is set aside with
a warning, and the run resumes from the previous checkpoint or starts afresh, ending with the
data of an uninterrupted run. Nor can they be lost: one of this run that took other snapshots
stops it with the snapshot times that take it on."""
import shutil
import warnings

import numpy as np
import pytest
import xarray as xr

from conftest import report_tool
from engine.cli import main, params_from_args, parse_args
from engine.output import CheckpointScheduleError, CheckpointWarning, previous_checkpoint
from engine.simulation import run

BOX = ["--lx", "4", "--ly", "4", "--lz", "4", "--phi", "0.5", "--sample-every", "0.01", "--profile-every", "0.05",
       "--checkpoint-every", "0.1", "--quiet"]


def _run(out, t_max, force="2e3"):
    assert main(["run", "--out", str(out), *BOX, "--force", force, "--t-max", str(t_max)]) == 0
    return xr.load_dataset(out)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("ref") / "ref.nc", 0.3)


def _assert_same_data(a, b):
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def _checkpoints(tmp_path):
    """A run's checkpoint at t = 0.2, with the one at t = 0.1 kept as the previous one."""
    out = tmp_path / "run.nc"
    ckpt = tmp_path / "run.nc.checkpoint.npz"
    _run(out, 0.1)
    shutil.copy(ckpt, tmp_path / "at_0.1.npz")
    _run(out, 0.2)
    shutil.copy(tmp_path / "at_0.1.npz", previous_checkpoint(str(ckpt)))
    return out, ckpt


DAMAGE = {
    "truncated": lambda path: path.write_bytes(path.read_bytes()[: path.stat().st_size // 2]),
    "zero-length": lambda path: path.write_bytes(b""),
    "garbage": lambda path: path.write_bytes(np.random.default_rng(0).bytes(5000)),
}


@pytest.mark.parametrize("damage", DAMAGE)
@pytest.mark.parametrize("with_previous", [True, False], ids=["resume from previous", "start afresh"])
def test_a_damaged_checkpoint_is_set_aside(tmp_path, reference, damage, with_previous):
    out, ckpt = _checkpoints(tmp_path)
    if not with_previous:
        (tmp_path / "run.nc.checkpoint.npz.prev").unlink()
    DAMAGE[damage](ckpt)
    with pytest.warns(CheckpointWarning, match="cannot be read") as caught:
        res = _run(out, 0.3)
    assert str(ckpt) in str(caught[0].message)
    _assert_same_data(res, reference)
    assert (tmp_path / "run.nc.checkpoint.npz.unusable1").exists()      # kept, under another name
    assert ckpt.exists() and not (tmp_path / "run.nc.checkpoint.npz.prev").exists()


def test_a_damaged_previous_checkpoint_too_means_a_fresh_start(tmp_path, reference):
    out, ckpt = _checkpoints(tmp_path)
    DAMAGE["truncated"](ckpt)
    DAMAGE["zero-length"](tmp_path / "run.nc.checkpoint.npz.prev")
    with pytest.warns(CheckpointWarning) as caught:
        res = _run(out, 0.3)
    assert [str(w.message).split(";")[0].split(" cannot")[0] for w in caught if issubclass(w.category, CheckpointWarning)] == \
        [f"checkpoint {ckpt}", f"checkpoint {ckpt}.prev"]
    _assert_same_data(res, reference)


def test_a_checkpoint_of_other_parameters_is_set_aside_naming_them(tmp_path, reference):
    out = tmp_path / "run.nc"
    _run(out, 0.2, force="1000")
    with pytest.warns(CheckpointWarning, match=r"other parameters \(force = 1000.0 there, 2000.0 here\)"):
        res = _run(out, 0.3)
    _assert_same_data(res, reference)


def test_a_checkpoint_of_this_run_with_other_snapshots_stops_it_naming_the_times_that_take_it_on(tmp_path, reference):
    """A campaign stage that leaves out a snapshot a run already took: its checkpoint is
    neither extended nor set aside (that would run it again from t = 0), and nothing is written."""
    out = tmp_path / "run.nc"
    ckpt = tmp_path / "run.nc.checkpoint.npz"
    assert main(["run", "--out", str(out), *BOX, "--force", "2e3", "--t-max", "0.2", "--snapshot-times", "0", "0.1"]) == 0
    out.unlink()
    before = ckpt.read_bytes()
    with pytest.raises(CheckpointScheduleError, match=r"snapshots at t = \[0, 0.1\], where snapshot_times asks for "
                                                      r"\[0\] up to then: give snapshot_times = \[0, 0.1, 0.3\]"):
        run(params_from_args(parse_args(["run", "--out", str(out), *BOX, "--force", "2e3", "--t-max", "0.3",
                                         "--snapshot-times", "0", "0.3"])), str(out))
    assert ckpt.read_bytes() == before and not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc.checkpoint.npz"]      # nothing set aside
    # the times it names take it on, as one run with them would have gone
    assert main(["run", "--out", str(out), *BOX, "--force", "2e3", "--t-max", "0.3", "--snapshot-times", "0", "0.1", "0.3"]) == 0
    one = tmp_path / "one.nc"
    assert main(["run", "--out", str(one), *BOX, "--force", "2e3", "--t-max", "0.3", "--snapshot-times", "0", "0.1", "0.3"]) == 0
    _assert_same_data(xr.load_dataset(out), xr.load_dataset(one))


def test_a_kill_between_checkpoint_files_resumes_from_the_previous(tmp_path, reference):
    """Killed after the current checkpoint was moved aside but before the new one took its
    place: only the previous one is there, and the run resumes from it."""
    out, ckpt = _checkpoints(tmp_path)
    ckpt.unlink()
    res = _run(out, 0.3)
    _assert_same_data(res, reference)


def test_a_checkpoint_from_before_a_parameter_was_added_resumes_with_its_default(tmp_path, reference):
    """Runs of a long campaign outlive engine versions: a checkpoint that lacks a parameter added
    since (here start_temperature, added 2026-12-15) is read as having its default."""
    import json
    out, ckpt = tmp_path / "run.nc", tmp_path / "run.nc.checkpoint.npz"
    _run(out, 0.2)
    with np.load(ckpt) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    del meta["params"]["start_temperature"]
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez(ckpt, **arrays)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CheckpointWarning)
        res = _run(out, 0.3)
    _assert_same_data(res, reference)


def test_a_checkpoint_from_before_a_series_was_added_resumes_with_it_unknown_until_then(tmp_path, reference):
    """A checkpoint without a series added since (translational_kinetic_energy, added
    2026-12-16) resumes: that series is NaN up to the checkpoint and recorded after it;
    every other series is the uninterrupted run's."""
    out, ckpt = tmp_path / "run.nc", tmp_path / "run.nc.checkpoint.npz"
    _run(out, 0.2)
    with np.load(ckpt) as z:
        arrays = {k: z[k] for k in z.files if k != "series.translational_kinetic_energy"}
    np.savez(ckpt, **arrays)
    res = _run(out, 0.3)
    new = "translational_kinetic_energy"
    before = res.time.values <= 0.2 + 1e-9
    assert np.isnan(res[new].values[before]).all()
    np.testing.assert_array_equal(res[new].values[~before], reference[new].values[~before])
    _assert_same_data(res.drop_vars(new), reference.drop_vars(new))


def test_a_run_carried_to_another_machine_by_its_state_goes_on_as_one_run(tmp_path, reference, capsys):
    """reports/reproduction/state.py: a campaign's checkpoints saved (compressed) into a state
    directory and restored into a fresh copy extend there as one uninterrupted run; a restore
    never puts an earlier checkpoint over a later one."""
    state = report_tool("state")
    old, kept, new = tmp_path / "old", tmp_path / "state", tmp_path / "new"
    rel = "results/checkpoints/disordered/run.npz"
    (old / "results" / "checkpoints" / "disordered").mkdir(parents=True)
    assert main(["run", "--out", str(old / "run.nc"), *BOX, "--force", "2e3", "--t-max", "0.2",
                 "--checkpoint", str(old / rel)]) == 0
    state.main(["save", str(old), str(kept)])
    assert state.compressed(kept / rel) and state.step(kept / rel) == state.step(old / rel)
    _assert_status_lists_the_run(state, kept, "disordered/run.npz", t=0.2, capsys=capsys)
    state.main(["restore", str(kept), str(new)])
    assert main(["run", "--out", str(new / "run.nc"), *BOX, "--force", "2e3", "--t-max", "0.3",
                 "--checkpoint", str(new / rel)]) == 0
    _assert_same_data(xr.load_dataset(new / "run.nc"), reference)
    later = state.step(new / rel)
    state.main(["restore", str(kept), str(new)])
    assert state.step(new / rel) == later > state.step(kept / rel)


def _assert_status_lists_the_run(state, root, rel, t, capsys):
    """`status DIR T_MAX`: the run's time, not arrested, core-hours left to T_MAX (none at its own t)."""
    capsys.readouterr()
    state.main(["status", str(root), str(2 * t)])
    row = next(line.split() for line in capsys.readouterr().out.splitlines() if line.startswith(rel))
    assert float(row[1]) == pytest.approx(t) and row[2] == "no" and float(row[4]) > 0
    state.main(["status", str(root), str(t)])
    assert f"left to t = {t:g}: 0 core-hours" in capsys.readouterr().out


def test_sigterm_saves_the_state_between_checkpoints_and_the_same_command_goes_on(tmp_path, reference, monkeypatch):
    """A batch system's time limit (SIGTERM) or Ctrl-C mid-run: the run stops at the next sample,
    at t = 0.07 here (between checkpoints, mid profile window), saves its state, writes no
    output and exits 128 + 15; the same command then ends with the uninterrupted run's data."""
    import os
    import signal

    import engine.simulation as simulation
    from engine.output import read_checkpoint
    out, ckpt = tmp_path / "run.nc", tmp_path / "run.nc.checkpoint.npz"
    advance, calls = simulation.advance, []

    def advance_then_terminate(*args):
        advance(*args)
        calls.append(1)
        if len(calls) == 7:
            os.kill(os.getpid(), signal.SIGTERM)

    handler = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(simulation, "advance", advance_then_terminate)
    assert main(["run", "--out", str(out), *BOX, "--force", "2e3", "--t-max", "0.3"]) == 128 + signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) == handler          # the process's own handling is back
    assert ckpt.exists() and not out.exists()
    _, _, state, _, _ = read_checkpoint(str(ckpt))
    assert len(calls) == 7 and state.step == 700                 # dt = 1e-4: t = 0.07
    monkeypatch.setattr(simulation, "advance", advance)
    _assert_same_data(_run(out, 0.3), reference)
