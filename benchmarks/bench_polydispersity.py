"""How the random bed's β and α̃ depend on its size distribution (network solver).

``python benchmarks/bench_polydispersity.py N SEED ...`` (default n = 100, seeds 1–5)
generates each seed at σ = 1 MPa for four size distributions — monodisperse (p = 0),
uniform ±10 % and ±20 % (p = 0.1, 0.2), and a 50:50 bidisperse bed of size ratio 1.4
(p = 0) — and measures each at T = 340 K (T_ref = 300 K) through
``report.random_beds.random_states``: one JSON line per (distribution, seed) with φ, Z,
β/α, α̃/α, the rearranged flag, the error if any and the time, then one line per
distribution with the seed mean ± std of β/α and α̃/α over the converged, not rearranged
states. All four distributions run in one process, side by side.
"""

import json
import sys
import time

import numpy as np

from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.report.random_beds import random_states

STRESS, T_REF, T = 1e6, 300.0, 340.0
KINDS = {
    "mono": (0.0, None),
    "p0.1": (0.1, None),
    "p0.2": (0.2, None),
    "bi1.4": (0.0, 1.4),
}


def main(n: int, seeds: list[int]) -> None:
    for kind, (p, ratio) in KINDS.items():
        betas, tildes = [], []
        for seed in seeds:
            t0 = time.perf_counter()
            spec = PackingSpec(n=n, seed=seed, stress=STRESS, polydispersity=p, size_ratio=ratio)
            try:
                bed = generate_packing(spec).packing
            except (RuntimeError, ValueError) as exc:
                print(json.dumps({"kind": kind, "seed": seed, "error": f"generate: {exc}"}))
                continue
            (row,) = random_states({STRESS: (bed, spec)}, [T], T_REF)
            alpha = row["expansion_per_K"]
            out = {
                "kind": kind,
                "seed": seed,
                "phi": row["packing_fraction"],
                "Z": row["coordination"],
                "beta/alpha": row["beta_per_K"] / alpha,
                "alpha_tilde/alpha": row["alpha_tilde_per_K"] / alpha,
                "rearranged": row["rearranged"],
                "error": row["error"],
                "time_s": round(time.perf_counter() - t0, 1),
            }
            print(json.dumps(out), flush=True)
            if not row["error"] and not row["rearranged"]:
                betas.append(out["beta/alpha"])
                tildes.append(out["alpha_tilde/alpha"])
        print(
            json.dumps(
                {
                    "kind": kind,
                    "seeds": len(betas),
                    "beta/alpha": [float(np.mean(betas)), float(np.std(betas, ddof=1))],
                    "alpha_tilde/alpha": [float(np.mean(tildes)), float(np.std(tildes, ddof=1))],
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(args[0] if args else 100, args[1:] or [1, 2, 3, 4, 5])
