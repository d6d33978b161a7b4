"""Large beds' linear solves: the symmetric LU against conjugate gradients, side by side.

``python benchmarks/bench_large_solves.py N T SEED ...`` (e.g. ``1000 340 1 2``) generates
each seed's n = N bed at σ = 1 MPa (304SS, ±10 % radii) and measures its constant-σ state
at T (T_ref = 300 K) under the dead load (``measure(hold="dead-load")``, the three tangents
included) twice in this process: with ``DIRECT_DOFS`` raised above the bed's degrees of
freedom (every system by the symmetric LU, as for beds below ``DIRECT_DOFS``: the
indefinite stiffness's Levenberg shifts found by factorising), then with the default
(above ``DIRECT_DOFS``: Jacobi-preconditioned CG, docs/network.md). One JSON line per seed:
each route's β/α, α̃/α, pair contacts changed (of the reference state's) and time, the two
β's difference, and the LU's time over CG's. Run with one BLAS thread
(OPENBLAS_NUM_THREADS=1) on the shared machine.
"""

import json
import sys
import time

from analysis.geometry.generate import GeneratedPacking, PackingSpec, generate_packing
from analysis.models import network
from analysis.models.effective_properties import measure

T_REF, STRESS = 300.0, 1e6


def measured(generated: GeneratedPacking, spec: PackingSpec, t: float, direct: int) -> dict:
    """The dead-load state at t with ``DIRECT_DOFS`` = direct: its numbers and time."""
    default, network.DIRECT_DOFS = network.DIRECT_DOFS, direct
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
        network.DIRECT_DOFS = default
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
        out: dict = {"n": n, "seed": seed, "T": t}
        out["lu"] = measured(generated, spec, t, 3 * n + 10)
        out["cg"] = measured(generated, spec, t, network.DIRECT_DOFS)
        out["beta difference"] = out["cg"]["beta/alpha"] - out["lu"]["beta/alpha"]
        out["lu/cg time"] = round(out["lu"]["time_s"] / out["cg"]["time_s"], 2)
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 3:
        sys.exit("usage: bench_large_solves.py N T SEED ...")
    main(int(args[0]), float(args[1]), [int(s) for s in args[2:]])
