"""Effect of every alternative paper reading (analysis.report.tables.readings_sensitivity)."""

from script_log import logged

from analysis.models.solve import Setup
from analysis.report.tables import readings_sensitivity

with logged(snakemake.log[0]):
    p = snakemake.params
    table = readings_sensitivity(Setup.from_config(p.setup), [tuple(load) for load in p.loads])
    table.to_csv(snakemake.output[0], index=False)
