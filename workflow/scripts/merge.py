"""Snakemake script: merge the run files into runs.nc, runs.csv, viscosity.csv and flows.csv."""
import sys

from engine.analysis.merge import flow_table, merge_runs, regime_floors
from engine.analysis.regimes import Thresholds
from engine.analysis.stationarity import Criteria


def main(cells, paths, regimes, stationarity, plate_area, out_runs, out_run_table, out_cells, out_flows):
    ds, runs, table = merge_runs(cells, paths, Thresholds.from_config(regimes), Criteria.from_config(stationarity),
                                 plate_area)
    ds.to_netcdf(out_runs, engine="netcdf4")
    runs.to_csv(out_run_table, index=False)
    table.to_csv(out_cells, index=False)
    flow_table(runs).to_csv(out_flows, index=False)
    bad = runs[runs.status != "ok"]
    print(f"merged {len(runs)} runs: {len(runs) - len(bad)} ok, {len(bad)} not", file=sys.stderr)
    for r in bad.itertuples():
        print(f"  {r.path}: {r.status}: {r.message}", file=sys.stderr)
    for regime, (scatter, dof, pooled) in regime_floors(runs).items():
        print(f"{regime} floor, the seed scatter of eta pooled over the cells ({pooled}) with two or more "
              f"stationary runs: {scatter:.3g} ({dof} degrees of freedom)" if dof else
              f"{regime}: no cell has two stationary runs, so a one-run cell's error is the run's own", file=sys.stderr)
    print(table[["start", "phi", "study_force", "regime", "stationary", "eta_mean", "eta_sem", "sem_basis"]].to_string(),
          file=sys.stderr)
    for r in table[table.transient != ""].itertuples():
        print(f"  transient: {r.start} phi = {r.phi:g}, F = {r.study_force:g} (study): {r.transient}", file=sys.stderr)


if __name__ == "__main__" and "snakemake" in globals():
    sys.stderr = open(snakemake.log[0], "w")
    main(snakemake.params.cells, list(snakemake.input), snakemake.params.regimes, snakemake.params.stationarity,
         snakemake.params.plate_area, snakemake.output.runs, snakemake.output.run_table, snakemake.output.cells,
         snakemake.output.flows)
