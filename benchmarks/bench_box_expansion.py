"""A random bed's β with its lateral box rigid, growing by part of α, or with the grains.

``python benchmarks/bench_box_expansion.py N TEMPERATURES FRACTIONS SEED ...``
(TEMPERATURES in K and FRACTIONS comma-separated, T_ref = 300 K; e.g. ``100 340 0,0.5,1 1 2
3 4 5``) generates each seed's n = N bed at σ = 1 MPa (304SS, ±10 % radii) and measures
every T through ``report.random_beds.random_states`` with ``box_expansion`` = f·α for each
fraction f (docs/assumptions.md RB13), one after the other in this process: one JSON line
per (seed, T, f) with β/α, α̃/α, (∂σ/∂T)_L/((∂σ/∂ε)_T α), the pair contacts changed between
the two constant-σ states, the error if any and the time; then per (T, f) the seed mean ± std
of β/α over the measured, not rearranged rows. Run with one BLAS thread
(OPENBLAS_NUM_THREADS=1) on the shared machine.
"""

import json
import sys
import time
from collections import defaultdict

import numpy as np

from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.report.random_beds import random_states

T_REF, STRESS = 300.0, 1e6


def main(n: int, temperatures: list[float], fractions: list[float], seeds: list[int]) -> None:
    kept = defaultdict(list)
    for seed in seeds:
        spec = PackingSpec(n=n, seed=seed, stress=STRESS)
        packing = generate_packing(spec).packing
        alpha = spec.material.expansion
        for t in temperatures:
            for f in fractions:
                t0 = time.perf_counter()
                (row,) = random_states(
                    {STRESS: (packing, spec)}, [t], T_REF, box_expansion=f * alpha
                )
                tangent = row["thermal_stress_coefficient_Pa_per_K"] / row["stiffness_Pa"]
                out = {
                    "n": n,
                    "seed": seed,
                    "T": t,
                    "box_expansion/alpha": f,
                    "beta/alpha": row["beta_per_K"] / alpha,
                    "alpha_tilde/alpha": row["alpha_tilde_per_K"] / alpha,
                    "tangent_beta/alpha": tangent / alpha,
                    "constant_stress_changes": row["constant_stress_changes"],
                    "rearranged": row["rearranged"],
                    "error": row["error"],
                    "time_s": round(time.perf_counter() - t0, 2),
                }
                print(json.dumps(out), flush=True)
                if not row["error"] and not row["rearranged"]:
                    kept[(t, f)].append(out["beta/alpha"])
    for (t, f), values in sorted(kept.items()):
        std = float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")
        summary = {"T": t, "box_expansion/alpha": f, "seeds": len(values), "of": len(seeds)}
        print(json.dumps({**summary, "beta/alpha": [float(np.mean(values)), std]}), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 4:
        sys.exit("usage: bench_box_expansion.py N TEMPERATURES FRACTIONS SEED ...")
    main(
        int(args[0]),
        [float(t) for t in args[1].split(",")],
        [float(f) for f in args[2].split(",")],
        [int(s) for s in args[3:]],
    )
