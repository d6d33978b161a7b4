"""Contact-network solver cost: time and peak RSS for 10³, 10⁴ and 10⁵ particles, next to
LAMMPS on the same 10³ bed, in one run.

Run: ``python benchmarks/bench_network.py [n ...]``. Each size is solved in its own
process (so the peak RSS is that size's) on a touching simple-cubic bed of 10 layers and
n/10 periodic columns (pitch exactly 2 R_ref, so heating closes the lateral contacts),
ε = 0.005, T1 = 300 K, T2 = 1300 K, 304SS, lateral motion locked (the frictionless lattice
has no shear stiffness), sudden path and a 4-increment quasi-static path. The per-column
force is checked against ``solve_pma``. LAMMPS runs the smallest bed (as a packing, lateral
locked, sudden start, tolerance 1e-6, one rank) in its own process as well.
"""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.dem.api import simulate
from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304
from analysis.models.network import solve_network
from analysis.models.pma import Chain, solve_pma

R, LAYERS, STRAIN, T1, T2 = 1e-3, 10, 0.005, 300.0, 1300.0


def touching_bed(n: int) -> Packing:
    """10 layers of a square grid of touching columns, about n particles in all."""
    side = max(2, round(math.sqrt(n / LAYERS)))
    x = (2 * np.arange(LAYERS) + 1) * R * (1 - STRAIN)
    jy, jz = np.meshgrid(np.arange(side), np.arange(side), indexing="ij")
    yz = (np.column_stack((jy.ravel(), jz.ravel())) + 0.5) * 2 * R
    pos = np.column_stack((np.tile(x, side * side), np.repeat(yz, LAYERS, axis=0)))
    return Packing(
        pos,
        np.full(pos.shape[0], R),
        np.ones(pos.shape[0], int),
        (0, 0, 0),
        (2 * LAYERS * R * (1 - STRAIN), side * 2 * R, side * 2 * R),
    )


def one(n: int, path: str) -> dict[str, float]:
    bed = touching_bed(n)
    start = time.perf_counter()
    res = solve_network(bed, STAINLESS_304, T1, T2, lateral="locked", path=path, max_step=250.0)
    seconds = time.perf_counter() - start
    pma = solve_pma(Chain.uniform(LAYERS, R, STAINLESS_304), STRAIN, T1, T2, rtol=1e-13)
    columns = bed.n // LAYERS
    return {
        "n": bed.n,
        "path": path,
        "seconds": seconds,
        "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "force_vs_pma": res.force_N / columns / pma.force_N - 1,
        "residual": max(res.residuals.values()),
        "newton_iterations": res.iterations,
        "n_contacts": int(res.pairs.shape[0]),
    }


def lammps(n: int) -> dict[str, float]:
    """LAMMPS on the same bed: wall time of the engine run and its force against the PMA."""
    bed = touching_bed(n)
    case = DEMCase(
        PackingBed(bed, lateral="locked"),
        Loads(T1, T2, path="sudden"),
        Laws(STAINLESS_304, "same", "batchelor-obrien"),
        RunControl(tolerance=1e-6),
    )
    with tempfile.TemporaryDirectory(prefix="bench-network-") as tmp:
        res = simulate(case, "lammps", Path(tmp))
    pma = solve_pma(Chain.uniform(LAYERS, R, STAINLESS_304), STRAIN, T1, T2, rtol=1e-13)
    return {
        "n": bed.n,
        "path": "sudden",
        "seconds": res.wall_time_s,
        "force_vs_pma": res.force_N / (bed.n // LAYERS) / pma.force_N - 1,
        "steps": res.steps,
    }


def child(*args: str) -> dict[str, float]:
    out = subprocess.run(
        [sys.executable, __file__, *args], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout)


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--one":
        print(json.dumps(one(int(sys.argv[2]), sys.argv[3])))
        sys.exit()
    if len(sys.argv) == 3 and sys.argv[1] == "--lammps":
        print(json.dumps(lammps(int(sys.argv[2]))))
        sys.exit()
    sizes = [int(a) for a in sys.argv[1:]] or [1000, 10000, 100000]
    for n in sizes:
        for path in ("sudden", "quasi-static"):
            row = child("--one", str(n), path)
            print(
                f"network n={row['n']:>6} {row['path']:>12}: {row['seconds']:7.2f} s, peak RSS "
                f"{row['peak_rss_MB']:7.1f} MB, F/column vs PMA {row['force_vs_pma']:+.1e}, "
                f"residual {row['residual']:.1e}, {row['newton_iterations']} Newton iterations, "
                f"{row['n_contacts']} contacts"
            )
    row = child("--lammps", str(min(sizes)))
    print(
        f"lammps  n={row['n']:>6} {row['path']:>12}: {row['seconds']:7.2f} s, "
        f"F/column vs PMA {row['force_vs_pma']:+.1e}, {row['steps']} steps"
    )
