"""The table of every generated random packing: structure and contact-force distribution."""

import json

from script_log import logged

from analysis.report.random_beds import packing_table

with logged(snakemake.log[0]):
    records = []
    for path in snakemake.input:
        with open(path) as f:
            records.append(json.load(f))
    packing_table(records).to_csv(snakemake.output[0], index=False)
