"""LIGGGHTS engine benchmark: time to steady state against LAMMPS, cost of the expansion
update, and the speed-up of the automatic heat-capacity scaling.

Run from the project root: ``python benchmarks/bench_liggghts.py`` (serial, one core).

* Steady state: for N = 10, 50, 200 (ε = 0.05 and 0.005, ΔT = 1000 K) the steps and the
  engine wall time (the ``liggghts`` process, start-up included) to convergence at tol
  1e-6, next to the LAMMPS engine on the same case (same numerics up to the conductance
  law, which LIGGGHTS makes ≈ 2.5 times larger).
* Expansion update: seconds per step with radii (and masses) reset every 10 steps (the
  default) and every step, against the same case with the update off (expansion_every=0).
* Heat-capacity scaling: the physical heat capacity needs far more steps than can be run,
  so the same case is run with the automatic scale times 1, 4, 16 and 64, log(steps) is
  fitted against log(scale) and the fit evaluated at scale 1 (the physical capacity).
  The per-step cost does not depend on the heat capacity, so the step ratio is the time
  ratio.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from analysis.dem import DEMCase, choose_numerics, simulate
from analysis.liggghts_engine import engine_case


def run(engine: str = "liggghts", **kw):
    with tempfile.TemporaryDirectory() as tmp:
        return simulate(DEMCase(engine=engine, t_cold=300.0, t_hot=1300.0, **kw), Path(tmp))


def steady_state() -> None:
    print("steady state (tol 1e-6, serial): LIGGGHTS vs LAMMPS")
    print(
        f"{'N':>5} {'strain':>7} {'steps':>8} {'engine s':>9} {'us/step':>8}"
        f" {'lmp steps':>10} {'lmp s':>7} {'time ratio':>10}"
    )
    for n in (10, 50, 200):
        for strain in (0.05, 0.005):
            r = run(n_particles=n, strain=strain)
            lmp = run("lammps", n_particles=n, strain=strain)
            print(
                f"{n:>5} {strain:>7} {r.steps:>8} {r.wall_time_s:>9.3f}"
                f" {1e6 * r.wall_time_s / r.steps:>8.1f} {lmp.steps:>10} {lmp.wall_time_s:>7.3f}"
                f" {r.wall_time_s / lmp.wall_time_s:>10.2f}"
            )


def expansion_cost() -> None:
    print("\nexpansion update cost (seconds per step relative to no update)")
    print(f"{'N':>5} {'every':>6} {'steps':>8} {'us/step':>8} {'ratio':>6}")
    for n in (50, 200):
        base = run(n_particles=n, strain=0.005, expansion_every=0)
        base_cost = base.wall_time_s / base.steps
        print(f"{n:>5} {'off':>6} {base.steps:>8} {1e6 * base_cost:>8.1f} {1.0:>6.2f}")
        for every in (10, 1):
            r = run(n_particles=n, strain=0.005, expansion_every=every)
            cost = r.wall_time_s / r.steps
            print(f"{n:>5} {every:>6} {r.steps:>8} {1e6 * cost:>8.1f} {cost / base_cost:>6.2f}")


def heat_capacity_speedup() -> None:
    print("\nautomatic heat-capacity scaling vs physical heat capacity (extrapolated)")
    for n, factors in ((10, (1, 4, 16, 64)), (50, (1, 4, 16))):
        base = DEMCase(engine="liggghts", n_particles=n, strain=0.05, t_cold=300.0, t_hot=1300.0)
        auto = choose_numerics(engine_case(base)).heat_capacity_scale
        scales, steps = [], []
        for f in factors:
            r = run(n_particles=n, strain=0.05, heat_capacity_scale=f * auto)
            scales.append(r.heat_capacity_scale)
            steps.append(r.steps)
            print(f"  N={n:<4} scale {r.heat_capacity_scale:.3e}: {r.steps:>8} steps")
        slope, intercept = np.polyfit(np.log(scales), np.log(steps), 1)
        physical = math.exp(intercept)
        print(
            f"  N={n:<4} steps ∝ scale^{slope:.3f}; physical heat capacity ≈ {physical:.3e} steps;"
            f" speed-up of the automatic scaling ≈ {physical / steps[0]:.3e}"
            f" (1/scale = {1 / scales[0]:.3e})"
        )


if __name__ == "__main__":
    steady_state()
    expansion_cost()
    heat_capacity_speedup()
