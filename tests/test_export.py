"""Snapshots every T, and their export to extended XYZ read back with ASE."""
import numpy as np
import pytest
import xarray as xr

from engine.cli import main

ase_io = pytest.importorskip("ase.io", reason="pip install ase (the test extra)")

BOX = ["--lx", "4", "--ly", "4", "--lz", "4", "--phi", "0.5", "--force", "2e3", "--sample-every", "0.01",
       "--profile-every", "0.05", "--quiet"]


def test_snapshot_every_adds_to_snapshot_times(tmp_path):
    out = tmp_path / "run.nc"
    assert main(["run", "--out", str(out), *BOX, "--t-max", "0.2", "--snapshot-every", "0.05",
                 "--snapshot-times", "0.03"]) == 0
    np.testing.assert_allclose(xr.load_dataset(out).snapshot_time.values, [0, 0.03, 0.05, 0.1, 0.15, 0.2])


def test_extxyz_frames_read_back_with_ase(tmp_path):
    run_file = tmp_path / "run.nc"
    assert main(["run", "--out", str(run_file), *BOX, "--t-max", "0.2", "--snapshot-every", "0.1"]) == 0
    xyz = tmp_path / "run.xyz"
    assert main(["export", str(run_file), "--format", "extxyz", "--out", str(xyz)]) == 0
    run = xr.load_dataset(run_file)
    frames = ase_io.read(xyz, index=":", format="extxyz")
    n_g, n_b = run.sizes["grain"], run.sizes["bottom_bead"] + run.sizes["top_bead"]
    assert len(frames) == run.sizes["snapshot_time"] == 3
    for k, frame in enumerate(frames):
        assert frame.info["Time"] == pytest.approx(run.snapshot_time.values[k])
        assert len(frame) == n_g + n_b
        assert list(frame.numbers) == [1] * n_g + [2] * n_b                 # grains, then plate beads
        np.testing.assert_allclose(frame.positions[:n_g], run.snapshot_position.values[k], atol=1e-9)
        np.testing.assert_allclose(frame.positions[n_g:n_g + run.sizes["bottom_bead"]],
                                   run.bottom_bead_position.values, atol=1e-9)
        np.testing.assert_allclose(frame.arrays["radius"], 0.5)
        np.testing.assert_allclose(frame.cell.lengths(), [4, 4, run.attrs["wall_hi"] - run.attrs["wall_lo"]])
        assert list(frame.pbc) == [True, True, False]
    # the top plate moved with the plate: its beads' x at the end is the start's + x_plate, wrapped
    top = frames[-1].positions[n_g + run.sizes["bottom_bead"]:]
    expect = np.mod(run.top_bead_position_initial.values[:, 0] + run.x_plate.values[-1], 4.0)
    np.testing.assert_allclose(top[:, 0], expect, atol=1e-9)
    # velocities in the frame at the end only: the grains' final ones, the top beads' at v_shear
    assert "velo" not in frames[0].arrays
    velo = frames[-1].arrays["velo"]
    np.testing.assert_allclose(velo[:n_g], run.grain_velocity_final.values, atol=1e-9)
    np.testing.assert_allclose(velo[-1], [run.v_shear.values[-1], 0, 0], atol=1e-9)


def test_export_of_a_file_without_snapshots_says_why(tmp_path, capsys):
    bad = tmp_path / "not_a_run.nc"
    bad.write_bytes(b"garbage")
    assert main(["export", str(bad)]) == 2
    assert "cannot read" in capsys.readouterr().err
