"""Generation time of random consolidated packings for n = 10², 10³, 10⁴ (prints measured times).

Run with one BLAS thread (OPENBLAS_NUM_THREADS=1): L-BFGS-B is several times slower otherwise
on a shared machine. ``python benchmarks/bench_packing.py [n ...]``.
"""

import sys
import time

from analysis.geometry.generate import PackingSpec, generate_packing


def main(sizes):
    for n in sizes:
        t0 = time.perf_counter()
        g = generate_packing(PackingSpec(n=n, seed=1, stress=1e6))
        dt = time.perf_counter() - t0
        s = g.stats
        print(
            f"n={n:6d} time={dt:8.1f} s lbfgs={g.steps[0]} newton={g.steps[1]} "
            f"phi={s.packing_fraction:.4f} Z={s.coordination:.3f} "
            f"rattlers={s.rattler_fraction:.3f} residual={s.force_residual:.2e}",
            flush=True,
        )


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [100, 1000, 10000])
