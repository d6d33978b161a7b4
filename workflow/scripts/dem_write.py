"""Write one DEM case directory (data file, engine input, case.json)."""

from pathlib import Path

from script_log import logged

from analysis.dem.api import lattice_case, write_case

with logged(snakemake.log[0]):
    engine = snakemake.wildcards.engine
    case = lattice_case(engine, snakemake.params.case)
    write_case(case, Path(snakemake.output[0]).parent, engine)
