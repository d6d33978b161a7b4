"""Draw one figure (analysis.report.figures.FIGURES[name]) from its input tables; PNG and SVG."""

import pandas as pd
from script_log import logged

from analysis.report import figures as plots

with logged(snakemake.log[0]):
    tables = {name: pd.read_csv(path) for name, path in snakemake.input.items()}
    fig = plots.FIGURES[snakemake.params.figure](**tables, **snakemake.params.options)
    plots.save(fig, snakemake.output.png, snakemake.output.svg)
