"""The Snakemake workflow: lint, dry runs of the shipped configs, a bad config, and one real
end-to-end run of a tiny config that must produce every table, figure and the report."""
import json
import os
import re
import signal
import time
import subprocess

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from conftest import ROOT, SNAKEMAKE, copy_workflow, run_cell_directly
from conftest import smk as _smk


def _planned(stdout):
    """Job counts from a dry run's 'Job stats' table."""
    counts = {}
    for line in stdout.splitlines():
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if m:
            counts[m.group(1)] = int(m.group(2))
    return counts


def test_lint_is_clean(workdir):
    r = _smk(workdir, "--lint")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Congratulations" in r.stdout + r.stderr or not re.search(r"Lints for", r.stdout + r.stderr)


@pytest.mark.parametrize("configfile", ["config/config.yaml", "config/paper.yaml", "config/reproduction.yaml",
                                        "config/reproduction_dense-h0.475.yaml", "config/reproduction_phi_scan.yaml",
                                        "config/reproduction_mid-h0.425.yaml", "config/reproduction_phi_scan_mid-h0.425.yaml",
                                        "config/tiny.yaml"])
def test_dry_run_plans_every_cell(workdir, configfile):
    cfg = yaml.safe_load((workdir / configfile).read_text())
    g = cfg["grid"]
    forces = lambda section: next((section[k] for k in ("force", "stress", "study_force") if k in section), [])
    runs = lambda start, section, seeds: {(start, phi, f, seed) for phi in section.get("phi", [])
                                          for f in forces(section) for seed in seeds}
    planned = runs("disordered", g, g["seeds"]) | runs("ordered", g.get("ordered_starts", {}), g["seeds"])
    for extra in g.get("extra_seeds", []):      # a run the grid has already is not planned twice
        planned |= runs(extra.get("start", "disordered"), extra, extra["seeds"])
    expected = len(planned)
    r = _smk(workdir, "-n", "--configfile", configfile)
    assert r.returncode == 0, r.stderr
    counts = _planned(r.stdout)
    assert counts["simulate"] == expected
    # merge, fit, ordering, 8 figures and `all`
    assert counts["merge"] == counts["fit"] == counts["ordering"] == 1 and counts["total"] == expected + 12


def test_extra_seeds_add_their_cells_once(workdir):
    """grid.extra_seeds: seeds 2 and 3 more of (0.6, F = 2000), and seed 5 of its ordered start;
    seed 2 is the grid's already, so three runs are added, not four."""
    cfg = yaml.safe_load((workdir / "config" / "tiny.yaml").read_text())
    cfg["grid"]["extra_seeds"] = [{"phi": [0.6], "force": [2000], "seeds": [2, 3]},
                                  {"phi": [0.6], "force": [2000], "seeds": [5], "start": "ordered"}]
    (workdir / "config" / "extra.yaml").write_text(yaml.safe_dump(cfg))
    r = _smk(workdir, "-n", "--configfile", "config/extra.yaml")
    assert r.returncode == 0, r.stderr
    assert _planned(r.stdout)["simulate"] == 3 * 2 * 2 + 1 * 1 * 2 + 2
    for run in ["disordered/phi0.600_F2000_seed3", "ordered/phi0.600_F2000_seed5"]:
        assert f"results/runs/{run}.nc" in r.stdout


def test_the_stage_overlays_set_a_campaign_runs_t_max_and_snapshots(workdir):
    """config/first_stage_t100.yaml after a campaign's config: the run it plans stops at
    t = 100 and keeps the snapshots up to there, not the campaign's t_max and its snapshots;
    config/long_stage_t300.yaml, long_stage_t1000.yaml and long_stage_t2000.yaml take it on to
    t = 300, 1000 and 2000 with a snapshot there, long_stage_t1000_after_t300.yaml from 300
    to 1000 keeping the snapshot at 300, long_stage_t2000_after_t300.yaml on to 2000
    keeping those at 300 and 1000, and long_stage_t3000_after_t300.yaml on to 3000 keeping
    those at 300, 1000 and 2000."""
    target = "results/runs/ordered/phi0.614_F40000_seed2.nc"
    plans = {}
    overlays = ("config/first_stage_t100.yaml", "config/long_stage_t300.yaml", "config/long_stage_t1000.yaml",
                "config/long_stage_t2000.yaml", "config/long_stage_t1000_after_t300.yaml",
                "config/long_stage_t2000_after_t300.yaml", "config/long_stage_t3000_after_t300.yaml")
    for overlay in ("", *overlays):
        r = _smk(workdir, target, "-n", "-p", "--configfile", "config/reproduction.yaml", *overlay.split())
        assert r.returncode == 0, r.stderr
        planned = re.findall(r"--t-max (\S+) .*--snapshot-times ([\d. ]+)", r.stdout)
        plans[overlay] = [(t_max, snapshots.split()) for t_max, snapshots in planned]
    assert plans == {"": [("200", ["0", "100", "200"])],
                     "config/first_stage_t100.yaml": [("100", ["0", "100"])],
                     "config/long_stage_t300.yaml": [("300", ["0", "100", "200", "300"])],
                     "config/long_stage_t1000.yaml": [("1000", ["0", "100", "200", "1000"])],
                     "config/long_stage_t2000.yaml": [("2000", ["0", "100", "200", "1000", "2000"])],
                     "config/long_stage_t1000_after_t300.yaml": [("1000", ["0", "100", "200", "300", "1000"])],
                     "config/long_stage_t2000_after_t300.yaml": [("2000", ["0", "100", "200", "300", "1000", "2000"])],
                     "config/long_stage_t3000_after_t300.yaml": [("3000", ["0", "100", "200", "300", "1000", "2000",
                                                                           "3000"])]}


def test_the_config_schema_knows_every_named_reading():
    from engine.readings import READINGS
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    assert schema["properties"]["engine"]["properties"]["reading"]["enum"] == list(READINGS)


def test_paper_grid_size():
    """The study's grid as configured: 14 phi x 5 F x 10 seeds, plus ordered starts."""
    cfg = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    assert cfg["engine"]["lx"] == cfg["engine"]["ly"] == 16 and cfg["engine"]["lz"] == 8
    assert cfg["engine"]["t_max"] == 8000 and len(cfg["grid"]["seeds"]) == 10
    forces = cfg["grid"]["study_force"]
    assert {4e4, 1e5} <= set(forces) and max(forces) / min(forces) >= 100


@pytest.mark.parametrize("edit, word", [
    (lambda c: c["engine"].update(no_such_key=1), "no_such_key"),
    (lambda c: c["grid"].update(phi=[0.8]), "0.8"),
    (lambda c: c["engine"].update(dt=0.01), "0.01"),
    (lambda c: c["grid"].update(study_force=[1000]), "is not valid under any of the given schemas"),
    (lambda c: c["stationarity"].update(min_fraction=2), "min_fraction"),
    (lambda c: c["grid"].update(extra_seeds=[{"phi": [0.6], "force": [2000]}]), "'seeds' is a required property"),
])
def test_bad_config_stops_before_any_job(workdir, edit, word):
    cfg = yaml.safe_load((workdir / "config" / "tiny.yaml").read_text())
    edit(cfg)
    (workdir / "config" / "bad.yaml").write_text(yaml.safe_dump(cfg))
    r = _smk(workdir, "--cores", "1", "--configfile", "config/bad.yaml")
    assert r.returncode != 0
    assert word in r.stdout + r.stderr
    assert not (workdir / "results").exists()


def test_end_to_end_tiny_config(workdir):
    r = _smk(workdir, "--cores", "2", "--configfile", "config/tiny.yaml", timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    res = workdir / "results"
    cells = pd.read_csv(res / "tables" / "viscosity.csv")
    assert len(cells) == 3 * 2 + 1 and cells.n_ok.sum() == 14
    assert {"stress", "study_force", "stationary", "eta_sem", "n_independent"} <= set(cells.columns)
    assert np.allclose(cells.study_force, cells.force * 256 / 25)
    assert set(cells.regime) <= {"disordered", "ordered", "jammed"}
    assert (cells.eta_mean[cells.regime != "jammed"] > 0).all()
    flows = pd.read_csv(res / "tables" / "flows.csv")       # the fits' table: every flowing run, by branch
    n_flowing = cells.n_disordered.sum() + cells.n_ordered.sum()
    assert flows.n_ok.sum() == n_flowing and set(flows.regime) <= {"disordered", "ordered"}
    fits = json.loads((res / "fits" / "fits.json").read_text())
    assert {"bagnold", "divergence", "ordered", "divergence_shifted"} <= set(fits)
    ordering = pd.read_csv(res / "tables" / "ordering.csv")    # each cell's disordered starts, watched for ordering
    runs = pd.read_csv(res / "tables" / "runs.csv")
    assert ordering.n_runs.sum() == ((runs.start == "disordered") & (runs.regime != "failed")).sum()
    assert (ordering.rate_low <= ordering.rate).all() and (ordering.rate < ordering.rate_high).all()
    assert {"ordered_by_8000", "ordered_by_8000_high"} <= set(ordering.columns)
    for name in ["fig1_vshear", "fig1_order", "fig1_profiles", "fig2_sections", "fig3_eta_force", "fig4_collapse",
                 "fig5_eta_sk_phi", "fig5_flow_diagram"]:
        for ext in ["png", "pdf"]:
            assert (res / "figures" / f"{name}.{ext}").stat().st_size > 1000, name
    # figures again from the tables: nothing is simulated
    r = _smk(workdir, "-n", "--configfile", "config/tiny.yaml", "--forcerun", "merge")
    counts = _planned(r.stdout)
    assert "simulate" not in counts and counts["merge"] == 1
    # the report
    r = _smk(workdir, "--configfile", "config/tiny.yaml", "--report", "report.html")
    assert r.returncode == 0, r.stderr[-3000:]
    assert (workdir / "report.html").stat().st_size > 10000
    # a longer t_max, the same command: every run continues from its end, as one longer run
    cfg_path = workdir / "config" / "tiny.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    cfg["engine"]["t_max"] = 2 * cfg["engine"]["t_max"]
    cfg_path.write_text(yaml.safe_dump(cfg))
    r = _smk(workdir, "--cores", "2", "--configfile", "config/tiny.yaml", timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    name = "disordered/phi0.550_F2000_seed2"
    assert "resuming" in (res / "logs" / "simulate" / f"{name}.log").read_text()
    extended = xr.load_dataset(res / "runs" / f"{name}.nc")
    assert extended.attrs["t_end"] == pytest.approx(cfg["engine"]["t_max"])
    one = workdir / "one.nc"
    run_cell_directly(cfg, 0.55, 2000, 2, one)
    direct = xr.load_dataset(one)
    for var in direct.data_vars:
        np.testing.assert_array_equal(extended[var].values, direct[var].values, err_msg=var)


def test_slurm_profile_plans_one_allocation_per_run(workdir):
    """The cluster profile parses and plans the study's runs one job each, one core and
    1 GB each, with a time limit from the run's own size (dry run; no cluster needed)."""
    pytest.importorskip("snakemake_executor_plugin_slurm", reason="pip install snakemake-executor-plugin-slurm")
    env = {**os.environ, "GRANULAR_SLURM_PARTITION": "compute", "GRANULAR_SLURM_ACCOUNT": "myproject"}
    r = subprocess.run([*SNAKEMAKE, "-n", "--profile", "workflow/profiles/slurm", "--configfile", "config/paper.yaml"],
                       cwd=workdir, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    assert _planned(r.stdout)["simulate"] == 1100
    out = r.stdout + r.stderr
    assert "Group job" not in out
    # phi = 0.68 in the study's box: 2660 grains x 8e7 steps at 4e6 grain-steps/s, plus 5 min
    lines = out.splitlines()
    at = lines.index("    wildcards: start=disordered, phi=0.680, force=100000, seed=1")
    assert "mem_mb=1000" in lines[at + 1] and "runtime=891," in lines[at + 1]
    assert "slurm_partition=compute" in lines[at + 1] and "slurm_account=myproject" in lines[at + 1]


def _short_tiny(workdir, name):
    """tiny.yaml with one seed and runs long enough (a few seconds each) to be killed midway."""
    cfg = yaml.safe_load((workdir / "config" / "tiny.yaml").read_text())
    cfg["grid"]["seeds"] = [1]
    cfg["engine"]["t_max"] = 4.0
    cfg["engine"]["checkpoint_every"] = 0.5
    (workdir / "config" / name).write_text(yaml.safe_dump(cfg))
    return f"config/{name}"


TABLE = "results/tables/viscosity.csv"


def test_a_sweep_killed_with_sigkill_goes_on_with_the_same_command(workdir, tmp_path_factory):
    """SIGKILL to Snakemake and its jobs mid-run leaves incomplete outputs (and, with a lock,
    a stale one); the default workflow profile (rerun-incomplete, no lock) lets the same
    command finish, the cut-off runs resuming from their checkpoints, with tables equal to
    an uninterrupted sweep's."""
    ref_dir = copy_workflow(tmp_path_factory.mktemp("uninterrupted"))
    # both sweeps as far as the table compared: the figures' rules are the end-to-end test's
    cmd = [*SNAKEMAKE, TABLE, "--cores", "2", "--configfile", _short_tiny(workdir, "killed.yaml")]
    proc = subprocess.Popen(cmd, cwd=workdir, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    checkpoints = workdir / "results" / "checkpoints"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and not list(checkpoints.glob("*/*.npz")):
        time.sleep(0.2)
    assert proc.poll() is None, "the sweep ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)          # Snakemake and the runs it started
    proc.wait()
    assert not (workdir / "results" / "tables" / "viscosity.csv").exists()
    again = _smk(workdir, TABLE, "--cores", "2", "--configfile", "config/killed.yaml", timeout=900)
    assert again.returncode == 0, again.stdout[-3000:] + again.stderr[-3000:]
    logs = [p.read_text() for p in (workdir / "results" / "logs" / "simulate").glob("*/*.log")]
    assert any("resuming" in text for text in logs)
    ref = _smk(ref_dir, TABLE, "--cores", "2", "--configfile", _short_tiny(ref_dir, "killed.yaml"), timeout=900)
    assert ref.returncode == 0, ref.stderr[-3000:]
    killed = pd.read_csv(workdir / "results" / "tables" / "viscosity.csv")
    whole = pd.read_csv(ref_dir / "results" / "tables" / "viscosity.csv")
    pd.testing.assert_frame_equal(killed, whole)
