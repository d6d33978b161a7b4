# Figures: the paper's Figs 2–8, α̃(σ, T)/α, DEM validation, readings sensitivity and the
# validity map.
#
# One job draws them all (``workflow/scripts/figures.py`` with
# ``analysis.report.figures.FIGURES``): the plotting libraries are imported once instead of
# once per figure. Each figure keeps its own report caption (``workflow/report/<name>.rst``).


rule figures:
    input:
        **{
            table: f"{TABLES}/{table}.csv"
            for spec in FIGURE_SPECS.values()
            for table in spec["tables"].values()
        },
    output:
        **figure_outputs(),
    log:
        f"{LOGS}/figures.log",
    conda:
        ENV
    params:
        figures=FIGURE_SPECS,
    script:
        "../scripts/figures.py"
