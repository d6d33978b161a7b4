"""Run one batch of DEM cases (one record.json each, resumable per case) and list them.

The ranks of each case are the job's ``tasks`` resource; its ``mpi`` resource (``srun``
for the SLURM executor's MPI jobs) names who starts them (``analysis.dem.cluster``).
"""

import json
import os
import sys
from pathlib import Path

from script_log import logged

from analysis.dem.api import lattice_case
from analysis.dem.batch import run_batch
from analysis.dem.cluster import STARTER_ENV

with logged(snakemake.log[0]):
    os.environ[STARTER_ENV] = str(snakemake.resources.get("mpi", ""))
    engine = snakemake.wildcards.engine
    cases = {cid: lattice_case(engine, params) for cid, params in snakemake.params.cases.items()}
    records = run_batch(
        engine,
        cases,
        Path(snakemake.output[0]).parent,
        np=int(snakemake.resources.get("tasks", 1)),
        log=lambda line: print(line, file=sys.stderr, flush=True),
    )
    manifest = {"engine": engine, "records": {cid: str(p) for cid, p in records.items()}}
    Path(snakemake.output[0]).write_text(json.dumps(manifest, indent=1))
