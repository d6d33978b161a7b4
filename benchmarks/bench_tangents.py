"""The tangents of a random bed's row at T_ref or at the heated state: both on each bed, side by side.

``python benchmarks/bench_tangents.py N TEMPERATURES SEED ...`` (TEMPERATURES comma-separated
in K, T_ref = 300 K) generates each seed's n = N bed at σ = 1 MPa (304SS, ±10 % radii,
``jamming="skip"``: the same packing) and measures every T through
``report.random_beds.random_states`` with ``tangents="reference"`` and ``"state"``
(docs/assumptions.md RB12), one after the other in this process: one JSON line per (seed, T)
with both rows' (∂σ/∂T)_L, (∂σ/∂ε)_T, k_eff and times, and the state-over-reference ratios.
Run with one BLAS thread (OPENBLAS_NUM_THREADS=1) on the shared machine.
"""

import json
import sys
import time

from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.report.random_beds import random_states

T_REF, STRESS = 300.0, 1e6
TANGENTS = {
    "thermal_stress": "thermal_stress_coefficient_Pa_per_K",
    "stiffness": "stiffness_Pa",
    "conductivity": "conductivity_W_per_mK",
}


def main(n: int, temperatures: list[float], seeds: list[int]) -> None:
    for seed in seeds:
        spec = PackingSpec(n=n, seed=seed, stress=STRESS, jamming="skip")
        packing = generate_packing(spec).packing
        for t in temperatures:
            out: dict = {"n": n, "seed": seed, "T": t}
            for mode in ("reference", "state"):
                t0 = time.perf_counter()
                (row,) = random_states({STRESS: (packing, spec)}, [t], T_REF, tangents=mode)
                out[mode] = {
                    "time_s": round(time.perf_counter() - t0, 2),
                    "tangent_temperature_K": row["tangent_temperature_K"],
                    **{k: row[c] for k, c in TANGENTS.items()},
                    "error": row["error"],
                }
            ref, state = out["reference"], out["state"]
            out["ratio"] = {k: state[k] / ref[k] for k in (*TANGENTS, "time_s")}
            print(json.dumps(out), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 3:
        sys.exit("usage: bench_tangents.py N TEMPERATURES SEED ...")
    main(int(args[0]), [float(t) for t in args[1].split(",")], [int(s) for s in args[2:]])
