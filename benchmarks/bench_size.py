"""How the random bed's β, α̃, φ and Z depend on its size n (network solver).

``python benchmarks/bench_size.py SEEDS N ...`` (SEEDS a count S for seeds 1 … S, default
5, or a comma-separated list; sizes default 100 300 1000) generates those seeds of each n
at σ = 1 MPa (304SS, uniform ±10 % radii, the generator's default) and measures each at T = 340 K (T_ref = 300 K) through
``report.random_beds.random_states``, as ``bench_polydispersity.py`` does: one JSON line per
(n, seed), then one line per n with the seed mean ± std over the measured, not rearranged
states. Run with one BLAS thread (OPENBLAS_NUM_THREADS=1) on the shared machine.
"""

import sys

from bench_polydispersity import STRESS, seed_row, summary

from analysis.geometry.generate import PackingSpec


def main(seeds: list[int], sizes: list[int]) -> None:
    for n in sizes:
        rows = [seed_row(f"n{n}", PackingSpec(n=n, seed=s, stress=STRESS)) for s in seeds]
        summary(f"n{n}", rows)


if __name__ == "__main__":
    args = sys.argv[1:]
    first = args[0] if args else "5"
    seeds = [int(s) for s in first.split(",")] if "," in first else list(range(1, int(first) + 1))
    main(seeds, [int(a) for a in args[1:]] or [100, 300, 1000])
