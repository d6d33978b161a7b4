"""The pipeline's friction study (``report.friction.friction_states``) on generated beds.

``python benchmarks/bench_friction_states.py [--n N] [--engine E] [--path P] SEED:STRESS ...``
generates each n = N bed (default 100; 304SS, p = 0.1) at STRESS [Pa] and runs the
random.friction defaults in engine E (default lammps) on heating path P (default
quasi-static): μ = 0 and 0.3; 1 K heating and 10⁻⁵ squeeze at a fixed gap; tolerance 10⁻⁹;
the frictionless row checked against the network solver, rtol 10⁻⁴. One JSON line per
state: its time, the frictionless row's network deviation, the ratios with friction to
without of (∂σ/∂T)_L, (∂σ/∂ε)_T and the tangent β, the frictional row's miss from the
sticking limit and the sticking limit's pushed-wall β ratio (or the error); then per σ the
mean ± std of the two β ratios. Case directories go to a temporary directory.
"""

import argparse
import json
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from analysis.dem.case import RunControl
from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.report.friction import friction_states, friction_table


def main(n: int, states: list[tuple[int, float]], engine: str, path: str) -> None:
    ratios, pushed = defaultdict(list), defaultdict(list)
    for seed, stress in states:
        spec = PackingSpec(n=n, seed=seed, stress=stress, polydispersity=0.1)
        bed = generate_packing(spec).packing
        out = {"n": n, "seed": seed, "stress_Pa": stress, "engine": engine, "path": path}
        t0 = time.perf_counter()
        try:
            with tempfile.TemporaryDirectory(prefix="friction-") as tmp:
                rows = friction_states(
                    {stress: (bed, spec)},
                    engine=engine,
                    root=Path(tmp),
                    friction=0.3,
                    thermal_load=1.0,
                    t_ref=300.0,
                    strain=1e-5,
                    control=RunControl(1e-9, max_steps=3_000_000),
                    rtol=1e-4,
                    path=path,
                )
        except (RuntimeError, ValueError) as exc:
            out["error"] = f"{type(exc).__name__}: {exc}"
        else:
            table = friction_table([rows])
            rough = table.iloc[1]
            ratios[stress].append(float(rough["tangent_beta_ratio"]))
            pushed[stress].append(float(rough["sticking_oedometric_beta_ratio"]))
            out |= {
                "network_deviation": float(table["network_deviation"].iloc[0]),
                "thermal_stress_ratio": float(rough["thermal_stress_ratio"]),
                "stiffness_ratio": float(rough["stiffness_ratio"]),
                "tangent_beta_ratio": float(rough["tangent_beta_ratio"]),
                "sticking_deviation": float(rough["sticking_deviation"]),
                "pushed_wall_beta_ratio": float(rough["sticking_oedometric_beta_ratio"]),
            }
        out["time_s"] = round(time.perf_counter() - t0, 1)
        print(json.dumps(out), flush=True)

    def spread(values: list[float]) -> str:
        v = np.array(values)
        return f"{v.mean():.3f} ± {v.std(ddof=1) if v.size > 1 else 0.0:.3f}"

    for stress in sorted(ratios):
        print(json.dumps({"stress_Pa": stress, "states": len(ratios[stress]),
                          "tangent_beta_ratio": spread(ratios[stress]),
                          "pushed_wall_beta_ratio": spread(pushed[stress])},
                         ensure_ascii=False))  # fmt: skip


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("states", nargs="+", help="SEED:STRESS")
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--engine", default="lammps")
    parser.add_argument("--path", default="quasi-static")
    args = parser.parse_args()
    states = [(int(s.split(":")[0]), float(s.split(":")[1])) for s in args.states]
    main(args.n, states, args.engine, args.path)
