"""Snakemake script: one figure (params.figure names it) from the tables."""
import json
import sys

import pandas as pd
import xarray as xr

from engine.analysis import figures
from engine.analysis.fits import seed_flows


def main(figure, inputs, options, png):
    stem = png[: -len(".png")]
    fits = json.load(open(inputs["fits"])) if "fits" in inputs else None
    cells = pd.read_csv(inputs["cells"]) if "cells" in inputs else None
    if figure == "vshear":
        figures.fig_vshear(xr.load_dataset(inputs["runs"]), options["study_force"], options["phi"], stem)
    elif figure == "order":
        figures.fig_order(xr.load_dataset(inputs["runs"]), options["study_force"], options["phi"], stem)
    elif figure == "profiles":
        figures.fig_profiles([xr.load_dataset(path) for path in inputs["run_files"]], options["order_psi6"], stem)
    elif figure == "sections":
        figures.fig_sections(xr.load_dataset(inputs["run"]), stem)
    elif figure == "eta_force":
        figures.fig_eta_force(cells, fits, stem)
    elif figure == "collapse":
        figures.fig_collapse(cells, fits["divergence"], stem, seed_flows(pd.read_csv(inputs["runs"])),
                             fits["divergence_shifted"])
    elif figure == "eta_sk_phi":
        figures.fig_eta_sk_phi(cells, options["study_force"], stem, pd.read_csv(inputs["runs"]))
    elif figure == "flow_diagram":
        figures.fig_flow_diagram(cells, fits["divergence"], stem, fits["divergence_shifted"])
    else:
        raise ValueError(f"unknown figure {figure!r}")


if __name__ == "__main__" and "snakemake" in globals():
    sys.stderr = open(snakemake.log[0], "w")
    main(snakemake.params.figure, dict(snakemake.input.items()), snakemake.params.options, snakemake.output.png)
