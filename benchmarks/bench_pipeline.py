"""Pipeline overhead: the main job's wall time next to the compute it contains.

Runs the workflow of a checkout (default: this one) on a config into a fresh directory,
then, in this process and on the same machine, the model tables and claims it computes
(``compute_models``). Printed side by side from one run:

* wall: the ``snakemake --cores 2`` wall time of the whole main job (report excluded);
* engine: the engines' own wall time, summed over every DEM case (``run.json``);
* models: the model tables and claims, computed in-process;
* ratio = wall / (engine + models): how much of the job is outside the physics;
* per-case overhead: wall time of a DEM case outside its engine (batched runs log it).

Run from the project root: ``python benchmarks/bench_pipeline.py [--repo DIR] [--config F]``;
``--repo`` runs another checkout's pipeline (e.g. a previous main) for a before/after
comparison; the model compute is always this checkout's (the models are the same).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def run_pipeline(repo: Path, config: Path, workdir: Path) -> float:
    """Wall time [s] of ``snakemake --cores 2`` of ``repo`` on ``config`` in ``workdir``."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(repo / "Snakefile")]
    cmd += ["--directory", str(workdir), "--configfile", str(config), "--cores", "2", "-q"]
    env = dict(os.environ, PYTHONPATH=str(repo))
    start = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def engine_seconds(workdir: Path) -> tuple[float, int]:
    """Sum of the engines' wall times over every case, and the number of cases."""
    runs = list((workdir / "results" / "dem").glob("*/*/run.json"))
    return sum(json.loads(p.read_text())["wall_time_s"] for p in runs), len(runs)


def case_overheads(workdir: Path) -> list[float]:
    """Per-case wall time outside the engine, from the batch logs (empty if unbatched)."""
    pattern = re.compile(r"outside the engine ([0-9.]+) s")
    logs = (workdir / "results" / "logs" / "dem").glob("*/batch*.log")
    return [float(m.group(1)) for p in logs for m in pattern.finditer(p.read_text())]


def compute_models(config_path: Path) -> float:
    """Seconds to compute, in this process, the model tables and claims the pipeline's
    model jobs compute (the DEM tables, a few milliseconds, are left out so that checkouts
    with other record formats compare alike)."""
    from analysis.models.solve import Setup
    from analysis.report import claims, tables

    base = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    over = yaml.safe_load(config_path.read_text()) or {}
    for key, value in over.items():
        base[key] = {**base[key], **value} if isinstance(value, dict) else value
    c = base
    start = time.perf_counter()
    setup = Setup.from_config(c)
    tables.model_curves(
        setup,
        tables.grid(c["curves"]["strain"]),
        tables.grid(c["curves"]["thermal_load"]),
        c["curves"]["figure_thermal_loads"],
        c["curves"]["figure_strains"],
    )
    tables.ratio_map(setup, tables.grid(c["map"]["strain"]), tables.grid(c["map"]["thermal_load"]))
    loads = [
        (e, t) for e in c["curves"]["figure_strains"] for t in c["curves"]["figure_thermal_loads"]
    ]
    tables.displacement_profiles(setup, loads)
    tables.alpha_tilde_table(
        setup, tables.grid(c["curves"]["strain"]), c["curves"]["alpha_tilde_thermal_loads"]
    )
    tables.readings_sensitivity(setup, [tuple(x) for x in c["sensitivity_loads"]])
    claim_loads = claims.ClaimLoads.from_config(c["curves"], c["map"])
    table = claims.claims_table(setup, claim_loads)
    claims.claims_by_readings(setup, claim_loads, table)
    return time.perf_counter() - start


def main() -> None:
    """Run the pipeline once and print wall, compute and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repo", type=Path, default=ROOT, help="checkout whose pipeline runs")
    parser.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="alphatilde-bench-") as tmp:
        workdir = Path(tmp)
        wall = run_pipeline(args.repo.resolve(), args.config.resolve(), workdir)
        engine, n_cases = engine_seconds(workdir)
        models = compute_models(args.config.resolve())
        overheads = case_overheads(workdir)
    load = os.getloadavg()[0]
    print(f"pipeline of {args.repo} on {args.config.name} (load average at the end {load:.1f})")
    print(
        f"{'wall s':>8} {'engine s':>9} {'models s':>9} {'compute s':>10} {'ratio':>6} {'cases':>6}"
    )
    compute = engine + models
    print(
        f"{wall:8.1f} {engine:9.1f} {models:9.1f} {compute:10.1f} {wall / compute:6.2f} {n_cases:6d}"
    )
    if overheads:
        print(
            f"per-case overhead outside the engine: mean {statistics.mean(overheads):.3f} s, "
            f"max {max(overheads):.3f} s over {len(overheads)} cases"
        )


if __name__ == "__main__":
    main()
