# DEM cases: write each case's input, run the engine, parse, aggregate and validate.
#
# The three per-case rules share the group ``dem`` so that a cluster run submits the
# cases of a connected group together (profiles/slurm sets how many per job).
#
# A case's MPI ranks (dem.np > 1) are SLURM tasks: ``dem_run`` then asks for ``tasks=np``
# with ``mpi="srun"`` (one CPU each), is a job of its own (out of the group, whose
# parallel members would add up their tasks) and ``analysis.dem.cluster`` starts the
# engine with srun inside it; memory and wall time come from the case's size.

from analysis.dem.cluster import case_resources, mpi_resources


def dem_run_resources(wildcards):
    """``mem_mb`` and ``runtime`` of one case from its particles, step limit and ranks."""
    case = lattice_case(wildcards.engine, case_params(wildcards))
    return case_resources(case, config["dem"]["np"])


rule dem_write:
    output:
        f"{DEM_DIR}/{{engine}}/{{case}}/case.json",
    log:
        f"{LOGS}/dem/{{engine}}/{{case}}/write.log",
    group:
        "dem"
    conda:
        ENV
    params:
        case=case_params,
    script:
        "../scripts/dem_write.py"


rule dem_run:
    input:
        f"{DEM_DIR}/{{engine}}/{{case}}/case.json",
    output:
        touch(f"{DEM_DIR}/{{engine}}/{{case}}/run.done"),
    log:
        f"{LOGS}/dem/{{engine}}/{{case}}/run.log",
    benchmark:
        f"{RESULTS}/benchmarks/dem/{{engine}}/{{case}}.tsv"
    group:
        "dem" if config["dem"]["np"] == 1 else None
    conda:
        ENV
    threads: config["dem"]["np"]
    resources:
        **mpi_resources(config["dem"]["np"]),
        mem_mb=lambda wc: dem_run_resources(wc)["mem_mb"],
        runtime=lambda wc: dem_run_resources(wc)["runtime"],
    script:
        "../scripts/dem_run.py"


rule dem_parse:
    input:
        case=f"{DEM_DIR}/{{engine}}/{{case}}/case.json",
        done=f"{DEM_DIR}/{{engine}}/{{case}}/run.done",
    output:
        f"{DEM_DIR}/{{engine}}/{{case}}/record.json",
    log:
        f"{LOGS}/dem/{{engine}}/{{case}}/parse.log",
    group:
        "dem"
    conda:
        ENV
    script:
        "../scripts/dem_parse.py"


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
