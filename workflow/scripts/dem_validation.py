"""DEM against the PMA (and the continuum models) at every case, judged against the
validation tolerance: a miss fails the job (on_failure: fail) or is a flagged row."""

import pandas as pd
from script_log import logged

from analysis.readings import Readings
from analysis.report.dem_tables import dem_validation, judge_validation

with logged(snakemake.log[0]):
    p = snakemake.params
    cases, particles = pd.read_csv(snakemake.input.cases), pd.read_csv(snakemake.input.particles)
    table = dem_validation(cases, particles, Readings(**p.readings))
    judge_validation(table, float(p.tolerance), p.on_failure).to_csv(
        snakemake.output[0], index=False
    )
