"""Time per random-bed state by method: the network solver, LAMMPS and LIGGGHTS side by side.

``python benchmarks/bench_random_states.py N SEED [ENGINE ...] [--stress S] [--tolerance X]
[--heat-tolerance H] [--heating-step D] [--max-steps M] [--cases DIR] [--compare C]`` generates the n = N bed of SEED at σ = S (default 1 MPa; 304SS, p = 0.1) and measures its effective properties at T = 340 K
(T_ref = 300 K) through ``report.random_beds``: the network solver's ``random_states`` and,
per engine (default lammps liggghts), ``dem_states`` (every steady state run in the engine,
tolerance X, default 1e-9, the heat measures' H, default X, each run at most M steps, default 3·10⁶, σ matched to 1e-5; the network reference under the engine's conductance
law inside), both along the constant-σ heating path in steps ≤ D K (default the
pipeline's ``random.heating_step``, 50 K). One JSON line per method with its time, runs, engine steps, β/α and the DEM
row's ``network_deviation``, then the times as ratios to the network solver's, all from this
one run. The DEM rows are checked by C (``random.dem.compare``: ``measurement``, the default,
or ``states``, with the row's ``state_deviation`` and ``path_fork`` printed). Case
directories go to a temporary directory, or under DIR/<engine> to be kept (with a
mismatch's ``fork.json``).
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

from analysis.dem.case import RunControl
from analysis.dem.engines import REGISTRY
from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.models.effective_properties import HEATING_STEP
from analysis.report.random_beds import DEM_COMPARISONS, dem_states, random_states

T_REF, T = 300.0, 340.0


def main(
    n: int,
    seed: int,
    engines: list[str],
    stress: float,
    tolerance: float,
    heat_tolerance: float | None,
    heating_step: float,
    max_steps: int,
    cases_dir: Path | None = None,
    compare: str = DEM_COMPARISONS[0],
) -> None:
    spec = PackingSpec(n=n, seed=seed, stress=stress, polydispersity=0.1)
    t0 = time.perf_counter()
    bed = generate_packing(spec).packing
    print(json.dumps({"generate_s": round(time.perf_counter() - t0, 1), "n": n, "seed": seed,
                      "stress_Pa": stress}))  # fmt: skip
    beds = {stress: (bed, spec)}
    t0 = time.perf_counter()
    (row,) = random_states(beds, [T], T_REF, heating_step=heating_step)
    times = {"network": time.perf_counter() - t0}
    print(json.dumps({"method": "network", "time_s": round(times["network"], 2),
                      "beta/alpha": row["beta_per_K"] / row["expansion_per_K"],
                      "error": row["error"]}), flush=True)  # fmt: skip
    for engine in engines:
        with tempfile.TemporaryDirectory(prefix=f"states-{engine}-") as tmp:
            root = Path(tmp) if cases_dir is None else cases_dir / engine
            t0 = time.perf_counter()
            rows, cases = dem_states(
                beds,
                [T],
                T_REF,
                engine=engine,
                root=root,
                conductance=REGISTRY[engine].law,
                control=RunControl(tolerance, max_steps=max_steps, heat_tolerance=heat_tolerance),
                rtol=1e-4,
                stress_rtol=1e-5,
                heating_step=heating_step,
                compare=compare,
            )
            times[engine] = time.perf_counter() - t0
        (dem,) = rows
        (records,) = cases.values()
        print(json.dumps({"method": engine, "time_s": round(times[engine], 1),
                          "runs": len(records), "steps": sum(r["steps"] for r in records),
                          "beta/alpha": dem["beta_per_K"] / dem["expansion_per_K"],
                          "network_deviation": dem["network_deviation"],
                          "state_deviation": dem["state_deviation"],
                          "path_fork": dem["path_fork"]}), flush=True)  # fmt: skip
    print(
        json.dumps(
            {"time_ratio_to_network": {k: round(v / times["network"], 1) for k, v in times.items()}}
        )
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("n", type=int, nargs="?", default=30)
    parser.add_argument("seed", type=int, nargs="?", default=1)
    parser.add_argument("engines", nargs="*", default=["lammps", "liggghts"])
    parser.add_argument("--stress", type=float, default=1e6)
    parser.add_argument("--tolerance", type=float, default=1e-9)
    parser.add_argument("--heat-tolerance", type=float, default=None)
    parser.add_argument("--heating-step", type=float, default=HEATING_STEP)
    parser.add_argument("--max-steps", type=int, default=3_000_000)
    parser.add_argument("--cases", type=Path, default=None)
    parser.add_argument("--compare", choices=DEM_COMPARISONS, default=DEM_COMPARISONS[0])
    args = parser.parse_args()
    main(
        args.n,
        args.seed,
        args.engines,
        args.stress,
        args.tolerance,
        args.heat_tolerance,
        args.heating_step,
        args.max_steps,
        args.cases,
        args.compare,
    )
