# Sweep over (phi, F, seed[, start]) of the sheared granular suspension: runs, tables, fits, figures.
# Usage (README.md): `snakemake --cores all`; `--configfile config/paper.yaml` for the study's grid.
from snakemake.utils import min_version, validate

min_version("8.0")


# the default config, unless one is given (`--configfile`): Snakemake would merge the two key
# by key, mixing, say, the default's `study_force` into a grid given by `force`
if not config:

    configfile: "config/config.yaml"



validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/figures.smk"


onstart:
    # Compile the engine into the Numba cache once, before the run jobs start together:
    # processes compiling the same parallel functions at once can leave a cache that crashes
    # (numba/numba#10128). About 30 s the first time, 1 s once the cache is warm.
    shell("python -m engine compile")


rule all:
    input:
        "results/tables/runs.nc",
        "results/tables/viscosity.csv",
        "results/fits/fits.json",
        "results/fits/fits.csv",
        "results/tables/ordering.csv",
        FIGURES,
