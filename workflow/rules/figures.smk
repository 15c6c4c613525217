# The study's figures, from the tables (Fig. 2 from the one run it shows). No rule here simulates.


localrules:
    fig_vshear,
    fig_order,
    fig_profiles,
    fig_sections,
    fig_eta_force,
    fig_collapse,
    fig_eta_sk_phi,
    fig_flow_diagram,


rule fig_vshear:
    input:
        runs="results/tables/runs.nc",
    output:
        **figure_outputs("fig1_vshear", "fig1.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig1_vshear.log",
    params:
        figure="vshear",
        options=config["figures"]["timeseries"],
    script:
        "../scripts/figure.py"


rule fig_order:
    input:
        runs="results/tables/runs.nc",
    output:
        **figure_outputs("fig1_order", "fig1_order.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig1_order.log",
    params:
        figure="order",
        options=config["figures"]["timeseries"],
    script:
        "../scripts/figure.py"


rule fig_profiles:
    input:
        run_files=timeseries_runs(),
    output:
        **figure_outputs("fig1_profiles", "fig1_profiles.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig1_profiles.log",
    params:
        figure="profiles",
        options={"order_psi6": config["regimes"]["order_psi6"]},
    script:
        "../scripts/figure.py"


rule fig_sections:
    input:
        run=sections_run(),
    output:
        **figure_outputs("fig2_sections", "fig2.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig2_sections.log",
    params:
        figure="sections",
        options={},
    script:
        "../scripts/figure.py"


rule fig_eta_force:
    input:
        cells="results/tables/flows.csv",
        fits="results/fits/fits.json",
    output:
        **figure_outputs("fig3_eta_force", "fig3.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig3_eta_force.log",
    params:
        figure="eta_force",
        options={},
    script:
        "../scripts/figure.py"


rule fig_collapse:
    input:
        cells="results/tables/flows.csv",
        runs="results/tables/runs.csv",
        fits="results/fits/fits.json",
    output:
        **figure_outputs("fig4_collapse", "fig4.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig4_collapse.log",
    params:
        figure="collapse",
        options={},
    script:
        "../scripts/figure.py"


rule fig_eta_sk_phi:
    input:
        cells="results/tables/viscosity.csv",
        runs="results/tables/runs.csv",
    output:
        **figure_outputs("fig5_eta_sk_phi", "fig5a.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig5_eta_sk_phi.log",
    params:
        figure="eta_sk_phi",
        options={"study_force": config["figures"]["phi_scan_study_force"]},
    script:
        "../scripts/figure.py"


rule fig_flow_diagram:
    input:
        cells="results/tables/viscosity.csv",
        fits="results/fits/fits.json",
    output:
        **figure_outputs("fig5_flow_diagram", "fig5b.rst"),
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/figures/fig5_flow_diagram.log",
    params:
        figure="flow_diagram",
        options={},
    script:
        "../scripts/figure.py"
