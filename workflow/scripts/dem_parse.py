"""Parse one converged DEM case into record.json (case, result, reference, lattice view)."""

import json
from pathlib import Path

from script_log import logged

from analysis.dem.api import parse_case
from analysis.dem.reference import case_record

with logged(snakemake.log[0]):
    workdir = Path(snakemake.input.case).parent
    record = case_record(workdir, snakemake.wildcards.case, parse_case(workdir))
    Path(snakemake.output[0]).write_text(json.dumps(record, indent=1))
