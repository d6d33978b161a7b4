"""Aggregate the DEM results into per-case and per-particle tables."""

import json
import sys
from pathlib import Path

from analysis.tables import dem_tables

sys.stderr = open(snakemake.log[0], "w")
cases, particles = dem_tables(json.loads(Path(p).read_text()) for p in snakemake.input)
cases.to_csv(snakemake.output.cases, index=False)
particles.to_csv(snakemake.output.particles, index=False)
