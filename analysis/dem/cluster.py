"""A DEM case on a batch cluster: its resources from its size, and who starts its MPI ranks.

``case_resources`` sizes one case's job (memory and wall-time limit) from its particle
count, its step limit and its MPI ranks. ``mpi_launcher`` chooses the command that starts
the ranks: inside a SLURM job whose allocation holds the ranks as tasks (the Snakemake
SLURM executor's MPI jobs, ``resources: tasks=np, mpi="srun"``), ``srun`` starts them as
SLURM tasks; everywhere else the engine's own launcher does (``mpiexec`` of the LAMMPS
wheel, Open MPI's ``mpirun`` for Debian's LIGGGHTS).
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Callable, Mapping, Sequence

from analysis.dem.case import DEMCase
from analysis.dem.numerics import choose_numerics

#: Environment variable naming the MPI starter wanted for the ranks (``srun`` or, for the
#: engine's own launcher, anything else); the ``dem_run`` rule sets it from its ``mpi``
#: resource.
STARTER_ENV = "ALPHATILDE_MPI_STARTER"

#: Sizing of one case (measured on a 2-core development machine, serial: 0.34 µs per
#: atom-step for LAMMPS at N = 100, 0.78 µs for LIGGGHTS at 100 atoms, 0.3–0.6 s engine
#: start-up, engine peak resident memory 89 MB at up to 100 atoms). The runtime bound uses
#: the case's step limit, which a converged run does not reach (it stopped after 5–7 % of
#: it in those runs), with a margin for slower nodes.
SECONDS_PER_ATOM_STEP = 2.0e-6
START_UP_S = 60.0
JOB_MB = 400  # snakemake in the job and the Python script around the engine
RANK_MB = 200  # one engine process
ATOM_MB = 0.01  # per particle and rank-share (10 kB, generous for ~100 doubles)
MIN_RUNTIME_MIN = 5


def case_resources(case: DEMCase, np: int = 1) -> dict[str, int]:
    """``mem_mb`` and ``runtime`` (minutes) of one case's job on ``np`` ranks.

    The wall-time limit bounds the run by its step limit: atoms × max_steps ×
    ``SECONDS_PER_ATOM_STEP`` spread over the ranks, plus start-up.
    """
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise ValueError(f"np (MPI ranks) must be an integer >= 1, got {np!r}")
    atoms = case.packing.n
    steps = choose_numerics(case).max_steps
    seconds = START_UP_S + atoms * steps * SECONDS_PER_ATOM_STEP / np
    mem = JOB_MB + np * RANK_MB + math.ceil(atoms * ATOM_MB)
    return {"mem_mb": int(mem), "runtime": max(MIN_RUNTIME_MIN, math.ceil(seconds / 60.0))}


def batch_resources(cases: Sequence[DEMCase], np: int = 1) -> dict[str, int]:
    """``mem_mb`` (the largest case's) and ``runtime`` (the sum, minutes) of a batch job."""
    each = [case_resources(case, np) for case in cases]
    return {
        "mem_mb": max(r["mem_mb"] for r in each),
        "runtime": sum(r["runtime"] for r in each),
    }


def in_slurm_job(np: int, env: Mapping[str, str]) -> bool:
    """Whether this process runs in a SLURM job that can hold ``np`` tasks.

    The executor's job step hands its command only the job's identity (``SLURM_JOB_ID``),
    not the allocation's task count; where ``SLURM_NTASKS`` is set it must be ≥ ``np``.
    """
    if "SLURM_JOB_ID" not in env:
        return False
    try:
        return int(env.get("SLURM_NTASKS", str(np))) >= np
    except ValueError:
        return False


def mpi_launcher(
    pmi: str,
    np: int,
    own: Callable[[], Sequence[str]],
    env: Mapping[str, str] | None = None,
) -> list[str]:
    """The command prefix that starts ``np`` ranks of an engine whose MPI library talks
    to srun through the PMI plugin ``pmi`` (the engine's ``srun_mpi``).

    ``srun --ntasks np --mpi <pmi> --kill-on-bad-exit=1`` when ``$ALPHATILDE_MPI_STARTER``
    is ``srun``, ``srun`` is on PATH and this runs in a SLURM job (``in_slurm_job``);
    otherwise ``own()``, the engine's launcher with its rank count (for example
    ``["mpiexec", "-np", "2"]``). Serial runs (``np == 1``) get no prefix.
    """
    env = os.environ if env is None else env
    if np == 1:
        return []
    srun = shutil.which("srun", path=env.get("PATH"))
    if env.get(STARTER_ENV) == "srun" and srun and in_slurm_job(np, env):
        return [srun, "--ntasks", str(np), f"--mpi={pmi}", "--kill-on-bad-exit=1"]
    return list(own())


def serial_environment(env: Mapping[str, str]) -> dict[str, str]:
    """``env`` without the SLURM job step's and PMI's variables, for a serial engine run.

    Inside a job step an MPI library that finds them believes srun started the process and
    waits for srun's PMI (Open MPI asks for PMIx and aborts; the MPICH singleton of the
    LAMMPS wheel exits with status 15); without them it initialises as a singleton.
    """
    return {k: v for k, v in env.items() if not k.startswith(("SLURM_", "PMIX_", "PMI_"))}


def mpi_resources(np: int) -> dict[str, int | str]:
    """Snakemake resources of a job running one case on ``np`` ranks.

    ``np > 1``: ``tasks=np``, ``cpus_per_task=1`` and ``mpi="srun"``, which the SLURM
    executor submits as ``--ntasks=np`` and runs without its ``srun -n1`` wrapper, so that
    ``mpi_launcher`` can start the ranks as the job's tasks. ``np == 1``: none (a serial
    case is one CPU, its rule's ``threads``; a ``tasks`` resource would add up over the
    cases bundled in one group job).
    """
    if np == 1:
        return {}
    return {"tasks": np, "cpus_per_task": 1, "mpi": "srun"}
