"""Displacement profiles of Fig 8 (analysis.tables.displacement_profiles)."""

import sys

from analysis.tables import Setup, displacement_profiles

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
table = displacement_profiles(Setup.from_config(p.setup), [tuple(load) for load in p.loads])
table.to_csv(snakemake.output[0], index=False)
