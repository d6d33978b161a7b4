"""α̃(σ, T)/α by Eqs 22 and 23 (analysis.report.tables.alpha_tilde_table)."""

from script_log import logged

from analysis.models.solve import Setup
from analysis.report.tables import alpha_tilde_table, grid

with logged(snakemake.log[0]):
    p = snakemake.params
    table = alpha_tilde_table(Setup.from_config(p.setup), grid(p.strain), p.thermal_loads)
    table.to_csv(snakemake.output[0], index=False)
