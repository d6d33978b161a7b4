"""Draw every figure (analysis.report.figures.FIGURES) from its input tables; PNG and SVG."""

import pandas as pd
from script_log import logged

from analysis.report import figures as plots

with logged(snakemake.log[0]):
    tables = {name: pd.read_csv(path) for name, path in snakemake.input.items()}
    for name, spec in snakemake.params.figures.items():
        args = {arg: tables[table] for arg, table in spec["tables"].items()}
        fig = plots.FIGURES[name](**args, **spec["options"])
        plots.save(fig, snakemake.output[f"{name}_png"], snakemake.output[f"{name}_svg"])
