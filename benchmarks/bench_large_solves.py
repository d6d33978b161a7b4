"""Large beds' Levenberg steps: conjugate gradients against shifted sparse LUs, side by side.

``python benchmarks/bench_large_solves.py N T SEED ...`` (e.g. ``3000 340 1``) generates each
seed's n = N bed at σ = 1 MPa (304SS, ±10 % radii) and measures its constant-σ state at T
(T_ref = 300 K) under the dead load (``measure(hold="dead-load")``, the three tangents
included) twice in this process: with ``LEVENBERG_CG_DOFS`` at 0 (an indefinite
stiffness's Levenberg shift judged by Jacobi-preconditioned CG and the step solved by it,
docs/network.md "Large beds"), then above the bed's degrees of freedom (the shift found
by factorising K + μI, its inertia counted). One JSON line per route as it ends (β/α,
α̃/α, pair contacts changed of the reference state's, time), then the LU route's time
over CG's. Run with one BLAS thread (OPENBLAS_NUM_THREADS=1) on the shared machine.
"""

import json
import sys
import time

from analysis.geometry.generate import GeneratedPacking, PackingSpec, generate_packing
from analysis.models import network
from analysis.models.effective_properties import measure

T_REF, STRESS = 300.0, 1e6


def measured(generated: GeneratedPacking, spec: PackingSpec, t: float, above: int) -> dict:
    """The dead-load state at t with ``LEVENBERG_CG_DOFS`` = above: its numbers and time."""
    default, network.LEVENBERG_CG_DOFS = network.LEVENBERG_CG_DOFS, above
    try:
        t0 = time.perf_counter()
        e = measure(
            generated.packing,
            spec.material,
            STRESS,
            t,
            T_REF,
            packing_fraction=generated.stats.packing_fraction,
            coordination=generated.stats.coordination,
            hold="dead-load",
        )
        elapsed = time.perf_counter() - t0
    finally:
        network.LEVENBERG_CG_DOFS = default
    alpha = spec.material.expansion
    return {
        "beta/alpha": round(e.beta / alpha, 5),
        "alpha_tilde/alpha": round(e.alpha_tilde / alpha, 5),
        "changed": [e.constant_stress_changes, e.pair_contacts],
        "time_s": round(elapsed, 1),
    }


def main(n: int, t: float, seeds: list[int]) -> None:
    for seed in seeds:
        spec = PackingSpec(n=n, seed=seed, stress=STRESS)
        generated = generate_packing(spec)
        times = {}
        for route, above in (("cg", 0), ("lu", 3 * n + 10)):
            out = {"n": n, "seed": seed, "T": t, "route": route}
            out.update(measured(generated, spec, t, above))
            times[route] = out["time_s"]
            print(json.dumps(out), flush=True)
        print(json.dumps({"n": n, "seed": seed, "lu/cg time": round(times["lu"] / times["cg"], 2)}))


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 3:
        sys.exit("usage: bench_large_solves.py N T SEED ...")
    main(int(args[0]), float(args[1]), [int(s) for s in args[2:]])
