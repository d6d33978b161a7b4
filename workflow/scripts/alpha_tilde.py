"""α̃(σ, T)/α by Eqs 22 and 23 (analysis.tables.alpha_tilde_table)."""

import sys

from analysis.tables import Setup, alpha_tilde_table, grid

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
table = alpha_tilde_table(Setup.from_config(p.setup), grid(p.strain), p.thermal_loads)
table.to_csv(snakemake.output[0], index=False)
