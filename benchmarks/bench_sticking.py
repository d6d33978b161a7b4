"""The sticking limit of Coulomb friction over many random beds (``models.sticking``).

``python benchmarks/bench_sticking.py --sizes 100 300 --seeds 1 2 3 4 5 --stresses 1e6 1e7 1e8``
generates each bed (304SS, p = 0.1) at each σ, solves its network state at T_ref = 300 K
and the linear response with and without a Mindlin spring at every contact. One JSON line
per bed: the times of the generation, the network solve and the two linear responses
(measured side by side in this process), the state's smallest stiffness eigenvalue, and the
ratios with springs to without of the
tangent β under a pushed wall, of (∂σ/∂T)_L, of the pushed-wall stiffness and of the
friction study's squeeze stiffness (an error line for a bed whose frictionless state has a
negative mode, and so no tangent); then per (n, σ) their mean ± std over the seeds.
Each line (and each summary) also carries the bed's φ, Z, rattler fraction and its
frictionless tangents: β/α, (∂σ/∂T)_L and the pushed-wall stiffness.
``--jamming skip`` generates without the jamming gap (``PackingSpec.jamming``: the same
packings, no ε), which is what makes n ≥ 3000 affordable.
"""

import argparse
import json
import time
from collections import defaultdict

import numpy as np

from analysis.geometry.generate import JAMMING_METHODS, PackingSpec, generate_packing
from analysis.materials import STAINLESS_304
from analysis.models.network import solve_network
from analysis.models.sticking import tangent_response

RATIOS = ("beta", "thermal_stress", "stiffness", "reset_stiffness")
#: The bed's own values, also summarised per (n, σ).
BED = (
    "packing_fraction",
    "coordination",
    "rattler_fraction",
    "frictionless_beta_over_alpha",
    "frictionless_thermal_stress_Pa_per_K",
    "frictionless_stiffness_Pa",
)


def _mean_std(values: list[float], fmt: str) -> str:
    """Mean ± sample standard deviation (0 for one value), both in format ``fmt``."""
    v = np.array(values)
    spread = v.std(ddof=1) if v.size > 1 else 0.0
    return f"{v.mean():{fmt}} ± {spread:{fmt}}"


def main(sizes: list[int], seeds: list[int], stresses: list[float], jamming: str) -> None:
    values: dict[tuple[int, float], dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for n in sizes:
        for stress in stresses:
            for seed in seeds:
                out: dict[str, object] = {"n": n, "seed": seed, "stress_Pa": stress}
                t0 = time.perf_counter()
                try:
                    spec = PackingSpec(
                        n=n, seed=seed, stress=stress, polydispersity=0.1, jamming=jamming
                    )
                    generated = generate_packing(spec)
                    packing = generated.packing
                    t1 = time.perf_counter()
                    state = solve_network(packing, STAINLESS_304, 300.0, 300.0, t_ref=300.0)
                    t2 = time.perf_counter()
                    smooth = tangent_response(packing, state, STAINLESS_304, sticking=False)
                    t3 = time.perf_counter()
                    rough = tangent_response(packing, state, STAINLESS_304, sticking=True)
                    t4 = time.perf_counter()
                except (RuntimeError, ValueError) as exc:
                    out["error"] = f"{type(exc).__name__}: {exc}"
                    print(json.dumps(out), flush=True)
                    continue
                ratios = {
                    "beta": rough.tangent_beta_per_K / smooth.tangent_beta_per_K,
                    "thermal_stress": rough.thermal_stress_coefficient_Pa_per_K
                    / smooth.thermal_stress_coefficient_Pa_per_K,
                    "stiffness": rough.stiffness_Pa / smooth.stiffness_Pa,
                    "reset_stiffness": rough.reset_stiffness_Pa / smooth.stiffness_Pa,
                }
                for key, value in ratios.items():
                    values[n, stress][key].append(value)
                out |= {f"{k}_ratio": round(v, 5) for k, v in ratios.items()}
                stats = generated.stats
                bed = {
                    "packing_fraction": stats.packing_fraction,
                    "coordination": stats.coordination,
                    "rattler_fraction": stats.rattler_fraction,
                    "frictionless_beta_over_alpha": smooth.tangent_beta_per_K
                    / STAINLESS_304.expansion,
                    "frictionless_thermal_stress_Pa_per_K": smooth.thermal_stress_coefficient_Pa_per_K,
                    "frictionless_stiffness_Pa": smooth.stiffness_Pa,
                }
                for key, value in bed.items():
                    values[n, stress][key].append(value)
                out |= {
                    **bed,
                    "steps": generated.steps,
                    "min_eigenvalue_N_m": state.min_eigenvalue_N_m,
                    "generate_s": round(t1 - t0, 2),
                    "network_s": round(t2 - t1, 3),
                    "frictionless_linear_s": round(t3 - t2, 3),
                    "sticking_linear_s": round(t4 - t3, 3),
                }
                print(json.dumps(out), flush=True)
    for (n, stress), by in sorted(values.items()):
        summary: dict[str, object] = {"n": n, "stress_Pa": stress, "seeds": len(by["beta"])}
        for key in RATIOS:
            summary[f"{key}_ratio"] = _mean_std(by[key], ".3f")
        for key in BED:
            summary[key] = _mean_std(by[key], ".4g")
        print(json.dumps(summary, ensure_ascii=False), flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--stresses", type=float, nargs="+", default=[1e6, 1e7, 1e8])
    parser.add_argument("--jamming", choices=JAMMING_METHODS, default=JAMMING_METHODS[0])
    args = parser.parse_args()
    main(args.sizes, args.seeds, args.stresses, args.jamming)
