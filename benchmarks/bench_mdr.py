"""The paper's chain in LAMMPS with the elasto-plastic ``mdr`` normal model, beside the PMA.

Run from the project root: ``python benchmarks/bench_mdr.py [--expansions additive,reset,none]``
(serial, one core, about 2 minutes for the default set).

For N = 10, R = 1 mm, 304SS (σ_y = 215 MPa, mdr's yield stress Y = σ_y), rigid walls (mdr's
walls are rigid flats) and T1 = T_ref = 300 K, at ε = 0.005 and 0.05 and ΔT = 0 (the
isothermal compression), 40 and 1000 K: the mdr chain's wall force F and heat Q
(``analysis.dem.engines.lammps.MDRChain``, monotonic loading, then the heating ramp) under
each thermal-expansion rule, beside the PMA with rigid walls under ``hertz`` and under
``thornton`` (p_y = 1.6 σ_y, and p_y = 2.75 σ_y, the mdr model's mean pressure on its yield
surface at small overlap, Y (1.75 e^{-4.4 δ/R} + 1)). Prints one markdown table.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from analysis.dem.engines.lammps import MDR_EXPANSIONS, MDRChain, simulate_mdr_chain
from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain, solve_pma

N, R, T1 = 10, 1e-3, 300.0
LOADS = [(0.005, 0.0), (0.005, 40.0), (0.005, 1000.0), (0.05, 0.0), (0.05, 40.0), (0.05, 1000.0)]
#: mdr's mean pressure on its yield surface at small overlap over Y (1.75 + 1).
MDR_YIELD_PRESSURE = 2.75


def main() -> None:
    """Run the mdr chains and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--expansions", default=",".join(MDR_EXPANSIONS))
    args = parser.parse_args()
    expansions = [e for e in args.expansions.split(",") if e]
    chain = Chain.uniform(N, R, STAINLESS_304)
    print(
        "| ε | ΔT [K] | expansion | F mdr [N] | F loaded [N] | Q mdr [W] | F thornton 1.6 [N] "
        "| F thornton 2.75 [N] | F hertz [N] | Q thornton [W] | Q hertz [W] | steps | s |"
    )
    print("|" + "---|" * 13)
    for strain, dt in LOADS:
        kw = {"wall": "rigid"}
        hertz = solve_pma(chain, strain, T1, T1 + dt, **kw)
        low = solve_pma(chain, strain, T1, T1 + dt, normal_law="thornton", **kw)
        high = solve_pma(
            chain, strain, T1, T1 + dt, normal_law="thornton",
            yield_pressure_factor=MDR_YIELD_PRESSURE, **kw,
        )  # fmt: skip
        for expansion in expansions if dt else ["none"]:
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                mdr = simulate_mdr_chain(
                    MDRChain(strain, T1, T1 + dt, expansion=expansion), Path(tmp)
                )
                wall = time.perf_counter() - start
            print(
                f"| {strain:g} | {dt:g} | {expansion} | {mdr.force_N:.4f} | "
                f"{mdr.loaded_force_N:.4f} | {mdr.heat_W:.5g} | {low.force_N:.4f} | "
                f"{high.force_N:.4f} | {hertz.force_N:.2f} | {low.heat_W:.5g} | "
                f"{hertz.heat_W:.5g} | {mdr.steps} | {wall:.1f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
