# Grid expansion and file naming: a run file's name is its cell.
import itertools
import os


wildcard_constraints:
    start="disordered|ordered",
    phi=r"[0-9]+\.[0-9]{3}",
    force=r"[0-9]+(\.[0-9]+)?",
    seed=r"[0-9]+",


STUDY_PLATE_AREA = 16.0 * 16.0  # the study's F values are forces on its 16 x 16 plate
PLATE_AREA = config["engine"].get("lx", 16.0) * config["engine"].get("ly", 16.0)


def fmt_phi(phi):
    return f"{float(phi):.3f}"


def fmt_force(force):
    """F in the file name: decimal, at most 4 decimals, no trailing zeros (218.75, 40000)."""
    text = f"{float(force):.4f}".rstrip("0").rstrip(".")
    return text or "0"


def box_forces(section):
    """The forces on this box's plate of a grid section, from whichever of `force` (on this
    box's plate), `stress` (F / (lx ly)) or `study_force` (on the study's 16 x 16 plate at
    the same stress) it gives (the schema allows one)."""
    if "stress" in section:
        return [s * PLATE_AREA for s in section["stress"]]
    if "study_force" in section:
        return [f * PLATE_AREA / STUDY_PLATE_AREA for f in section["study_force"]]
    return list(section.get("force", []))


def study_to_box(study_force):
    return fmt_force(study_force * PLATE_AREA / STUDY_PLATE_AREA)


RUN_PATTERN = "results/runs/{start}/phi{phi}_F{force}_seed{seed}.nc"


def grid_cells():
    """Every (start, phi, force, seed) of the config, as dicts of formatted wildcards: the
    grid's, its ordered starts' and its extra seeds'."""
    g = config["grid"]
    cells = []
    for phi, force, seed in itertools.product(g["phi"], box_forces(g), g["seeds"]):
        cells.append(dict(start="disordered", phi=fmt_phi(phi), force=fmt_force(force), seed=str(seed)))
    o = g.get("ordered_starts") or {}
    for phi, force, seed in itertools.product(o.get("phi", []), box_forces(o), g["seeds"]):
        cells.append(dict(start="ordered", phi=fmt_phi(phi), force=fmt_force(force), seed=str(seed)))
    for extra in g.get("extra_seeds", []):
        for phi, force, seed in itertools.product(extra["phi"], box_forces(extra), extra["seeds"]):
            cell = dict(start=extra.get("start", "disordered"), phi=fmt_phi(phi), force=fmt_force(force), seed=str(seed))
            if cell not in cells:
                cells.append(cell)
    return cells


def run_files():
    return [RUN_PATTERN.format(**c) for c in grid_cells()]


def engine_options(wildcards):
    """The config's engine section as command-line options (validated by the schema), and the
    early stop of arrested runs from the regimes section (arrested: |v_shear| < jam_velocity)."""
    r = config["regimes"]
    settings = {**config["engine"], "arrest_time": r["arrest_time"], "arrest_velocity": r["jam_velocity"],
                "arrest_kinetic_energy": r["arrest_kinetic_energy"]}
    opts = []
    for key, value in settings.items():
        flag = "--{}".format(key.replace("_", "-"))
        values = value if isinstance(value, list) else [value]
        opts.append(" ".join([flag, *map(str, values)]))
    return " ".join(opts)


# grain-steps per second assumed for a cluster's time limit: a third of the 1.2-1.4e7 one
# thread gives in the study's box here (bench/README.md); a run that overruns is resubmitted
# and resumes from its checkpoint
CLUSTER_GRAIN_STEPS_PER_SECOND = 4e6


def run_minutes(wildcards):
    """Time limit of one run on a cluster [min]: its steps x grains at CLUSTER_GRAIN_STEPS_PER_SECOND,
    plus 5 min for the start and the output."""
    e = config["engine"]
    lx, ly, lz = e.get("lx", 16.0), e.get("ly", 16.0), e.get("lz", 8.0)
    n = float(wildcards.phi) * lx * ly * lz / 0.5236
    steps = e.get("t_max", 10.0) / e.get("dt", 1e-4)
    return int(5 + steps * n / CLUSTER_GRAIN_STEPS_PER_SECOND / 60)


# ----- figures
FIG = "results/figures/{name}.{ext}"
FIGURE_NAMES = ["fig1_vshear", "fig1_order", "fig1_profiles", "fig2_sections", "fig3_eta_force", "fig4_collapse", "fig5_eta_sk_phi",
                "fig5_flow_diagram"]
FIGURES = expand(FIG, name=FIGURE_NAMES, ext=["png", "pdf"])


def figure_outputs(name, caption):
    return dict(
        png=report(f"results/figures/{name}.png", caption=f"../report/{caption}", category="Figures"),
        pdf=f"results/figures/{name}.pdf",
    )


def timeseries_runs():
    """The run files of Fig. 1's cells (disordered starts, every seed), in phi then seed order."""
    t = config["figures"]["timeseries"]
    force = study_to_box(t["study_force"])
    return [RUN_PATTERN.format(start="disordered", phi=fmt_phi(phi), force=force, seed=seed)
            for phi in t["phi"] for seed in config["grid"]["seeds"]]


def sections_run():
    s = config["figures"]["sections"]
    return RUN_PATTERN.format(start=s["start"], phi=fmt_phi(s["phi"]), force=study_to_box(s["study_force"]),
                              seed=s["seed"])
