"""Fig. 1 and Fig. 2 of a screening's runs: the few long runs of one reading at one force
(run files, or checkpoints of runs stopped or in progress), merged as the pipeline merges a
sweep, with the thresholds of CONFIG.

    python reports/reproduction/draw_runs.py CONFIG OUT_DIR RUN.nc|CHECKPOINT.npz ...
    # e.g. config/reproduction.yaml reports/screening_F4e4_t200/ap1.25 reports/screening_F4e4_t200/ap1.25_state/*.npz

Writes runs.csv (one row per run, as `python -m engine summarise`), fig1_vshear.png and
fig1_order.png (every phi, every seed), fig1_profiles.png (the runs that flow), and fig2_sections_<run>.png of each
run that ordered and of each disordered run at the densest phi that flows (the sections at
the run's end state).
"""
import os
import sys
import tempfile

import pandas as pd
import xarray as xr
import yaml

from engine.analysis import figures
from engine.analysis.merge import merge_runs, run_cell
from engine.analysis.regimes import DISORDERED, ORDERED, Thresholds
from engine.analysis.stationarity import Criteria
from engine.simulation import write_run_from_checkpoint


def main(config: str, out: str, sources: list[str]) -> None:
    cfg = yaml.safe_load(open(config))
    th, crit = Thresholds.from_config(cfg["regimes"]), Criteria.from_config(cfg["stationarity"])
    os.makedirs(out, exist_ok=True)
    # the PNGs are the report's; PDFs stay out of git
    with tempfile.TemporaryDirectory() as scratch, figures.small_pngs_only():
        paths = []
        for source in sources:      # a checkpoint is written out as the run stands there
            if source.endswith(".npz"):
                path = os.path.join(scratch, os.path.basename(source)[: -len(".npz")] + ".nc")
                write_run_from_checkpoint(source, path)
            else:
                path = source
            paths.append(path)
        with xr.open_dataset(paths[0]) as first:
            plate_area = first.attrs["lx"] * first.attrs["ly"]      # merge_runs refuses runs of other boxes
        ds, runs, _ = merge_runs([run_cell(p) for p in paths], paths, th, crit, plate_area)
        names = dict(zip(paths, sources))
        runs.assign(path=[os.path.basename(names[p]) for p in runs.path]).round(5).to_csv(
            os.path.join(out, "runs.csv"), index=False)
        force = float(runs.study_force.iloc[0])
        phis = sorted(set(runs.phi))
        figures.fig_vshear(ds, force, phis, os.path.join(out, "fig1_vshear"))
        figures.fig_order(ds, force, phis, os.path.join(out, "fig1_order"))
        flowing = runs[runs.regime.isin([DISORDERED, ORDERED])]
        if not flowing.empty:
            figures.fig_profiles([xr.load_dataset(p) for p in flowing.path], th.order_psi6,
                                 os.path.join(out, "fig1_profiles"))
        densest = flowing.phi.max()
        shown = flowing[(flowing.regime == ORDERED) | (flowing.phi == densest)]
        for r in shown.itertuples():
            figures.fig_sections(xr.load_dataset(r.path),
                                 os.path.join(out, f"fig2_sections_phi{r.phi:.3f}_seed{r.seed}"))
    with pd.option_context("display.width", 200):
        print(runs[["phi", "seed", "regime", "t_end", "t_transition", "v_shear_before", "v_shear_mean",
                    "psi6_after", "S_peak_after"]].round(4).to_string(index=False))


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
