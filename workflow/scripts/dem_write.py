"""Write one DEM case directory (data file, engine input, case.json)."""

import sys
from pathlib import Path

from analysis.dem import write_case
from analysis.tables import dem_case

sys.stderr = open(snakemake.log[0], "w")
write_case(dem_case(snakemake.params.case), Path(snakemake.output[0]).parent)
