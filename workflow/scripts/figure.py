"""Draw one figure (analysis.plots.FIGURES[name]) from its input tables; PNG and SVG."""

import sys

import pandas as pd

from analysis import plots

sys.stderr = open(snakemake.log[0], "w")
tables = {name: pd.read_csv(path) for name, path in snakemake.input.items()}
fig = plots.FIGURES[snakemake.params.figure](**tables, **snakemake.params.options)
plots.save(fig, snakemake.output.png, snakemake.output.svg)
