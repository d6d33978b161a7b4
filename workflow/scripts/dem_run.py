"""Run one DEM case to its steady state (raises, and so fails the job, if it does not)."""

from pathlib import Path

from script_log import logged

from analysis.dem.api import run_case

with logged(snakemake.log[0]):
    run_case(Path(snakemake.input[0]).parent, np=snakemake.threads)
