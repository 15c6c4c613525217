"""Snakemake script: power-law fits of the viscosity over the stationary flows of flows.csv,
and the divergence fit with seed shifts over the runs of runs.csv (fits.json, fits.csv)."""
import json
import sys

import pandas as pd

from engine.analysis.fits import fit_all, fits_table


def main(flow_table, run_table, fits, out_json, out_table):
    result = fit_all(pd.read_csv(flow_table), fits, pd.read_csv(run_table))
    with open(out_json, "w") as fh:
        json.dump(result, fh, indent=2)
    table = fits_table(result)
    table.to_csv(out_table, index=False)
    print(table.to_string(), file=sys.stderr)


if __name__ == "__main__" and "snakemake" in globals():
    sys.stderr = open(snakemake.log[0], "w")
    main(snakemake.input.flows, snakemake.input.runs, snakemake.params.fits, snakemake.output.json, snakemake.output.table)
