"""The network solver's steady states of a random-bed measurement, re-run in the DEM engines.

``python benchmarks/bench_dem_states.py N SEEDS STRESSES [ENGINE ...]`` (SEEDS and STRESSES
comma-separated, e.g. ``500 2,3 1e6,1e7,1e8 lammps liggghts``) generates each n = N bed
(304SS, p = 0.1) at each σ, measures it at T = 340 K (T_ref = 300 K) with the network solver
(``effective_properties.measure``) while recording every state it solves, then runs three of
those states in each engine, each from the same start as the network solver
(``dem.effective.EngineSolver``, tolerance 1e-9, step limit 3·10⁶) under the engine's
conductance law (the network states are re-solved under that law first):

- ``ref``: the bed at T_ref carrying σ (the gap L(σ, T_ref) of β);
- ``heated``: the bed at T carrying σ on the constant-σ path (the gap L(σ, T) of β);
- ``gradient``: the T_ref state with T2 − T1 = 1 K (the heat flow of k_eff).

One JSON line per (seed, σ, engine, state): DEM − network relative difference of the wall
force and heat flow, the largest overlap difference over the contacts closed in both
relative to the mean overlap, the closed contacts of each (network, DEM, both), the largest
overlap of a contact closed in one of them only (relative to the mean overlap), steps and
time; then per (seed, σ, engine) the bound on β's relative error these imply,
(|Δσ_ref| + |Δσ_T|)/(M ΔT β) with M the measured (∂σ/∂ε)_T. Case directories go to a
temporary directory. This is the full measurement's cost cut to three engine runs per
state: the DEM re-runs the network's states instead of searching its own gaps
(``report.random_beds.dem_states`` does the full search, 7 runs per state).
"""

import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from analysis.dem.case import Laws, RunControl
from analysis.dem.effective import EngineSolver
from analysis.dem.engines import REGISTRY
from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.geometry.packing import Packing
from analysis.models.effective_properties import measure, network_solver

T_REF, T = 300.0, 340.0
CONTROL = RunControl(1e-9, max_steps=3_000_000)


def recorded_measure(packing: Packing, spec: PackingSpec, stats: Any, law: str) -> tuple:
    """``measure`` with the network solver under ``law``, every call recorded."""
    solve = network_solver(spec.material, conductance_law=law)
    calls = []

    def recording(p: Packing, t_cold: float, t_hot: float, t_ref: float):
        state = solve(p, t_cold, t_hot, t_ref)
        calls.append((p, t_cold, t_hot, t_ref, state))
        return state

    props = measure(
        packing,
        spec.material,
        spec.stress,
        T,
        T_REF,
        packing_fraction=stats.packing_fraction,
        coordination=stats.coordination,
        solver=recording,
        tangents="reference",
    )
    gradient = next(i for i, c in enumerate(calls) if c[1] != c[2])
    # measure's order with the tangents at T_ref: T_ref search, heated tangent, squeeze,
    # gradient, then the search at T (its last call the heated state)
    states = {"ref": calls[gradient - 3], "heated": calls[-1], "gradient": calls[gradient]}
    return props, states


def compare(network, dem) -> dict[str, float]:
    """Relative DEM − network differences of one state."""
    index = {tuple(p): k for k, p in enumerate(network.pairs.tolist())}
    common = [(index[tuple(p)], k) for k, p in enumerate(dem.pairs.tolist()) if tuple(p) in index]
    net_gamma = network.overlaps_m[[a for a, _ in common]]
    dem_gamma = dem.overlaps_m[[b for _, b in common]]
    mean = float(np.mean(net_gamma))
    # contacts closed in one state only: their overlap in the state that has them
    only = np.concatenate([np.delete(network.overlaps_m, [a for a, _ in common]),
                           np.delete(dem.overlaps_m, [b for _, b in common])])  # fmt: skip
    return {
        "force_rel": abs(dem.force_N / network.force_N - 1.0),
        "heat_rel": abs(dem.heat_W / network.heat_W - 1.0) if network.heat_W else None,
        "overlap_rel": float(np.max(np.abs(dem_gamma - net_gamma)) / mean),
        "contacts": [len(network.pairs), len(dem.pairs), len(common)],
        "unshared_overlap_rel": float(np.max(only) / mean) if only.size else 0.0,
    }


def main(n: int, seeds: list[int], stresses: list[float], engines: list[str]) -> None:
    for seed in seeds:
        for stress in stresses:
            spec = PackingSpec(n=n, seed=seed, stress=stress, polydispersity=0.1)
            t0 = time.perf_counter()
            generated = generate_packing(spec)
            head = {"n": n, "seed": seed, "stress_Pa": stress}
            print(
                json.dumps({**head, "generate_s": round(time.perf_counter() - t0, 1)}), flush=True
            )
            for engine in engines:
                law = REGISTRY[engine].law
                t0 = time.perf_counter()
                try:
                    props, states = recorded_measure(generated.packing, spec, generated.stats, law)
                except RuntimeError as exc:  # reported, not hidden: no reference, no DEM run
                    print(json.dumps({**head, "engine": engine, "network_error": str(exc)}))
                    continue
                alpha = spec.material.expansion
                print(json.dumps({**head, "engine": engine, "conductance_law": law,
                                  "network_s": round(time.perf_counter() - t0, 1),
                                  "beta/alpha": props.beta / alpha,
                                  "stiffness_Pa": props.stiffness}), flush=True)  # fmt: skip
                laws = Laws(spec.material, "same", law)
                stress_error = 0.0
                with tempfile.TemporaryDirectory(prefix=f"dem-states-{engine}-") as tmp:
                    for name, (p, t_cold, t_hot, t_ref, net) in states.items():
                        solver = EngineSolver(engine, Path(tmp) / name, laws, CONTROL)
                        t0 = time.perf_counter()
                        dem = solver(p, t_cold, t_hot, t_ref)
                        diff = compare(net, dem)
                        if name != "gradient":
                            stress_error += diff["force_rel"] * stress
                        print(json.dumps({**head, "engine": engine, "state": name, **diff,
                                          "steps": solver.records[0]["steps"],
                                          "time_s": round(time.perf_counter() - t0, 1)}),
                              flush=True)  # fmt: skip
                bound = stress_error / (props.stiffness * (T - T_REF) * props.beta)
                print(json.dumps({**head, "engine": engine, "beta_rel_bound": bound}), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    main(
        int(args[0]) if args else 500,
        [int(s) for s in (args[1] if len(args) > 1 else "2,3").split(",")],
        [float(s) for s in (args[2] if len(args) > 2 else "1e6,1e7,1e8").split(",")],
        args[3:] or ["lammps", "liggghts"],
    )
