"""Write one DEM case directory (data file, engine input, case.json)."""

from pathlib import Path

from script_log import logged

from analysis.dem.case import write_case
from analysis.report.tables import dem_case

with logged(snakemake.log[0]):
    write_case(dem_case(snakemake.params.case), Path(snakemake.output[0]).parent)
