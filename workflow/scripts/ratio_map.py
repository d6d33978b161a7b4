"""CMA/PMA ratio maps of Figs 2 and 3 (analysis.tables.ratio_map)."""

import sys

from analysis.tables import Setup, grid, ratio_map

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
table = ratio_map(Setup.from_config(p.setup), grid(p.strain), grid(p.thermal_load))
table.to_csv(snakemake.output[0], index=False)
