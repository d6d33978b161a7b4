"""The pipeline's friction study (``report.friction.friction_states``) on generated beds.

``python benchmarks/bench_friction_states.py [--n N] SEED:STRESS ...`` generates each n = N
bed (default 100; 304SS, p = 0.1) at STRESS [Pa] and runs the random.friction defaults in
LAMMPS (μ = 0 and 0.3; 1 K heating and 10⁻⁵ squeeze at a fixed gap; tolerance 10⁻⁹; the
frictionless row checked against the network solver, rtol 10⁻⁴). One JSON line per state:
its time, the frictionless row's network deviation, and the ratios with friction to without
of (∂σ/∂T)_L, (∂σ/∂ε)_T and the tangent β (or the error); then per σ the mean ± std of the
tangent-β ratio. Case directories go to a temporary directory.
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


def main(n: int, states: list[tuple[int, float]]) -> None:
    ratios = defaultdict(list)
    for seed, stress in states:
        spec = PackingSpec(n=n, seed=seed, stress=stress, polydispersity=0.1)
        bed = generate_packing(spec).packing
        out = {"n": n, "seed": seed, "stress_Pa": stress}
        t0 = time.perf_counter()
        try:
            with tempfile.TemporaryDirectory(prefix="friction-") as tmp:
                rows = friction_states(
                    {stress: (bed, spec)},
                    engine="lammps",
                    root=Path(tmp),
                    friction=0.3,
                    thermal_load=1.0,
                    t_ref=300.0,
                    strain=1e-5,
                    control=RunControl(1e-9, max_steps=3_000_000),
                    rtol=1e-4,
                )
        except (RuntimeError, ValueError) as exc:
            out["error"] = f"{type(exc).__name__}: {exc}"
        else:
            table = friction_table([rows])
            rough = table.iloc[1]
            ratios[stress].append(float(rough["tangent_beta_ratio"]))
            out |= {
                "network_deviation": float(table["network_deviation"].iloc[0]),
                "thermal_stress_ratio": float(rough["thermal_stress_ratio"]),
                "stiffness_ratio": float(rough["stiffness_ratio"]),
                "tangent_beta_ratio": float(rough["tangent_beta_ratio"]),
            }
        out["time_s"] = round(time.perf_counter() - t0, 1)
        print(json.dumps(out), flush=True)
    for stress, values in sorted(ratios.items()):
        v = np.array(values)
        spread = v.std(ddof=1) if v.size > 1 else 0.0
        print(json.dumps({"stress_Pa": stress, "states": int(v.size),
                          "tangent_beta_ratio": f"{v.mean():.3f} ± {spread:.3f}"},
                         ensure_ascii=False))  # fmt: skip


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("states", nargs="+", help="SEED:STRESS")
    parser.add_argument("--n", type=int, default=100)
    args = parser.parse_args()
    main(args.n, [(int(s.split(":")[0]), float(s.split(":")[1])) for s in args.states])
