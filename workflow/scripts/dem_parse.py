"""Parse one converged DEM case into record.json (case parameters and DEMResult)."""

import json
from pathlib import Path

from script_log import logged

from analysis.dem.case import parse_case

with logged(snakemake.log[0]):
    case = json.loads(Path(snakemake.input.case).read_text())["case"]
    result = parse_case(Path(snakemake.input.case).parent)
    record = {"case_id": snakemake.wildcards.case, "case": case, "result": result.to_dict()}
    Path(snakemake.output[0]).write_text(json.dumps(record, indent=1))
