"""LAMMPS vs LIGGGHTS vs the PMA under each engine's own conductance law."""

import pandas as pd
from script_log import logged

from analysis.report.crossengine import compare_engines

with logged(snakemake.log[0]):
    compare_engines(pd.read_csv(snakemake.input[0])).to_csv(snakemake.output[0], index=False)
