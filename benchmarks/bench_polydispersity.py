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
from typing import Any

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


def seed_row(kind: str, spec: PackingSpec) -> dict[str, Any]:
    """Generate ``spec`` and measure it at T (network solver): one printed JSON line."""
    t0 = time.perf_counter()
    try:
        generated = generate_packing(spec)
    except (RuntimeError, ValueError) as exc:
        out = {"kind": kind, "n": spec.n, "seed": spec.seed, "error": f"generate: {exc}"}
        print(json.dumps(out), flush=True)
        return out
    t1 = time.perf_counter()
    (row,) = random_states({spec.stress: (generated.packing, spec)}, [T], T_REF)
    alpha = row["expansion_per_K"]
    out = {
        "kind": kind,
        "n": spec.n,
        "seed": spec.seed,
        "phi": row["packing_fraction"],
        "Z": row["coordination"],
        "beta/alpha": row["beta_per_K"] / alpha,
        "alpha_tilde/alpha": row["alpha_tilde_per_K"] / alpha,
        "stiffness_GPa": row["stiffness_Pa"] / 1e9,
        "contact_changes": row["contact_changes"],
        "constant_stress_changes": row["constant_stress_changes"],
        "rearranged": row["rearranged"],
        "error": row["error"],
        "generate_s": round(t1 - t0, 1),
        "measure_s": round(time.perf_counter() - t1, 1),
    }
    print(json.dumps(out), flush=True)
    return out


def summary(kind: str, rows: list[dict[str, Any]]) -> None:
    """Print the seed mean ± std of β/α and α̃/α over the measured, not rearranged rows."""
    good = [r for r in rows if not r["error"] and not r.get("rearranged")]
    stats = {}
    for key in ("beta/alpha", "alpha_tilde/alpha", "phi", "Z"):
        values = [r[key] for r in good]
        std = float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")
        stats[key] = [float(np.mean(values)) if values else float("nan"), std]
    print(json.dumps({"kind": kind, "seeds": len(good), "of": len(rows), **stats}), flush=True)


def main(n: int, seeds: list[int]) -> None:
    for kind, (p, ratio) in KINDS.items():
        rows = [
            seed_row(
                kind, PackingSpec(n=n, seed=s, stress=STRESS, polydispersity=p, size_ratio=ratio)
            )
            for s in seeds
        ]
        summary(kind, rows)


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(args[0] if args else 100, args[1:] or [1, 2, 3, 4, 5])
