"""Does the simple-cubic α̃ hold in the random beds? (analysis.report.claims.random_bed_claims)"""

import pandas as pd
from script_log import logged

from analysis.report.claims import random_bed_claims

with logged(snakemake.log[0]):
    table = pd.read_csv(snakemake.input[0])
    random_bed_claims(table, snakemake.params.dem_rtol).to_csv(snakemake.output[0], index=False)
