"""DEM engine benchmark: time to steady state, cost of the expansion update, and the
speed-up of the automatic heat-capacity scaling over the physical heat capacity.

Run from the project root: ``python benchmarks/bench_dem.py [--engine lammps|liggghts|both]``
(serial, one core; default both, side by side).

* Steady state: for N = 10, 50, 200 (ε = 0.05 and 0.005, ΔT = 1000 K) the steps and the
  engine wall time (the engine process, start-up included) to convergence at tol 1e-6.
  Targets (LAMMPS): N = 10 in ≤ 1 s, N = 200 in ≤ 20 s.
* Expansion update: seconds per step with radii reset every 10 steps (the default) and
  every step, against the same case with the update switched off (expansion_every=0).
  Target (LAMMPS): ≤ 1.3× at the default cadence.
* Heat-capacity scaling: a run with the physical heat capacity needs ~10⁷ times more steps
  than can be afforded, so it is extrapolated: the same case is run to convergence with the
  automatic scale multiplied by 1, 4, 16 and 64; log(steps) is fitted against log(scale)
  and the fit is evaluated at the physical scale 1. The per-step cost does not depend on
  the heat capacity, so the step ratio is the time ratio.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np

from analysis.dem.api import check_case, simulate
from analysis.dem.case import DEMCase
from analysis.dem.numerics import choose_numerics
from analysis.dem.result import DEMResult

ENGINES = ("lammps", "liggghts")


def run(engine: str, **kw: object) -> DEMResult:
    with tempfile.TemporaryDirectory() as tmp:
        return simulate(DEMCase.lattice(t_cold=300.0, t_hot=1300.0, **kw), engine, Path(tmp))


def steady_state(engines: tuple[str, ...]) -> None:
    print("steady state (tol 1e-6, serial)")
    print(
        f"{'engine':>9} {'N':>5} {'strain':>7} {'steps':>8} {'engine s':>9} {'us/step':>8} {'target':>8}"
    )
    for n, target in ((10, 1.0), (50, None), (200, 20.0)):
        for strain in (0.05, 0.005):
            for engine in engines:
                r = run(engine, n_particles=n, strain=strain)
                goal = f"<= {target:g} s" if target and engine == "lammps" else ""
                per_step = 1e6 * r.wall_time_s / r.steps
                print(
                    f"{engine:>9} {n:>5} {strain:>7} {r.steps:>8} {r.wall_time_s:>9.3f}"
                    f" {per_step:>8.1f} {goal:>8}"
                )


def expansion_cost(engines: tuple[str, ...]) -> None:
    print("\nexpansion update cost (seconds per step relative to no update; LAMMPS target <= 1.3)")
    print(f"{'engine':>9} {'N':>5} {'every':>6} {'steps':>8} {'us/step':>8} {'ratio':>6}")
    for engine in engines:
        for n in (50, 200):
            base = run(engine, n_particles=n, strain=0.005, expansion_every=0)
            base_cost = base.wall_time_s / base.steps
            print(
                f"{engine:>9} {n:>5} {'off':>6} {base.steps:>8} {1e6 * base_cost:>8.1f} {1.0:>6.2f}"
            )
            for every in (10, 1):
                r = run(engine, n_particles=n, strain=0.005, expansion_every=every)
                cost = r.wall_time_s / r.steps
                print(
                    f"{engine:>9} {n:>5} {every:>6} {r.steps:>8} {1e6 * cost:>8.1f}"
                    f" {cost / base_cost:>6.2f}"
                )


def heat_capacity_speedup(engines: tuple[str, ...]) -> None:
    print("\nautomatic heat-capacity scaling vs physical heat capacity (extrapolated)")
    for engine in engines:
        for n, factors in ((10, (1, 4, 16, 64)), (50, (1, 4, 16))):
            case = DEMCase.lattice(n_particles=n, strain=0.05, t_cold=300.0, t_hot=1300.0)
            case = check_case(case, engine)
            auto = choose_numerics(case).heat_capacity_scale
            scales, steps = [], []
            for f in factors:
                r = run(engine, n_particles=n, strain=0.05, heat_capacity_scale=f * auto)
                scales.append(r.heat_capacity_scale)
                steps.append(r.steps)
                print(f"  {engine} N={n:<4} scale {r.heat_capacity_scale:.3e}: {r.steps:>8} steps")
            slope, intercept = np.polyfit(np.log(scales), np.log(steps), 1)
            physical = math.exp(intercept)  # the fit at scale = 1 (physical heat capacity)
            print(
                f"  {engine} N={n:<4} steps ∝ scale^{slope:.3f}; physical heat capacity ≈"
                f" {physical:.3e} steps; speed-up of the automatic scaling ≈"
                f" {physical / steps[0]:.3e} (1/scale = {1 / scales[0]:.3e})"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engine", choices=(*ENGINES, "both"), default="both")
    engine = parser.parse_args().engine
    engines = ENGINES if engine == "both" else (engine,)
    steady_state(engines)
    expansion_cost(engines)
    heat_capacity_speedup(engines)


if __name__ == "__main__":
    main()
