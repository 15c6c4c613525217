"""Snakemake script: power-law fits of the viscosity (fits.json, fits.csv)."""
import json
import sys

import pandas as pd

from engine.analysis.fits import fit_bagnold, fit_divergence, fit_ordered, fits_table


def main(run_table, fits, out_json, out_table):
    runs = pd.read_csv(run_table)
    n_boot, seed = int(fits["bootstrap"]), int(fits.get("bootstrap_seed", 0))
    bagnold = fit_bagnold(runs, fits["bagnold_max_force"], n_boot, seed)
    divergence = fit_divergence(runs, fits["phi_min"], fits["phi_max"], n_boot, seed)
    ordered = fit_ordered(runs, n_boot, seed)
    result = {"bagnold": bagnold, "bagnold_max_force": fits["bagnold_max_force"], "divergence": divergence,
              "ordered": ordered}
    with open(out_json, "w") as fh:
        json.dump(result, fh, indent=2)
    table = fits_table(bagnold, divergence, ordered)
    table.to_csv(out_table, index=False)
    print(table.to_string(), file=sys.stderr)


if __name__ == "__main__" and "snakemake" in globals():
    sys.stderr = open(snakemake.log[0], "w")
    main(snakemake.input.run_table, snakemake.params.fits, snakemake.output.json, snakemake.output.table)
