"""DEM against the PMA (and the continuum models) at every case."""

import sys

import pandas as pd

from analysis.readings import Readings
from analysis.tables import dem_validation

sys.stderr = open(snakemake.log[0], "w")
cases, particles = pd.read_csv(snakemake.input.cases), pd.read_csv(snakemake.input.particles)
table = dem_validation(cases, particles, Readings(**snakemake.params.readings))
table.to_csv(snakemake.output[0], index=False)
