"""The merge: tables from run files, with missing, corrupted and unpackable cells reported."""
import numpy as np
import pytest
import xarray as xr

from engine.analysis.merge import MixedRunsError, merge_runs, summarise_run
from engine.analysis.regimes import Thresholds
from engine.output import write_failure
from engine.params import Params


def _fake_run(path, v, psi6=0.56, force=4e4, attrs=None):
    t = np.linspace(0, 10, 201)
    n = t.size
    v = np.broadcast_to(np.asarray(v, float), (n,))
    ds = xr.Dataset({"v_shear": ("time", v), "psi6": ("time", np.broadcast_to(np.asarray(psi6, float), (n,))),
                     "S_k": ("time", np.full(n, 2.0)), "S_peak": ("time", np.full(n, 30.0)),
                     "kz_peak": ("time", np.full(n, 2 * np.pi / 0.9)),
                     "max_overlap": ("time", np.full(n, 1e-3)), "contact_number": ("time", np.full(n, 4.0))},
                    coords={"time": t}, attrs={"force": force, **(attrs or {})})
    ds.to_netcdf(path)


def test_merge_reports_bad_cells_and_keeps_going(tmp_path):
    cells, paths = [], []
    for seed, v in [(1, 40.0), (2, 50.0)]:
        p = tmp_path / f"ok{seed}.nc"
        _fake_run(p, v)
        cells.append(dict(start="disordered", phi="0.600", force="40000", seed=str(seed)))
        paths.append(str(p))
    jam = tmp_path / "jam.nc"
    _fake_run(jam, 0.0)
    cells.append(dict(start="disordered", phi="0.680", force="40000", seed="1"))
    paths.append(str(jam))
    corrupt = tmp_path / "corrupt.nc"
    corrupt.write_bytes(b"CDF\x01 this is not a whole netCDF file")
    cells.append(dict(start="disordered", phi="0.680", force="40000", seed="2"))
    paths.append(str(corrupt))
    cells.append(dict(start="disordered", phi="0.700", force="40000", seed="1"))
    paths.append(str(tmp_path / "missing.nc"))
    unpackable = tmp_path / "unpackable.nc"
    write_failure(str(unpackable), Params(phi=0.72), "unpackable", "could not pack phi = 0.72")
    cells.append(dict(start="disordered", phi="0.720", force="40000", seed="1"))
    paths.append(str(unpackable))

    ds, runs, table = merge_runs(cells, paths, Thresholds(), plate_area=64.0)
    status = dict(zip(runs.path, runs.status))
    assert status[str(corrupt)] == "unreadable"
    assert status[str(tmp_path / "missing.nc")] == "missing"
    assert status[str(unpackable)] == "unpackable"
    row = table.set_index("phi").loc[0.6]
    assert row.regime == "disordered" and row.n_ok == 2
    study_force = 4e4 * 256 / 64                 # eta is the study's: its force on its 16 x 16 plate
    assert row.eta_mean == pytest.approx(np.mean([study_force / 40, study_force / 50]))
    assert row.eta_sem == pytest.approx(np.std([study_force / 40, study_force / 50], ddof=1) / np.sqrt(2))
    assert row.stationary and row.n_stationary == 2
    assert row.stress == 4e4 / 64 and row.study_force == 4e4 / 64 * 256
    dense = table.set_index("phi").loc[0.68]
    assert dense.regime == "jammed" and dense.n_ok == 1 and "unreadable" in dense.problems
    assert table.set_index("phi").loc[0.72].regime == "failed"
    # the dataset is indexed by the cell; time series come along for readable runs
    assert set(ds.dims) >= {"start", "phi", "force", "seed", "time"}
    assert float(ds.eta.sel(start="disordered", phi=0.6, force=4e4, seed=1)) == pytest.approx(4000.0)
    assert int(ds.regime_code.sel(start="disordered", phi=0.68, force=4e4, seed=1)) == 2


def test_a_one_seed_cell_takes_the_grids_pooled_seed_scatter_as_its_error(tmp_path):
    """Seeds of a cell differ by more than each run's own error; a cell with one run would
    otherwise report that small error. Its floor is the grid's relative seed scatter."""
    from engine.analysis.merge import flow_table, seed_scatter
    wobble = 0.01 * np.sin(np.linspace(0, 60, 201))
    cells, paths = [], []
    for phi, seed, v in [("0.600", 1, 40.0), ("0.600", 2, 50.0), ("0.590", 1, 60.0)]:
        p = tmp_path / f"phi{phi}_s{seed}.nc"
        _fake_run(p, v * (1 + wobble))
        cells.append(dict(start="disordered", phi=phi, force="40000", seed=str(seed)))
        paths.append(str(p))
    _, runs, table = merge_runs(cells, paths, Thresholds(), plate_area=256.0)
    pair = runs[runs.phi == 0.6].eta.to_numpy()
    r, dof = seed_scatter(runs)
    assert dof == 1 and r == pytest.approx(np.std(pair, ddof=1) / np.mean(pair))
    for rows in (table, flow_table(runs)):
        one, two = rows.set_index("phi").loc[0.59], rows.set_index("phi").loc[0.6]
        own = runs.set_index("phi").loc[0.59].eta_sem
        assert own < 0.01 * one.eta_mean < r * one.eta_mean        # its own error is far below the scatter
        assert one.eta_sem == pytest.approx(r * one.eta_mean) and one.sem_basis == "pooled seeds"
        assert two.eta_sem == pytest.approx(np.std(pair, ddof=1) / np.sqrt(2))
        assert one.v_shear_sem == pytest.approx(r * one.v_shear_mean) and one.seed_scatter == r
    # a grid with no cell of two seeds keeps each run's own error
    _, runs, table = merge_runs(cells[2:], paths[2:], Thresholds(), plate_area=256.0)
    assert np.isnan(seed_scatter(runs)[0]) and table.sem_basis[0] == "runs"
    assert table.eta_sem[0] == pytest.approx(runs.eta_sem[0])


def test_each_flowing_regime_takes_the_floor_of_its_own_cells(tmp_path):
    """Ordered flows wander more between seeds than disordered ones: a one-seed cell's floor is
    the scatter pooled over the cells of its own regime, and a regime with no cell of two seeds
    takes the scatter pooled over both."""
    from engine.analysis.merge import flow_table, regime_floors, seed_scatter
    wobble = 0.01 * np.sin(np.linspace(0, 60, 201))
    grid = [("disordered", "0.600", 1, 40.0, 0.56), ("disordered", "0.600", 2, 44.0, 0.56),
            ("disordered", "0.590", 1, 60.0, 0.56), ("ordered", "0.600", 1, 40.0, 0.8),
            ("ordered", "0.600", 2, 60.0, 0.8), ("ordered", "0.590", 1, 70.0, 0.8)]
    cells, paths = [], []
    for start, phi, seed, v, psi6 in grid:
        p = tmp_path / f"{start}{phi}_s{seed}.nc"
        _fake_run(p, v * (1 + wobble), psi6=psi6)
        cells.append(dict(start=start, phi=phi, force="40000", seed=str(seed)))
        paths.append(str(p))
    _, runs, table = merge_runs(cells, paths, Thresholds(), plate_area=256.0)
    pair = lambda start: runs[(runs.start == start) & (runs.phi == 0.6)].eta.to_numpy()
    r_dis, r_ord = (np.std(pair(s), ddof=1) / np.mean(pair(s)) for s in ("disordered", "ordered"))
    floors = regime_floors(runs)
    assert floors["disordered"][:2] == (pytest.approx(r_dis), 1) and floors["ordered"][:2] == (pytest.approx(r_ord), 1)
    assert r_ord > 3 * r_dis and seed_scatter(runs)[1] == 2
    for rows in (table, flow_table(runs)):
        one = rows[rows.phi == 0.59].set_index("regime")
        assert one.loc["disordered"].eta_sem == pytest.approx(r_dis * one.loc["disordered"].eta_mean)
        assert one.loc["ordered"].eta_sem == pytest.approx(r_ord * one.loc["ordered"].eta_mean)
    # no ordered cell of two seeds: the ordered one-seed cell falls back on both regimes' floor
    keep = [i for i, g in enumerate(grid) if not (g[0] == "ordered" and g[2] == 2)]
    _, runs, table = merge_runs([cells[i] for i in keep], [paths[i] for i in keep], Thresholds(), plate_area=256.0)
    floors = regime_floors(runs)
    assert floors["ordered"] == (pytest.approx(r_dis), 1, "both regimes")
    lone = flow_table(runs).set_index(["regime", "phi"]).loc[("ordered", 0.59)]
    assert lone.eta_sem == pytest.approx(r_dis * lone.eta_mean)


def test_a_run_still_accelerating_is_transient_and_a_settled_one_is_not(tmp_path):
    t = np.linspace(0, 10, 201)
    rng = np.random.default_rng(0)
    rising = 40 * t / 10 + rng.normal(0, 0.2, t.size)
    settled = 40 * (1 - np.exp(-t / 0.3)) + rng.normal(0, 0.5, t.size)
    cells, paths = [], []
    for seed, v in [(1, rising), (2, settled)]:
        p = tmp_path / f"run{seed}.nc"
        _fake_run(p, v)
        cells.append(dict(start="disordered", phi="0.600", force="40000", seed=str(seed)))
        paths.append(str(p))
    _, runs, table = merge_runs(cells, paths, Thresholds())
    r1, r2 = runs.set_index("seed").loc[1], runs.set_index("seed").loc[2]
    assert not r1.stationary and r1.transient_reason
    assert r2.stationary and r2.window_start < 3.0
    assert r2.v_shear_mean == pytest.approx(40, abs=3 * r2.v_shear_sem + 0.1)
    assert r2.eta_sem == pytest.approx(4e4 * r2.v_shear_sem / r2.v_shear_mean ** 2)
    cell = table.iloc[0]
    assert not cell.stationary and cell.n_stationary == 1 and cell.n_transient == 1
    assert cell.eta_mean == pytest.approx(r2.eta)      # the settled run's number, flagged as transient
    assert "seed 1" in cell.transient


def test_a_run_the_engine_stopped_as_arrested_is_jammed(tmp_path):
    p = tmp_path / "arrested.nc"
    _fake_run(p, np.where(np.linspace(0, 10, 201) < 8, 3.0, 0.0), attrs={"stop_reason": "arrested", "t_arrest": 8.0})
    _, runs, table = merge_runs([dict(start="disordered", phi="0.680", force="40000", seed="1")], [str(p)],
                                Thresholds())
    assert runs.regime[0] == "jammed" and runs.t_transition[0] == 8.0 and table.regime[0] == "jammed"
    assert np.isinf(runs.eta[0]) and np.isnan(table.eta_mean[0])


def test_runs_of_different_model_parameters_are_refused_naming_them(tmp_path):
    cells, paths = [], []
    for seed, mass in [(1, 300.0), (2, 300.0), (3, 75.0)]:
        p = tmp_path / f"run{seed}.nc"
        _fake_run(p, 40.0, attrs={"plate_mass": mass, "k_n": 2e5, "t_max": 10.0 * seed})
        cells.append(dict(start="disordered", phi="0.600", force="40000", seed=str(seed)))
        paths.append(str(p))
    with pytest.raises(MixedRunsError) as e:
        merge_runs(cells, paths, Thresholds())
    msg = str(e.value)
    assert "plate_mass" in msg and str(tmp_path / "run3.nc") in msg and str(tmp_path / "run1.nc") in msg
    assert "k_n" not in msg and "t_max" not in msg      # equal, or not a model parameter


def test_an_ordered_run_reports_its_speed_before_and_after_ordering(tmp_path):
    """The study's jump: v_shear rises with psi6. The summary gives both speeds and the time."""
    path = tmp_path / "jump.nc"
    t = np.linspace(0, 10, 201)
    _fake_run(path, np.where(t < 4, 10.0, 30.0) + 0.1 * np.sin(7 * t), psi6=np.where(t < 4, 0.55, 0.8))
    cell = dict(start="disordered", phi="0.600", force="40000", seed="1")
    s, _ = summarise_run(str(path), cell, Thresholds(order_psi6=0.65, smooth=1))
    assert s.regime == "ordered" and s.t_transition == pytest.approx(4.0, abs=0.06)
    assert s.v_shear_before == pytest.approx(10.0, abs=0.1) and s.v_shear_mean == pytest.approx(30.0, abs=0.1)
    assert s.layer_spacing_after == pytest.approx(0.9)


def test_a_cell_whose_seeds_split_keeps_both_flows_for_the_fits(tmp_path):
    """One seed orders, one stays disordered: the cell counts as ordered (the flow diagram's
    tie rule), but flows.csv has a row per branch, and the Bagnold fit takes the disordered
    runs of such cells."""
    from engine.analysis.fits import fit_bagnold, fit_ordered
    from engine.analysis.merge import flow_table
    cells, paths = [], []
    for force in (1e3, 4e3, 1e4):
        v_dis = force / (3.0 * force ** 0.5)               # eta = 3 F^0.5 in disordered flow
        for seed, (v, psi6) in enumerate([(v_dis, 0.55), (3 * v_dis, 0.8)], start=1):
            p = tmp_path / f"F{force:g}_s{seed}.nc"
            _fake_run(p, v + 0.01 * v * np.sin(np.linspace(0, 60, 201)), psi6=psi6, force=force)
            cells.append(dict(start="disordered", phi="0.600", force=str(force), seed=str(seed)))
            paths.append(str(p))
    _, runs, table = merge_runs(cells, paths, Thresholds(order_psi6=0.65, smooth=1), plate_area=256.0)
    assert list(table.regime) == ["ordered"] * 3
    flows = flow_table(runs)
    assert len(flows) == 6 and set(flows.regime) == {"disordered", "ordered"}
    assert set(flows.n_ok) == {1} and set(flows.n_cell) == {2}
    dis = flows[flows.regime == "disordered"].set_index("force")
    assert dis.loc[4e3].eta_mean == pytest.approx(3 * 4e3 ** 0.5, rel=1e-3) and dis.loc[4e3].seeds == "1"
    assert fit_bagnold(table, 1e4)[0]["n_cells"] == 0          # the majority table has no disordered cell
    fit = fit_bagnold(flows, 1e4)[0]
    assert fit["n_cells"] == 3 and fit["left_out"] == {"ordered": 3}
    assert fit["alpha"] == pytest.approx(0.5, abs=0.01)
    assert fit_ordered(flows)["n_cells"] == 3
