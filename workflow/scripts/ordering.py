"""Snakemake script: each cell's ordering rate from its disordered starts (ordering.csv)."""
import sys

import pandas as pd

from engine.analysis.ordering import ordering_rates


def main(run_table, horizon, out):
    table = ordering_rates(pd.read_csv(run_table), horizon)
    table.to_csv(out, index=False)
    print(table.to_string(), file=sys.stderr)


if __name__ == "__main__" and "snakemake" in globals():
    sys.stderr = open(snakemake.log[0], "w")
    main(snakemake.input.runs, snakemake.params.horizon, snakemake.output[0])
