"""Run one DEM case to its steady state (raises, and so fails the job, if it does not).

The ranks are the job's ``tasks`` resource; its ``mpi`` resource (``srun`` for the SLURM
executor's MPI jobs) names who starts them (``analysis.dem.cluster.mpi_launcher``).
"""

import os
from pathlib import Path

from script_log import logged

from analysis.dem.api import run_case
from analysis.dem.cluster import STARTER_ENV

with logged(snakemake.log[0]):
    os.environ[STARTER_ENV] = str(snakemake.resources.get("mpi", ""))
    run_case(Path(snakemake.input[0]).parent, np=int(snakemake.resources.get("tasks", 1)))
