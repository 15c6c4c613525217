"""A reproduction report's tables and figures from a campaign's run files as they stand.

Mid-campaign the runs are at different times (a stage is extended run by run), so this draws
from whatever files there are, with the pipeline's own merge and figure functions and the
thresholds and figure choices of the campaign's config. Once a stage is whole, `snakemake
--cores 2 --configfile CONFIG` writes the same figures under results/.

    python reports/reproduction/draw.py CONFIG OUT_DIR CAMPAIGN_DIR [MORE_DIRS]
    # e.g. config/reproduction_dense-h0.475.yaml reports/reproduction/dense-h0.475 /work/campaign

Further directories, such as the phi scan's (config/reproduction_phi_scan.yaml), add their
runs. A run that a stage is extending
(its file removed by Snakemake) is read from its checkpoint (`python -m engine from-checkpoint`).
"""
import glob
import os
import sys
import tempfile

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from engine.analysis import figures
from engine.analysis.fits import arrest_band, fit_all, fit_each_seed, fits_table, seed_flows, shift_predictions
from engine.analysis.merge import RUN_COLUMNS_SHOWN, flow_table, merge_runs, run_cell
from engine.analysis.ordering import ordering_rates
from engine.analysis.regimes import ORDERED, Thresholds
from engine.analysis.stationarity import Criteria
from engine.simulation import write_run_from_checkpoint


def run_files(campaign: str, scratch: str) -> dict[str, str]:
    """{run file: what runs.csv calls it} of the campaign. A run that a stage is extending
    (Snakemake removed its file; its checkpoint is there) is written from its checkpoint under
    `scratch`, and named by its checkpoint."""
    name = lambda path: os.path.relpath(path, os.path.dirname(os.path.abspath(campaign)))
    files = {p: name(p) for p in glob.glob(os.path.join(campaign, "results", "runs", "*", "*.nc"))}
    for ck in glob.glob(os.path.join(campaign, "results", "checkpoints", "*", "*.npz")):
        rel = os.path.relpath(ck, os.path.join(campaign, "results", "checkpoints"))[: -len(".npz")] + ".nc"
        if not os.path.exists(os.path.join(campaign, "results", "runs", rel)):
            run_file = os.path.join(scratch, os.path.basename(campaign), rel)
            write_run_from_checkpoint(ck, run_file)
            files[run_file] = name(ck)
    return files


def main(config: str, out: str, campaigns: list[str]) -> None:
    with tempfile.TemporaryDirectory() as scratch:
        files = {}
        for c in campaigns:
            files.update(run_files(c, scratch))
        os.makedirs(out, exist_ok=True)
        with figures.small_pngs_only():      # the PNGs are the report's; PDFs stay out of git
            draw(yaml.safe_load(open(config)), dict(sorted(files.items(), key=lambda kv: kv[1])), out)


def draw(cfg: dict, files: dict[str, str], out: str) -> None:
    paths = list(files)
    cells = [run_cell(path) for path in paths]
    th, crit = Thresholds.from_config(cfg["regimes"]), Criteria.from_config(cfg["stationarity"])
    ds, runs, table = merge_runs(cells, paths, th, crit, 256.0)
    runs.assign(path=[files[p] for p in runs.path]).round(5).to_csv(
        os.path.join(out, "runs.csv"), index=False)
    table.round(5).to_csv(os.path.join(out, "viscosity.csv"), index=False)
    flows = flow_table(runs)
    flows.round(5).to_csv(os.path.join(out, "flows.csv"), index=False)
    ts = cfg["figures"]["timeseries"]
    # Fig. 1 at each force where one of its phi ran (the phi scan's F = 1e3 has none of them)
    shown = runs[np.isclose(runs.phi.to_numpy(float)[:, None], ts["phi"]).any(axis=1)]
    for force in sorted(set(shown.study_force)):
        tag = f"F{force:g}"
        figures.fig_vshear(ds, force, ts["phi"], os.path.join(out, f"fig1_vshear_{tag}"))
        figures.fig_order(ds, force, ts["phi"], os.path.join(out, f"fig1_order_{tag}"))
    # Fig. 1 of the three densest phi at each force where some ran above Fig. 1's (claim e's
    # cells at F = 1e5, nearer this reading's phi_c(F) than the study's phi)
    disordered = runs[runs.start == "disordered"]
    for force in sorted(set(disordered.study_force)):
        phis = sorted(set(disordered.phi[disordered.study_force == force]))[-3:]
        if phis[-1] > max(ts["phi"]) + 1e-9:
            tag = f"F{force:g}_densest"
            figures.fig_vshear(ds, force, phis, os.path.join(out, f"fig1_vshear_{tag}"))
            figures.fig_order(ds, force, phis, os.path.join(out, f"fig1_order_{tag}"))
    # the ordered starts' Fig. 1, at each force where one ran (claims c and g)
    ordered = runs[runs.start == "ordered"]
    for force in sorted(set(ordered.study_force)):
        phis = sorted(set(ordered.phi[ordered.study_force == force]))
        tag = f"F{force:g}_ordered_start"
        figures.fig_vshear(ds, force, phis, os.path.join(out, f"fig1_vshear_{tag}"), start="ordered")
        figures.fig_order(ds, force, phis, os.path.join(out, f"fig1_order_{tag}"), start="ordered")
    fig1 = [p for p in paths if "/disordered/" in p and "_F40000_" in p]
    figures.fig_profiles([xr.load_dataset(p) for p in fig1], th.order_psi6, os.path.join(out, "fig1_profiles_F40000"))
    s = cfg["figures"]["sections"]
    name = os.path.join(s["start"], f"phi{s['phi']:.3f}_F{s['study_force']:g}_seed{s['seed']}.nc")
    section = [p for p in paths if p.endswith(name)]
    if section:
        figures.fig_sections(xr.load_dataset(section[0]), os.path.join(out, "fig2_sections"))
    else:
        print(f"no Fig. 2: the sections' run {name} is not there yet", file=sys.stderr)
    # Fig. 2 of every disordered start that ordered (claim b: the study's ordered state from a
    # disordered start, before and after its jump; after it at the run's end state where no
    # snapshot followed the jump)
    for r in runs[(runs.start == "disordered") & (runs.regime == ORDERED)].itertuples():
        figures.fig_sections(xr.load_dataset(r.path),
                             os.path.join(out, f"fig2_sections_phi{r.phi:.3f}_F{r.study_force:g}_seed{r.seed}"))
    fits = fit_all(flows, cfg["fits"], runs)
    fits_table(fits).to_csv(os.path.join(out, "fits.csv"), index=False)
    ordering_rates(runs, cfg["regimes"].get("ordering_horizon", 8000)).round(6).to_csv(
        os.path.join(out, "ordering.csv"), index=False)
    # each seed's walls alone: how far a pair of plates moves b, phi_c and the exponents
    fit_each_seed(runs, cfg["fits"]).to_csv(os.path.join(out, "fits_per_seed.csv"), index=False)
    figures.fig_eta_force(flows, fits, os.path.join(out, "fig3_eta_force"))
    figures.fig_collapse(flows, fits["divergence"], os.path.join(out, "fig4_collapse"), seed_flows(runs),
                         fits["divergence_shifted"])
    figures.fig_eta_sk_phi(table, 100000, os.path.join(out, "fig5_eta_sk_phi_F100000"), runs)
    figures.fig_flow_diagram(table, fits["divergence"], os.path.join(out, "fig5_flow_diagram"),
                             fits["divergence_shifted"])
    if fits["divergence_shifted"]["status"] == "ok":
        # where each seed's runs stopped short of their own phi_c (predict.py's arrest band)
        seen = shift_predictions(fits["divergence_shifted"], runs)
        band = arrest_band(seen)
        figures.fig_arrest_band(seen, band, os.path.join(out, "fig_arrest_band"))
        print(f"arrest band: arrested up to {band['arrested_max_gap']:.4f} below the walls' own phi_c, "
              f"flowed from {band['flowing_min_gap']:.4f}")
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(runs[RUN_COLUMNS_SHOWN].round(3).to_string(index=False))


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
