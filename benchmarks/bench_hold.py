"""A random bed's constant-σ states held by the gap search and by a dead load, side by side.

``python benchmarks/bench_hold.py N TEMPERATURES SEED ...`` (TEMPERATURES in K,
comma-separated, T_ref = 300 K; e.g. ``100 340,800 1 2 3 4 5``) generates each seed's
n = N bed at σ = 1 MPa (304SS, ±10 % radii) and measures every T through
``report.random_beds.random_states`` with ``hold`` = ``search`` and then ``dead-load``
(docs/assumptions.md RB8), one after the other in this process: one JSON line per
(seed, T) with each hold's β/α, α̃/α, the pair contacts changed between the two constant-σ
states (of the reference state's), the path's snaps, collapses and halved steps, the error
if any and the time, and the search's time over the dead load's; then per T the seed mean
± std of β/α over each hold's measured, not rearranged rows and the median time ratio.
Run with one BLAS thread (OPENBLAS_NUM_THREADS=1) on the shared machine.
"""

import json
import sys
import time
from collections import defaultdict

import numpy as np

from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.geometry.packing import Packing
from analysis.models.effective_properties import STRESS_HOLDS
from analysis.report.random_beds import random_states

T_REF, STRESS = 300.0, 1e6


def measured(packing: Packing, spec: PackingSpec, t: float, hold: str) -> dict:
    """One state under one hold: the row's numbers, its error and its time."""
    t0 = time.perf_counter()
    (row,) = random_states({STRESS: (packing, spec)}, [t], T_REF, hold=hold)
    alpha = spec.material.expansion
    return {
        "beta/alpha": row["beta_per_K"] / alpha,
        "alpha_tilde/alpha": row["alpha_tilde_per_K"] / alpha,
        "changed": [row["constant_stress_changes"], row["pair_contacts"]],
        "rearranged": row["rearranged"],
        "snaps_collapses_splits": [row["path_snaps"], row["path_collapses"], row["path_splits"]],
        "error": row["error"],
        "time_s": round(time.perf_counter() - t0, 2),
    }


def main(n: int, temperatures: list[float], seeds: list[int]) -> None:
    kept, ratios = defaultdict(list), defaultdict(list)
    for seed in seeds:
        spec = PackingSpec(n=n, seed=seed, stress=STRESS)
        packing = generate_packing(spec).packing
        for t in temperatures:
            out = {"n": n, "seed": seed, "T": t}
            for hold in STRESS_HOLDS:
                out[hold] = row = measured(packing, spec, t, hold)
                if not row["error"] and not row["rearranged"]:
                    kept[(t, hold)].append(row["beta/alpha"])
            ratio = out["search"]["time_s"] / out["dead-load"]["time_s"]
            out["search/dead-load time"] = round(ratio, 2)
            ratios[t].append(ratio)
            print(json.dumps(out), flush=True)
    for t in temperatures:
        summary: dict = {"T": t, "of": len(seeds)}
        for hold in STRESS_HOLDS:
            values = kept[(t, hold)]
            std = float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")
            mean = float(np.mean(values)) if values else float("nan")
            summary[hold] = {"seeds": len(values), "beta/alpha": [mean, std]}
        summary["search/dead-load time median"] = round(float(np.median(ratios[t])), 2)
        print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 3:
        sys.exit("usage: bench_hold.py N TEMPERATURES SEED ...")
    main(int(args[0]), [float(t) for t in args[1].split(",")], [int(s) for s in args[2:]])
