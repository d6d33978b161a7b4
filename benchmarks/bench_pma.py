"""PMA solver cost against a straightforward dense-Jacobian Newton solve, side by side.

Run: ``python benchmarks/bench_pma.py``. The baseline solves the full discrete system of
Eqs 1, 2 and 6 — force and heat balance of every particle in the unknowns (x_m, T_m) — with
``scipy.optimize.root(method="hybr")`` (MINPACK's dense finite-difference Newton, as
``fsolve``), started from the affinely compressed chain with a linear temperature profile.
Both solutions are compared so the speed-up is between equal answers.
"""

from __future__ import annotations

import time

import numpy as np
from scipy import optimize

from analysis.contact import conductance, hertz_force, reduced_modulus, reduced_radius
from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain, solve_pma

STRAIN, T1, T2 = 0.005, 300.0, 1300.0


def dense_newton(n: int) -> tuple[float, float, float]:
    """Solve the chain with the dense baseline; returns (seconds, F, Q)."""
    s = STAINLESS_304
    r0 = 1e-3
    gap = 2 * n * r0 * (1 - STRAIN)
    e_wall = reduced_modulus(s.youngs_modulus, s.poisson_ratio, s.youngs_modulus, s.poisson_ratio)
    x_ref = (2 * np.arange(1, n + 1) - 1) * r0
    f_scale = 400.0
    q_scale = 0.3

    def contacts(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, t = z[:n] * r0, z[n:] * 1000.0
        r = r0 * (1 + s.expansion * (t - T1))
        ra = np.concatenate(([np.inf], r))
        rb = np.concatenate((r, [np.inf]))
        centres = np.concatenate(([0.0], x, [gap]))
        reach = np.concatenate(([0.0], r)) + np.concatenate((r, [0.0]))
        gamma = reach - np.diff(centres)
        rr = reduced_radius(ra, rb)
        f = hertz_force(e_wall, rr, gamma)
        nodes = np.concatenate(([T1], t, [T2]))
        q = conductance("batchelor-obrien", s.conductivity, s.conductivity, ra, rb, gamma)
        return f, q * np.diff(nodes)

    def residual(z: np.ndarray) -> np.ndarray:
        f, q = contacts(z)
        return np.concatenate((np.diff(f) / f_scale, np.diff(q) / q_scale))

    z0 = np.concatenate((x_ref * (1 - STRAIN) / r0, (T1 + (T2 - T1) * x_ref / (2 * n * r0)) / 1000))
    start = time.perf_counter()
    sol = optimize.root(residual, z0, method="hybr", options={"xtol": 1e-13})
    elapsed = time.perf_counter() - start
    if not sol.success:
        raise RuntimeError(f"baseline failed at N={n}: {sol.message}")
    f, q = contacts(sol.x)
    return elapsed, float(np.mean(f)), float(np.mean(q))


def pma_time(n: int, repeat: int) -> tuple[float, float, float]:
    """Best-of-``repeat`` wall time of ``solve_pma``; returns (seconds, F, Q)."""
    chain = Chain.uniform(n, 1e-3, STAINLESS_304)
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        res = solve_pma(chain, STRAIN, T1, T2)
        best = min(best, time.perf_counter() - start)
    return best, res.force_N, res.heat_W


def main() -> None:
    print(f"PMA benchmark: ε = {STRAIN}, T1 = {T1} K, T2 = {T2} K, 304 SS, R_ref = 1 mm")
    print(f"{'N':>9} {'solve_pma [s]':>14} {'dense Newton [s]':>17} {'speed-up':>9} {'|ΔF/F|':>9}")
    for n in (10, 100, 300, 1000):
        t_fast, f_fast, _ = pma_time(n, repeat=5)
        t_dense, f_dense, _ = dense_newton(n)
        print(
            f"{n:>9} {t_fast:>14.4g} {t_dense:>17.4g} {t_dense / t_fast:>9.0f} {abs(f_dense / f_fast - 1):>9.1e}"
        )
    for n in (10_000, 100_000, 1_000_000):
        t_fast, _, _ = pma_time(n, repeat=3)
        print(f"{n:>9} {t_fast:>14.4g} {'(not run: O(N^3))':>17}")
    t6, _, _ = pma_time(1_000_000, repeat=1)
    verdict = "met" if t6 < 2.0 else "NOT met"
    print(f"target N = 10^6 in < 2 s: {t6:.3f} s ({verdict})")


if __name__ == "__main__":
    main()
