"""The tidy table of the friction study (analysis.report.friction.friction_table)."""

from script_log import json_inputs, logged

from analysis.report.friction import friction_table

with logged(snakemake.log[0]):
    friction_table(json_inputs(snakemake.input)).to_csv(snakemake.output[0], index=False)
