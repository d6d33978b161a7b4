"""Aggregate the DEM records into per-case and per-particle tables."""

from script_log import logged

from analysis.report.dem_tables import dem_tables, read_batches

with logged(snakemake.log[0]):
    cases, particles = dem_tables(read_batches(snakemake.input))
    cases.to_csv(snakemake.output.cases, index=False)
    particles.to_csv(snakemake.output.particles, index=False)
