"""CMA/PMA ratio maps of Figs 2 and 3 (analysis.report.tables.ratio_map)."""

from script_log import logged

from analysis.models.solve import Setup
from analysis.report.tables import grid, ratio_map

with logged(snakemake.log[0]):
    p = snakemake.params
    table = ratio_map(Setup.from_config(p.setup), grid(p.strain), grid(p.thermal_load))
    table.to_csv(snakemake.output[0], index=False)
