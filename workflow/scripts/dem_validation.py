"""DEM against the PMA (and the continuum models) at every case."""

import pandas as pd
from script_log import logged

from analysis.readings import Readings
from analysis.report.dem_tables import dem_validation

with logged(snakemake.log[0]):
    cases, particles = pd.read_csv(snakemake.input.cases), pd.read_csv(snakemake.input.particles)
    table = dem_validation(cases, particles, Readings(**snakemake.params.readings))
    table.to_csv(snakemake.output[0], index=False)
