"""How the random beds' heating paths went (analysis.report.random_beds.rearrangement_table)."""

import pandas as pd
from script_log import logged

from analysis.report.random_beds import rearrangement_table

with logged(snakemake.log[0]):
    table = pd.read_csv(snakemake.input[0])
    rearrangement_table(table).to_csv(snakemake.output[0], index=False)
