# Random consolidated packings beside the simple-cubic chain: packings (one per (n, seed)
# and state σ) → effective properties at every state (σ, T), by the network solver and, for
# the random.dem subset, by each DEM engine → the tidy table and its claims (config key random;
# analysis.report.random_beds). The figure is drawn by the figures rule (random_beds).


# The DEM measurement of the random.dem states is the longest job of the main run: its
# packings and it are scheduled first so that it overlaps the model jobs.
rule random_packing:
    output:
        data=random_data_files(),
        stats=f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/packings.json",
    log:
        f"{LOGS}/random_packing/n{{n}}_seed{{seed}}.log",
    priority: 10
    conda:
        ENV
    resources:
        **random_resources("packing"),
    params:
        **random_bed_params(),
        labels=random_stress_labels(),
        stresses=config["random"]["stresses"],
    script:
        "../scripts/random_packing.py"


rule random_properties:
    input:
        data=random_data_files(),
    output:
        f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/properties.json",
    log:
        f"{LOGS}/random_properties/n{{n}}_seed{{seed}}.log",
    conda:
        ENV
    resources:
        **random_resources("properties"),
    params:
        **random_bed_params(),
        **random_state_params(),
        box_expansion=random_box_expansion(),
    script:
        "../scripts/random_properties.py"


rule random_dem:
    input:
        data=random_subset_data("dem"),
    output:
        record=f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/{{engine}}.json",
        cases=directory(f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/{{engine}}"),
    log:
        f"{LOGS}/random_dem/n{{n}}_seed{{seed}}_{{engine}}.log",
    priority: 10
    conda:
        ENV
    resources:
        **random_resources(),
    params:
        **random_bed_params(),
        **random_measure_params(),
        box_expansion=random_box_expansion(),
        dem=random_dem_params,
    script:
        "../scripts/random_dem.py"


rule random_friction:
    input:
        data=random_subset_data("friction"),
    output:
        record=f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/friction.json",
        cases=directory(f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/friction"),
    log:
        f"{LOGS}/random_friction/n{{n}}_seed{{seed}}.log",
    priority: 10
    conda:
        ENV
    resources:
        **random_resources("friction"),
    params:
        **random_bed_params(),
        t_ref=float(config["t_ref"]),
        friction=random_friction_params(),
    script:
        "../scripts/random_friction.py"


rule friction_table:
    input:
        random_friction_files(),
    output:
        report(
            f"{TABLES}/friction_effect.csv",
            caption="../report/table_friction_effect.rst",
            category="Random packings",
        ),
    log:
        f"{LOGS}/friction_table.log",
    conda:
        ENV
    script:
        "../scripts/friction_table.py"


rule random_packings_table:
    input:
        random_bed_files("packings.json"),
    output:
        report(
            f"{TABLES}/random_packings.csv",
            caption="../report/table_random_packings.rst",
            category="Random packings",
        ),
    log:
        f"{LOGS}/random_packings_table.log",
    conda:
        ENV
    script:
        "../scripts/random_packings_table.py"


rule sc_properties:
    output:
        f"{RANDOM_DIR}/sc/properties.json",
    log:
        f"{LOGS}/sc_properties.log",
    conda:
        ENV
    params:
        **random_state_params(),
        n_particles=config["n_particles"],
        radius=config["radius"],
        material=config["material"],
    script:
        "../scripts/sc_properties.py"


rule effective_properties:
    input:
        f"{RANDOM_DIR}/sc/properties.json",
        random_bed_files("properties.json"),
        random_dem_files(),
    output:
        report(
            f"{TABLES}/effective_properties.csv",
            caption="../report/table_effective_properties.rst",
            category="Random packings",
        ),
    log:
        f"{LOGS}/effective_properties.log",
    conda:
        ENV
    script:
        "../scripts/effective_properties.py"


rule claims_random:
    input:
        table=f"{TABLES}/effective_properties.csv",
        friction=[f"{TABLES}/friction_effect.csv"] if random_friction_files() else [],
    output:
        report(
            f"{TABLES}/claims_random.csv",
            caption="../report/table_claims_random.rst",
            category="Random packings",
        ),
    log:
        f"{LOGS}/claims_random.log",
    conda:
        ENV
    params:
        dem_rtol=float(config["random"]["dem"]["rtol"]),
        friction_rtol=float(config["random"]["friction"]["rtol"]),
    script:
        "../scripts/claims_random.py"


rule rearrangements_table:
    input:
        f"{TABLES}/effective_properties.csv",
    output:
        report(
            f"{TABLES}/rearrangements.csv",
            caption="../report/table_rearrangements.rst",
            category="Random packings",
        ),
    log:
        f"{LOGS}/rearrangements_table.log",
    conda:
        ENV
    script:
        "../scripts/rearrangements_table.py"
