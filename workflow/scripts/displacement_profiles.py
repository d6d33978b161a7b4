"""Displacement profiles of Fig 8 (analysis.report.tables.displacement_profiles)."""

from script_log import logged

from analysis.models.solve import Setup
from analysis.report.tables import displacement_profiles

with logged(snakemake.log[0]):
    p = snakemake.params
    table = displacement_profiles(Setup.from_config(p.setup), [tuple(load) for load in p.loads])
    table.to_csv(snakemake.output[0], index=False)
