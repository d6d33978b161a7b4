"""Does the simple-cubic α̃ hold in the random beds, and how does friction move them?
(analysis.report.claims.random_bed_claims, friction_claims)"""

import pandas as pd
from script_log import logged

from analysis.report.claims import friction_claims, random_bed_claims

with logged(snakemake.log[0]):
    p = snakemake.params
    claims = [random_bed_claims(pd.read_csv(snakemake.input.table), p.dem_rtol)]
    claims += [
        friction_claims(pd.read_csv(path), p.friction_rtol) for path in snakemake.input.friction
    ]
    pd.concat(claims, ignore_index=True).to_csv(snakemake.output[0], index=False)
