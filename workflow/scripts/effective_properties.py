"""The tidy effective-properties table of the chain and every random packing."""

from script_log import json_inputs, logged

from analysis.report.random_beds import effective_properties_table

with logged(snakemake.log[0]):
    effective_properties_table(json_inputs(snakemake.input)).to_csv(
        snakemake.output[0], index=False
    )
