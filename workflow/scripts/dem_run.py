"""Run one DEM case to its steady state (raises, and so fails the job, if it does not)."""

import sys
from pathlib import Path

from analysis.dem import run_case

sys.stderr = open(snakemake.log[0], "w")
run_case(Path(snakemake.input[0]).parent, np=snakemake.threads)
