"""The merge: tables from run files, with missing, corrupted and unpackable cells reported."""
import numpy as np
import pytest
import xarray as xr

from engine.analysis.merge import merge_runs
from engine.analysis.regimes import Thresholds
from engine.output import write_failure
from engine.params import Params


def _fake_run(path, v, psi6=0.56, force=4e4):
    t = np.linspace(0, 10, 201)
    n = t.size
    ds = xr.Dataset({"v_shear": ("time", np.full(n, v, float)), "psi6": ("time", np.full(n, psi6)),
                     "S_k": ("time", np.full(n, 2.0)), "S_peak": ("time", np.full(n, 30.0)),
                     "max_overlap": ("time", np.full(n, 1e-3)), "contact_number": ("time", np.full(n, 4.0))},
                    coords={"time": t}, attrs={"force": force})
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

    ds, runs, table = merge_runs(cells, paths, Thresholds())
    status = dict(zip(runs.path, runs.status))
    assert status[str(corrupt)] == "unreadable"
    assert status[str(tmp_path / "missing.nc")] == "missing"
    assert status[str(unpackable)] == "unpackable"
    row = table.set_index("phi").loc[0.6]
    assert row.regime == "disordered" and row.n_ok == 2
    assert row.eta_mean == pytest.approx(np.mean([4e4 / 40, 4e4 / 50]))
    assert row.eta_sem == pytest.approx(np.std([4e4 / 40, 4e4 / 50], ddof=1) / np.sqrt(2))
    dense = table.set_index("phi").loc[0.68]
    assert dense.regime == "jammed" and dense.n_ok == 1 and "unreadable" in dense.problems
    assert table.set_index("phi").loc[0.72].regime == "failed"
    # the dataset is indexed by the cell; time series come along for readable runs
    assert set(ds.dims) >= {"start", "phi", "force", "seed", "time"}
    assert float(ds.eta.sel(start="disordered", phi=0.6, force=4e4, seed=1)) == pytest.approx(1000.0)
    assert int(ds.regime_code.sel(start="disordered", phi=0.68, force=4e4, seed=1)) == 2
