"""Aggregate the DEM results into per-case and per-particle tables."""

import json
from pathlib import Path

from script_log import logged

from analysis.report.tables import dem_tables

with logged(snakemake.log[0]):
    cases, particles = dem_tables(json.loads(Path(p).read_text()) for p in snakemake.input)
    cases.to_csv(snakemake.output.cases, index=False)
    particles.to_csv(snakemake.output.particles, index=False)
