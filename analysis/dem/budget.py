"""Memory and time a DEM case will take, estimated before any work, and the refusals.

Measured on this project's 2-core test machine (a simple-cubic bed of 10 × 40 × 40 =
16 000 spheres, ε = 0.005, ΔT = 1000 K): building and writing the case took 15.3 kB of
Python memory per sphere; a 1 000-sphere case ran 800 steps in 2.72 s in LAMMPS and 769
steps in 9.64 s in LIGGGHTS (start-up included), i.e. 3.4e-6 and 1.25e-5 s per sphere
and step on one rank. The estimates take 20 kB per sphere (the Python side plus the
engine's own arrays) and the slower rate for every engine, divided by the MPI ranks, over
the step limit: an upper bound, since a run stops when it converges.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from analysis.dem.case import DEMCase
from analysis.dem.numerics import choose_numerics
from analysis.validation import ParameterError, integer_at_least

#: Memory per sphere [bytes] of building, writing and running a case.
BYTES_PER_SPHERE = 20_000
#: Seconds per sphere and step on one rank (the slower measured engine, see above).
SECONDS_PER_SPHERE_STEP = 1.25e-5
#: Default time budget of one case [s]: the worst case (the step limit) above it is
#: refused unless a larger budget is given.
DEFAULT_TIME_BUDGET_S = 3600.0


def available_memory() -> int:
    """Memory available to a new process [bytes] (``MemAvailable`` of /proc/meminfo, else
    the physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def available_cores() -> int:
    """Cores this process may run on."""
    return len(os.sched_getaffinity(0))


def memory_estimate(n_spheres: int) -> int:
    """Bytes a case of ``n_spheres`` spheres takes to build, write and run."""
    return int(n_spheres) * BYTES_PER_SPHERE


def time_estimate(n_spheres: int, steps: int, np: int = 1) -> float:
    """Seconds ``steps`` steps of ``n_spheres`` spheres take on ``np`` ranks."""
    return n_spheres * steps * SECONDS_PER_SPHERE_STEP / max(np, 1)


def _size(n_bytes: float) -> str:
    return f"{n_bytes / 1e9:.3g} GB" if n_bytes >= 1e8 else f"{n_bytes / 1e6:.3g} MB"


def check_spheres(n_spheres: int, memory_limit: int | None = None, what: str = "the case") -> int:
    """``n_spheres`` if their memory estimate fits ``memory_limit`` [bytes] (default: the
    memory available now), else ``ParameterError`` with both numbers."""
    n = integer_at_least("spheres", n_spheres, 1)
    limit = available_memory() if memory_limit is None else memory_limit
    need = memory_estimate(n)
    if need > limit:
        raise ParameterError(
            f"{what} has {n} spheres: about {_size(need)} of memory, above the {_size(limit)} "
            "available; use fewer particles or columns (or raise the memory budget)"
        )
    return n


def check_ranks(np: int, oversubscribe: bool = False) -> int:
    """MPI ranks ``np`` if at most the available cores, or ``oversubscribe``."""
    np = integer_at_least("np (MPI ranks)", np, 1)
    cores = available_cores()
    if np > cores and not oversubscribe:
        raise ParameterError(
            f"np (MPI ranks) must be <= the {cores} available core(s), got {np}; "
            "ask for --oversubscribe to run more ranks than cores"
        )
    return np


@dataclass(frozen=True)
class Estimate:
    """The memory [bytes] and the longest time [s] (at the step limit) of one case."""

    spheres: int
    max_steps: int
    memory_bytes: int
    time_s: float

    def describe(self) -> str:
        """One line for the terminal."""
        return (
            f"{self.spheres} spheres, about {_size(self.memory_bytes)}, at most "
            f"{self.max_steps} steps (about {self.time_s:.2g} s at that limit)"
        )


def estimate(case: DEMCase, np: int = 1) -> Estimate:
    """The case's memory and step-limit time estimates."""
    n = case.packing.n
    steps = choose_numerics(case).max_steps
    return Estimate(n, steps, memory_estimate(n), time_estimate(n, steps, np))


def check_time(case: DEMCase, np: int = 1, budget_s: float | None = None) -> Estimate:
    """The case's ``Estimate`` if its step-limit time fits ``budget_s`` (default
    ``DEFAULT_TIME_BUDGET_S``), else ``ParameterError`` with both numbers."""
    limit = DEFAULT_TIME_BUDGET_S if budget_s is None else budget_s
    if not (math.isfinite(limit) and limit > 0.0):
        raise ParameterError(f"time budget must be a finite number of seconds > 0, got {limit!r}")
    est = estimate(case, np)
    if est.time_s > limit:
        raise ParameterError(
            f"the case may take about {est.time_s:.3g} s ({est.describe()}), above the time "
            f"budget of {limit:g} s; lower max_steps, use fewer spheres or raise the budget"
        )
    return est
