# Grid expansion and file naming: a run file's name is its cell.
import itertools


wildcard_constraints:
    start="disordered|ordered",
    phi=r"[0-9]+\.[0-9]{3}",
    force=r"[0-9]+",
    seed=r"[0-9]+",


def fmt_phi(phi):
    return f"{float(phi):.3f}"


def fmt_force(force):
    return f"{float(force):.0f}"


RUN_PATTERN = "results/runs/{start}/phi{phi}_F{force}_seed{seed}.nc"


def grid_cells():
    """Every (start, phi, force, seed) of the config, as dicts of formatted wildcards."""
    g = config["grid"]
    cells = []
    for phi, force, seed in itertools.product(g["phi"], g["force"], g["seeds"]):
        cells.append(dict(start="disordered", phi=fmt_phi(phi), force=fmt_force(force), seed=str(seed)))
    o = g.get("ordered_starts") or {}
    for phi, force, seed in itertools.product(o.get("phi", []), o.get("force", []), g["seeds"]):
        cells.append(dict(start="ordered", phi=fmt_phi(phi), force=fmt_force(force), seed=str(seed)))
    return cells


def run_files():
    return [RUN_PATTERN.format(**c) for c in grid_cells()]


def engine_options(wildcards):
    """The config's engine section as command-line options (validated by the schema)."""
    opts = []
    for key, value in config["engine"].items():
        flag = "--{}".format(key.replace("_", "-"))
        values = value if isinstance(value, list) else [value]
        opts.append(" ".join([flag, *map(str, values)]))
    return " ".join(opts)


def run_minutes(wildcards):
    """Runtime request for the cluster: steps x grains at a conservative 2e6 grain-steps/s, plus 5 min."""
    e = config["engine"]
    lx, ly, lz = e.get("lx", 16.0), e.get("ly", 16.0), e.get("lz", 8.0)
    n = float(wildcards.phi) * lx * ly * lz / 0.5236
    steps = e.get("t_max", 10.0) / e.get("dt", 1e-4)
    return int(5 + steps * n / 2e6 / 60)


# ----- figures
FIG = "results/figures/{name}.{ext}"
FIGURE_NAMES = ["fig1_vshear", "fig2_sections", "fig3_eta_force", "fig4_collapse", "fig5_eta_sk_phi",
                "fig5_flow_diagram"]
FIGURES = expand(FIG, name=FIGURE_NAMES, ext=["png", "pdf"])


def figure_outputs(name, caption):
    return dict(
        png=report(f"results/figures/{name}.png", caption=f"../report/{caption}", category="Figures"),
        pdf=f"results/figures/{name}.pdf",
    )


def sections_run():
    s = config["figures"]["sections"]
    return RUN_PATTERN.format(start=s["start"], phi=fmt_phi(s["phi"]), force=fmt_force(s["force"]), seed=s["seed"])
