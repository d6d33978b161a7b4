"""LAMMPS engine benchmark: time to steady state, cost of the expansion update, and the
speed-up of the automatic heat-capacity scaling over the physical heat capacity.

Run from the project root: ``python benchmarks/bench_lammps.py`` (serial, one core).

* Steady state: for N = 10, 50, 200 (ε = 0.05 and 0.005, ΔT = 1000 K) the steps and the
  engine wall time (the ``lmp`` process, start-up included) to convergence at tol 1e-6.
* Expansion update: seconds per step with radii reset every 10 steps (the default) and
  every step, against the same case with the update switched off (expansion_every=0).
* Heat-capacity scaling: a run with the physical heat capacity needs ~10⁷ times more
  steps than can be afforded, so it is extrapolated: the same case is run to convergence
  with the automatic scale multiplied by 1, 4, 16 and 64; log(steps) is fitted against
  log(scale) and the fit is evaluated at the physical scale (1/auto times the automatic
  one). The per-step cost does not depend on the heat capacity, so the step ratio is the
  time ratio.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from analysis.dem import DEMCase, choose_numerics, simulate


def run(**kw):
    with tempfile.TemporaryDirectory() as tmp:
        return simulate(DEMCase(t_cold=300.0, t_hot=1300.0, **kw), Path(tmp))


def steady_state() -> None:
    print("steady state (tol 1e-6, serial)")
    print(f"{'N':>5} {'strain':>7} {'steps':>8} {'engine s':>9} {'us/step':>8} {'target':>8}")
    for n, target in ((10, 1.0), (50, None), (200, 20.0)):
        for strain in (0.05, 0.005):
            r = run(n_particles=n, strain=strain)
            goal = f"<= {target:g} s" if target else ""
            per_step = 1e6 * r.wall_time_s / r.steps
            print(
                f"{n:>5} {strain:>7} {r.steps:>8} {r.wall_time_s:>9.3f} {per_step:>8.1f} {goal:>8}"
            )


def expansion_cost() -> None:
    print("\nexpansion update cost (seconds per step relative to no update; target <= 1.3)")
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
        auto = choose_numerics(DEMCase(n_particles=n, strain=0.05, t_cold=300.0, t_hot=1300.0))
        scales, steps = [], []
        for f in factors:
            r = run(n_particles=n, strain=0.05, heat_capacity_scale=f * auto.heat_capacity_scale)
            scales.append(r.heat_capacity_scale)
            steps.append(r.steps)
            print(f"  N={n:<4} scale {r.heat_capacity_scale:.3e}: {r.steps:>8} steps")
        slope, intercept = np.polyfit(np.log(scales), np.log(steps), 1)
        physical = math.exp(intercept)  # fit at scale = 1 (physical heat capacity)
        speedup = physical / steps[0]
        print(
            f"  N={n:<4} steps ∝ scale^{slope:.3f}; physical heat capacity ≈ {physical:.3e} steps;"
            f" speed-up of the automatic scaling ≈ {speedup:.3e} (1/scale = "
            f"{1 / scales[0]:.3e})"
        )


if __name__ == "__main__":
    steady_state()
    expansion_cost()
    heat_capacity_speedup()
