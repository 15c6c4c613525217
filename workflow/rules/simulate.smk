# One engine run per cell. Checkpoints live outside the declared output (Snakemake deletes the
# outputs of failed jobs), so the same job after a kill resumes where it stopped.


rule simulate:
    output:
        RUN_PATTERN,
    conda:
        "../envs/sweep.yaml"
    log:
        "results/logs/simulate/{start}/phi{phi}_F{force}_seed{seed}.log",
    params:
        engine=engine_options,
        checkpoint="results/checkpoints/{start}/phi{phi}_F{force}_seed{seed}.npz",
    threads: 1
    resources:
        runtime=run_minutes,
        mem_mb=1000,
        slurm_partition=os.environ.get("GRANULAR_SLURM_PARTITION", ""),
        slurm_account=os.environ.get("GRANULAR_SLURM_ACCOUNT", ""),
    shell:
        "python -m engine run --phi {wildcards.phi} --force {wildcards.force} --seed {wildcards.seed}"
        " --start {wildcards.start} {params.engine} --threads {threads}"
        " --checkpoint {params.checkpoint} --record-failure --out {output} 2> {log}"
