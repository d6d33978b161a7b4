# Model tables: curves, ratio maps, profiles, α̃, readings sensitivity, claims, the
# effect of temperature-dependent properties and of plastic (Thornton) contacts.

#: The temperature-dependent material of the claims_tdep and material_effect tables.
TDEP_MATERIAL = "304ss-t"


rule model_curves:
    output:
        report(
            f"{TABLES}/model_curves.csv",
            caption="../report/table_model_curves.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/model_curves.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        strain=config["curves"]["strain"],
        thermal_load=config["curves"]["thermal_load"],
        figure_thermal_loads=config["curves"]["figure_thermal_loads"],
        figure_strains=config["curves"]["figure_strains"],
    script:
        "../scripts/model_curves.py"


rule ratio_map:
    output:
        report(
            f"{TABLES}/ratio_map.csv",
            caption="../report/table_ratio_map.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/ratio_map.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        strain=config["map"]["strain"],
        thermal_load=config["map"]["thermal_load"],
    script:
        "../scripts/ratio_map.py"


rule displacement_profiles:
    output:
        report(
            f"{TABLES}/displacement_profiles.csv",
            caption="../report/table_displacement_profiles.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/displacement_profiles.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        loads=profile_loads(),
    script:
        "../scripts/displacement_profiles.py"


rule alpha_tilde:
    output:
        report(
            f"{TABLES}/alpha_tilde.csv",
            caption="../report/table_alpha_tilde.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/alpha_tilde.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        strain=config["curves"]["strain"],
        thermal_loads=config["curves"]["alpha_tilde_thermal_loads"],
    script:
        "../scripts/alpha_tilde.py"


rule readings_sensitivity:
    output:
        report(
            f"{TABLES}/readings_sensitivity.csv",
            caption="../report/table_readings_sensitivity.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/readings_sensitivity.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        loads=config["sensitivity_loads"],
    script:
        "../scripts/readings_sensitivity.py"


rule claims:
    output:
        claims=report(
            f"{TABLES}/claims.csv",
            caption="../report/table_claims.rst",
            category="Claims",
        ),
        by_readings=report(
            f"{TABLES}/claims_by_readings.csv",
            caption="../report/table_claims_by_readings.rst",
            category="Claims",
        ),
        markdown=f"{TABLES}/claims_by_readings.md",
    log:
        f"{LOGS}/claims.log",
    # the longest jobs without inputs: start them first (docs/pipeline.md)
    priority: 10
    conda:
        ENV
    params:
        setup=setup_params(),
        curves=config["curves"],
        map=config["map"],
    script:
        "../scripts/claims.py"


rule claims_tdep:
    output:
        report(
            f"{TABLES}/claims_tdep.csv",
            caption="../report/table_claims_tdep.rst",
            category="Claims",
        ),
    log:
        f"{LOGS}/claims_tdep.log",
    # the longest jobs without inputs: start them first (docs/pipeline.md)
    priority: 10
    conda:
        ENV
    params:
        setup=setup_params(),
        curves=config["curves"],
        map=config["map"],
        tdep_material=TDEP_MATERIAL,
    script:
        "../scripts/claims_tdep.py"


rule material_effect:
    output:
        report(
            f"{TABLES}/material_effect.csv",
            caption="../report/table_material_effect.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/material_effect.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        strains=config["curves"]["figure_strains"],
        thermal_loads=config["curves"]["figure_thermal_loads"],
        tdep_material=TDEP_MATERIAL,
    script:
        "../scripts/material_effect.py"


rule normal_law_effect:
    output:
        report(
            f"{TABLES}/normal_law_effect.csv",
            caption="../report/table_normal_law_effect.rst",
            category="Tables",
        ),
    log:
        f"{LOGS}/normal_law_effect.log",
    conda:
        ENV
    params:
        setup=setup_params(),
        strains=config["curves"]["figure_strains"],
        thermal_loads=config["curves"]["figure_thermal_loads"],
    script:
        "../scripts/normal_law_effect.py"
