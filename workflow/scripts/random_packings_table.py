"""The table of every generated random packing: structure and contact-force distribution."""

from script_log import json_inputs, logged

from analysis.report.random_beds import packing_table

with logged(snakemake.log[0]):
    packing_table(json_inputs(snakemake.input)).to_csv(snakemake.output[0], index=False)
