# Merge runs into tables, classify regimes, fit power laws. Cheap: run on the submitting node.


localrules:
    merge,
    fit,
    ordering,


rule merge:
    input:
        run_files(),
    output:
        runs="results/tables/runs.nc",
        run_table="results/tables/runs.csv",
        cells=report("results/tables/viscosity.csv", caption="../report/viscosity.rst", category="Tables"),
        flows=report("results/tables/flows.csv", caption="../report/flows.rst", category="Tables"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/merge.log",
    params:
        cells=grid_cells(),
        regimes=config["regimes"],
        stationarity=config["stationarity"],
        plate_area=PLATE_AREA,
    script:
        "../scripts/merge.py"


rule fit:
    input:
        flows="results/tables/flows.csv",
        runs="results/tables/runs.csv",
    output:
        json="results/fits/fits.json",
        table=report("results/fits/fits.csv", caption="../report/fits.rst", category="Tables"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/fit.log",
    params:
        fits=config["fits"],
    script:
        "../scripts/fit.py"


rule ordering:
    input:
        runs="results/tables/runs.csv",
    output:
        report("results/tables/ordering.csv", caption="../report/ordering.rst", category="Tables"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/ordering.log",
    params:
        horizon=config["regimes"].get("ordering_horizon", 8000),
    script:
        "../scripts/ordering.py"
