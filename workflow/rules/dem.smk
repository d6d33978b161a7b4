# DEM cases: run them in batches (one job per batch of one engine), aggregate, validate.
#
# A batch job runs its cases one after the other in one process (analysis.dem.batch): one
# directory and record.json per case, a case whose record already holds it is kept, so an
# interrupted run resumes per case. `dem.batch` sets the cases per job. A case's MPI ranks
# (dem.np > 1) are SLURM tasks: the job asks for tasks=np with mpi="srun" and
# analysis.dem.cluster starts each case with srun inside it; memory and wall time come
# from the cases' sizes.


rule dem_batch:
    output:
        f"{DEM_DIR}/{{engine}}/batch{{batch}}.json",
    log:
        f"{LOGS}/dem/{{engine}}/batch{{batch}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/dem/{{engine}}/batch{{batch}}.tsv"
    conda:
        ENV
    threads: config["dem"]["np"]
    resources:
        **mpi_resources(config["dem"]["np"]),
        mem_mb=lambda wc: dem_batch_resources(wc)["mem_mb"],
        runtime=lambda wc: dem_batch_resources(wc)["runtime"],
    params:
        cases=batch_cases,
    script:
        "../scripts/dem_batch.py"


rule dem_tables:
    input:
        dem_results(),
    output:
        cases=report(
            f"{TABLES}/dem_cases.csv",
            caption="../report/table_dem_cases.rst",
            category="Tables",
        ),
        particles=report(
            f"{TABLES}/dem_particles.csv",
            caption="../report/table_dem_particles.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/dem_tables.log",
    conda:
        ENV
    script:
        "../scripts/dem_tables.py"


rule dem_validation:
    input:
        cases=f"{TABLES}/dem_cases.csv",
        particles=f"{TABLES}/dem_particles.csv",
    output:
        report(
            f"{TABLES}/validation.csv",
            caption="../report/table_validation.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/dem_validation.log",
    conda:
        ENV
    params:
        readings=config["readings"],
        tolerance=config["dem"]["validation"]["tolerance"],
        on_failure=config["dem"]["validation"]["on_failure"],
    script:
        "../scripts/dem_validation.py"


rule cross_engine:
    input:
        f"{TABLES}/dem_cases.csv",
    output:
        report(
            f"{TABLES}/cross_engine.csv",
            caption="../report/table_cross_engine.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/cross_engine.log",
    conda:
        ENV
    script:
        "../scripts/cross_engine.py"
