"""Model curves of Figs 4–7 (analysis.report.tables.model_curves)."""

from script_log import logged

from analysis.models.solve import Setup
from analysis.report.tables import grid, model_curves

with logged(snakemake.log[0]):
    p = snakemake.params
    table = model_curves(
        Setup.from_config(p.setup),
        grid(p.strain),
        grid(p.thermal_load),
        p.figure_thermal_loads,
        p.figure_strains,
    )
    table.to_csv(snakemake.output[0], index=False)
