"""The two contact means of α̃ (docs/assumptions.md RB10) from one set of steady states.

``python benchmarks/bench_contact_mean.py N SEEDS [STRESS ...] [--dt DT] [--method M]``
generates the n = N bed of each seed in SEEDS (comma-separated) at each STRESS [Pa]
(default 1e6; 304SS, p = 0.1), and measures it at T = 300 K + DT (default 40) with
``measure`` twice, ``contact_mean`` ``force`` then ``number``, through one memo of the
state solver (the network solver, or with ``--method lammps``/``liggghts`` every state run in
that engine: tolerance 1e-9, σ matched to 1e-5), so both rows are built from the same
states and differ only in ε_c. One JSON line per bed and stress (ε_c ratio, α̃/α and β/α under
each mean, contacts changed at constant σ, time), then per stress the seed mean ± std of
α̃/α under each mean. The second pass runs no solver (its ``solver_calls`` is 0).
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.dem.case import Laws, RunControl
from analysis.dem.effective import EngineSolver
from analysis.dem.engines import REGISTRY
from analysis.geometry.generate import PackingSpec, generate_packing, packing_statistics
from analysis.geometry.packing import Packing
from analysis.models.effective_properties import (
    CONTACT_MEANS,
    StateSolver,
    SteadyState,
    measure,
    network_solver,
)

T_REF = 300.0


class Memo:
    """A state solver that runs ``solver`` once per distinct input and counts the runs."""

    def __init__(self, solver: StateSolver) -> None:
        self.solver, self.cache, self.calls = solver, {}, 0

    def __call__(self, p: Packing, t_cold: float, t_hot: float, t_ref: float) -> SteadyState:
        key = (p.positions.tobytes(), p.radii_ref.tobytes(), tuple(p.box_hi), t_cold, t_hot)
        if key not in self.cache:
            self.calls += 1
            self.cache[key] = self.solver(p, t_cold, t_hot, t_ref)
        return self.cache[key]


def main(n: int, seeds: list[int], stresses: list[float], dt: float, method: str) -> None:
    alpha = {mean: {s: [] for s in stresses} for mean in CONTACT_MEANS}
    with tempfile.TemporaryDirectory(prefix="contact-mean-") as tmp:
        for seed in seeds:
            for stress in stresses:
                spec = PackingSpec(n=n, seed=seed, stress=stress, polydispersity=0.1)
                bed = generate_packing(spec).packing
                stats = packing_statistics(bed, spec.material)
                if method == "network":
                    memo, extra = Memo(network_solver(spec.material)), {}
                else:
                    laws = Laws(spec.material, "same", REGISTRY[method].law)
                    root = Path(tmp) / f"seed{seed}_sigma{stress:g}"
                    control = RunControl(1e-9, max_steps=3_000_000)
                    memo, extra = (
                        Memo(EngineSolver(method, root, laws, control)),
                        {"stress_rtol": 1e-5},
                    )
                out = {"method": method, "n": n, "seed": seed, "stress_Pa": stress, "dT_K": dt}
                for mean in CONTACT_MEANS:
                    calls, t0 = memo.calls, time.perf_counter()
                    try:
                        props = measure(
                            bed,
                            spec.material,
                            stress,
                            T_REF + dt,
                            T_REF,
                            solver=memo,
                            contact_mean=mean,
                            packing_fraction=stats.packing_fraction,
                            coordination=stats.coordination,
                            **extra,
                        )
                    except (RuntimeError, ValueError) as exc:
                        out["error"] = f"{type(exc).__name__}: {exc}"
                        break
                    a = spec.material.expansion
                    alpha[mean][stress].append(props.alpha_tilde / a)
                    out[mean] = {
                        "contact_strain_ratio": props.contact_strain_ratio,
                        "alpha_tilde/alpha": props.alpha_tilde / a,
                        "beta/alpha": props.beta / a,
                        "constant_stress_changes": props.constant_stress_changes,
                        "pair_contacts": props.pair_contacts,
                        "solver_calls": memo.calls - calls,
                        "time_s": round(time.perf_counter() - t0, 1),
                    }
                print(json.dumps(out), flush=True)
    for stress in stresses:
        summary = {"stress_Pa": stress, "seeds": len(alpha["force"][stress])}
        for mean in CONTACT_MEANS:
            values = np.array(alpha[mean][stress])
            if values.size:
                summary[f"{mean}: alpha_tilde/alpha"] = (
                    f"{values.mean():.4f} ± {values.std(ddof=1) if values.size > 1 else 0.0:.4f}"
                )
        print(json.dumps(summary, ensure_ascii=False))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("n", type=int)
    parser.add_argument("seeds", help="comma-separated seeds")
    parser.add_argument("stresses", type=float, nargs="*", default=[1e6])
    parser.add_argument("--dt", type=float, default=40.0)
    parser.add_argument("--method", default="network", choices=["network", *REGISTRY])
    args = parser.parse_args()
    main(args.n, [int(s) for s in args.seeds.split(",")], args.stresses, args.dt, args.method)
