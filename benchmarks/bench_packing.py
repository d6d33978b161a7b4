"""Generation time of random consolidated packings, and effective properties of a few seeds.

Run with one BLAS thread (OPENBLAS_NUM_THREADS=1) on the shared machine.

``python benchmarks/bench_packing.py [--solve] [n ...]`` generates (seed 1, σ = 1 MPa) each n
(default 10² and 10³; add 10000 for 10⁴) in its own process and prints one table: time, L-BFGS
iterations, Newton steps, φ, Z, rattler fraction, force residual and peak RSS. With
``--solve`` each bed is also handed to ``solve_network`` at T_ref = 300 K and at 340 K
(uniform; quasi-static path) and the solver's residuals and time are printed.
``--newton lu,cg`` generates each n once per Newton route, side by side (``lu``: every
step by SuperLU; ``cg``: every step by CG; the library's default switches at
``CG_UNKNOWNS``), and prints the time ratio cg/lu of each n.
``python benchmarks/bench_packing.py --properties N SEED ...`` generates n = N beds for the
seeds at σ = 1 MPa and prints their effective properties at T = 340 K (T_ref = 300 K),
beside the simple-cubic chain's (network) and Eq 22, with the time per state.
"""

import json
import resource
import subprocess
import sys
import time

import numpy as np

from analysis.geometry import generate
from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.geometry.lattice import lone_column
from analysis.materials import STAINLESS_304
from analysis.models.alpha_tilde import alpha_tilde_eq22
from analysis.models.effective_properties import measure
from analysis.models.network import solve_network

STRESS, T_REF, T = 1e6, 300.0, 340.0
#: ``generate.CG_UNKNOWNS`` of each Newton route.
ROUTES = {"default": generate.CG_UNKNOWNS, "lu": 2**62, "cg": 0}
#: Network-solver tolerance on the random beds (the solver's default).
SOLVER_RTOL = 1e-10


def one(n: int, solve: bool, route: str) -> dict:
    """Generate n spheres (seed 1, σ = 1 MPa) by the Newton ``route``; optionally solve the
    bed at T_ref and 340 K."""
    generate.CG_UNKNOWNS = ROUTES[route]
    t0, c0 = time.perf_counter(), time.process_time()
    g = generate_packing(PackingSpec(n=n, seed=1, stress=STRESS))
    s = g.stats
    row = {
        "n": n,
        "route": route,
        "strain": g.strain,
        "time_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - c0,
        "lbfgs": g.steps[0],
        "newton": g.steps[1],
        "phi": s.packing_fraction,
        "Z": s.coordination,
        "rattlers": s.rattler_fraction,
        "residual": s.force_residual,
    }
    if solve:
        for t in (T_REF, T):
            t1 = time.perf_counter()
            r = solve_network(g.packing, STAINLESS_304, t, t, t_ref=T_REF)
            row[f"solve_{t:.0f}K_s"] = time.perf_counter() - t1
            row[f"solve_{t:.0f}K_residual"] = max(r.residuals.values())
            row[f"solve_{t:.0f}K_force_N"] = r.force_N
    row["peak_rss_MB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return row


def bench(sizes: list[int], solve: bool, routes: list[str]) -> None:
    """Each size and route in a fresh process (its own peak RSS); one table at the end."""
    rows = []
    for n in sizes:
        for route in routes:
            cmd = [sys.executable, __file__, "--one", str(n), "--newton", route]
            out = subprocess.run(
                cmd + (["--solve"] if solve else []), capture_output=True, text=True, check=False
            )
            if out.returncode != 0:
                print(f"n={n} {route}: failed: {out.stderr.strip().splitlines()[-1]}", flush=True)
                continue
            rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
            print(json.dumps(rows[-1]), flush=True)
    print("| n | Newton | time [s] | CPU [s] | L-BFGS it. | Newton steps | ε | φ | Z |", end="")
    print(
        " rattlers | residual | peak RSS [MB] |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    for r in rows:
        print(
            f"| {r['n']} | {r['route']} | {r['time_s']:.1f} | {r['cpu_s']:.1f} | {r['lbfgs']} | "
            f"{r['newton']} | {r['strain']:.4e} | {r['phi']:.4f} | {r['Z']:.3f} | "
            f"{r['rattlers']:.3f} | {r['residual']:.1e} | {r['peak_rss_MB']:.0f} |"
        )
    times = {(r["n"], r["route"]): r["time_s"] for r in rows}
    for n in sizes:
        if (n, "lu") in times and (n, "cg") in times:
            print(f"n = {n}: time cg/lu = {times[n, 'cg'] / times[n, 'lu']:.2f}")


def properties(n, seeds):
    m = STAINLESS_304
    c_n = 2 * m.youngs_modulus / (1 - m.poisson_ratio**2)
    eps = (6 * STRESS / c_n) ** (2 / 3)
    phi_sc = np.pi / 6 * (1 - eps)
    t0 = time.perf_counter()
    sc = measure(
        lone_column(6, 1e-3, eps),
        m,
        STRESS,
        T,
        T_REF,
        packing_fraction=phi_sc,
        coordination=6.0,
        area=4e-6,
        lateral="locked",
    )
    eq22 = float(alpha_tilde_eq22(STRESS, T, T_REF, m.expansion, c_n, phi_sc, 6.0))
    print(
        json.dumps(
            {
                "packing": "sc",
                "time_s": time.perf_counter() - t0,
                "alpha_tilde_eq22": eq22,
                **sc.__dict__,
            }
        ),
        flush=True,
    )
    for seed in seeds:
        t0 = time.perf_counter()
        g = generate_packing(PackingSpec(n=n, seed=seed, stress=STRESS))
        t1 = time.perf_counter()
        s = g.stats
        try:
            e = measure(
                g.packing,
                m,
                STRESS,
                T,
                T_REF,
                packing_fraction=s.packing_fraction,
                coordination=s.coordination,
                solver_rtol=SOLVER_RTOL,
            )
        except RuntimeError as err:  # reported, not hidden: the seed has no row
            print(json.dumps({"packing": "random", "n": n, "seed": seed, "error": str(err)}))
            continue
        print(
            json.dumps(
                {
                    "packing": "random",
                    "n": n,
                    "seed": seed,
                    "generate_s": t1 - t0,
                    "time_s": time.perf_counter() - t1,
                    "phi": s.packing_fraction,
                    "Z": s.coordination,
                    "rattlers": s.rattler_fraction,
                    **e.__dict__,
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    args = sys.argv[1:]
    solve = "--solve" in args
    args = [a for a in args if a != "--solve"]
    routes = ["default"]
    if "--newton" in args:
        k = args.index("--newton")
        routes = args[k + 1].split(",")
        if not set(routes) <= set(ROUTES):
            sys.exit(f"--newton: routes are {', '.join(ROUTES)}, got {args[k + 1]}")
        del args[k : k + 2]
    if args and args[0] == "--properties":
        properties(int(args[1]), [int(a) for a in args[2:]] or [1, 2, 3, 4, 5])
    elif args and args[0] == "--one":
        print(json.dumps(one(int(args[1]), solve, routes[0])), flush=True)
    else:
        bench([int(a) for a in args] or [100, 1000], solve, routes)
