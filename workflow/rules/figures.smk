# Figures: the paper's Figs 2–8, α̃(σ, T)/α, DEM validation, readings sensitivity and the
# validity map.
#
# One rule per figure so that each has its own report caption; all draw through
# ``workflow/scripts/figure.py`` with ``analysis.report.figures.FIGURES[name]``.


rule plot_fig2_force_ratio:
    input:
        ratio=f"{TABLES}/ratio_map.csv",
        validation=f"{TABLES}/validation.csv",
    output:
        png=report(
            f"{FIGURES}/fig2_force_ratio.png",
            caption="../report/fig2_force_ratio.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig2_force_ratio.svg",
    log:
        f"{LOGS}/figures/fig2_force_ratio.log",
    conda:
        ENV
    params:
        figure="fig2_force_ratio",
        options={},
    script:
        "../scripts/figure.py"


rule plot_fig3_heat_ratio:
    input:
        ratio=f"{TABLES}/ratio_map.csv",
        validation=f"{TABLES}/validation.csv",
    output:
        png=report(
            f"{FIGURES}/fig3_heat_ratio.png",
            caption="../report/fig3_heat_ratio.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig3_heat_ratio.svg",
    log:
        f"{LOGS}/figures/fig3_heat_ratio.log",
    conda:
        ENV
    params:
        figure="fig3_heat_ratio",
        options={"conductance": config["readings"]["conductance"]},
    script:
        "../scripts/figure.py"


rule plot_fig4_force_vs_strain:
    input:
        curves=f"{TABLES}/model_curves.csv",
        dem=f"{TABLES}/dem_cases.csv",
    output:
        png=report(
            f"{FIGURES}/fig4_force_vs_strain.png",
            caption="../report/fig4_force_vs_strain.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig4_force_vs_strain.svg",
    log:
        f"{LOGS}/figures/fig4_force_vs_strain.log",
    conda:
        ENV
    params:
        figure="fig4_force_vs_strain",
        options={"thermal_loads": config["curves"]["figure_thermal_loads"]},
    script:
        "../scripts/figure.py"


rule plot_fig5_force_vs_thermal_load:
    input:
        curves=f"{TABLES}/model_curves.csv",
        dem=f"{TABLES}/dem_cases.csv",
    output:
        png=report(
            f"{FIGURES}/fig5_force_vs_thermal_load.png",
            caption="../report/fig5_force_vs_thermal_load.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig5_force_vs_thermal_load.svg",
    log:
        f"{LOGS}/figures/fig5_force_vs_thermal_load.log",
    conda:
        ENV
    params:
        figure="fig5_force_vs_thermal_load",
        options={"strains": config["curves"]["figure_strains"]},
    script:
        "../scripts/figure.py"


rule plot_fig6_heat_vs_thermal_load:
    input:
        curves=f"{TABLES}/model_curves.csv",
        dem=f"{TABLES}/dem_cases.csv",
    output:
        png=report(
            f"{FIGURES}/fig6_heat_vs_thermal_load.png",
            caption="../report/fig6_heat_vs_thermal_load.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig6_heat_vs_thermal_load.svg",
    log:
        f"{LOGS}/figures/fig6_heat_vs_thermal_load.log",
    conda:
        ENV
    params:
        figure="fig6_heat_vs_thermal_load",
        options={
            "strains": config["curves"]["figure_strains"],
            "conductance": config["readings"]["conductance"],
        },
    script:
        "../scripts/figure.py"


rule plot_fig7_heat_vs_strain:
    input:
        curves=f"{TABLES}/model_curves.csv",
        dem=f"{TABLES}/dem_cases.csv",
    output:
        png=report(
            f"{FIGURES}/fig7_heat_vs_strain.png",
            caption="../report/fig7_heat_vs_strain.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig7_heat_vs_strain.svg",
    log:
        f"{LOGS}/figures/fig7_heat_vs_strain.log",
    conda:
        ENV
    params:
        figure="fig7_heat_vs_strain",
        options={
            "thermal_loads": config["curves"]["figure_thermal_loads"],
            "conductance": config["readings"]["conductance"],
        },
    script:
        "../scripts/figure.py"


rule plot_fig8_displacement:
    input:
        profiles=f"{TABLES}/displacement_profiles.csv",
        dem_particles=f"{TABLES}/dem_particles.csv",
    output:
        png=report(
            f"{FIGURES}/fig8_displacement.png",
            caption="../report/fig8_displacement.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/fig8_displacement.svg",
    log:
        f"{LOGS}/figures/fig8_displacement.log",
    conda:
        ENV
    params:
        figure="fig8_displacement",
        options={"loads": rules.displacement_profiles.params.loads},
    script:
        "../scripts/figure.py"


rule plot_alpha_tilde:
    input:
        alpha=f"{TABLES}/alpha_tilde.csv",
    output:
        png=report(
            f"{FIGURES}/alpha_tilde.png",
            caption="../report/alpha_tilde.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/alpha_tilde.svg",
    log:
        f"{LOGS}/figures/alpha_tilde.log",
    conda:
        ENV
    params:
        figure="alpha_tilde",
        options={},
    script:
        "../scripts/figure.py"


rule plot_dem_validation:
    input:
        validation=f"{TABLES}/validation.csv",
    output:
        png=report(
            f"{FIGURES}/dem_validation.png",
            caption="../report/dem_validation.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/dem_validation.svg",
    log:
        f"{LOGS}/figures/dem_validation.log",
    conda:
        ENV
    params:
        figure="dem_validation",
        options={},
    script:
        "../scripts/figure.py"


rule plot_readings_sensitivity:
    input:
        sensitivity=f"{TABLES}/readings_sensitivity.csv",
    output:
        png=report(
            f"{FIGURES}/readings_sensitivity.png",
            caption="../report/readings_sensitivity.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/readings_sensitivity.svg",
    log:
        f"{LOGS}/figures/readings_sensitivity.log",
    conda:
        ENV
    params:
        figure="readings_sensitivity",
        options={},
    script:
        "../scripts/figure.py"


rule plot_validity_map:
    input:
        ratio=f"{TABLES}/ratio_map.csv",
    output:
        png=report(
            f"{FIGURES}/validity_map.png",
            caption="../report/validity_map.rst",
            category="Figures",
        ),
        svg=f"{FIGURES}/validity_map.svg",
    log:
        f"{LOGS}/figures/validity_map.log",
    conda:
        ENV
    params:
        figure="validity_map",
        options={},
    script:
        "../scripts/figure.py"
