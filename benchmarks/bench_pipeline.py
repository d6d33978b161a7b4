"""Pipeline overhead: the main job's wall time next to the compute it contains.

Runs the workflow of a checkout (default: this one) on a config into a fresh directory and
prints, from that one run:

* wall: the ``snakemake --cores 2`` wall time of the whole main job (report excluded);
* engine: the engines' own wall time, summed over every DEM case (``run.json``);
* models: the model tables, claims and DEM tables, summed over their jobs: each job's log
  ends with ``compute <s> s``, the time its script spent after its imports
  (``workflow/scripts/script_log.py``);
* figures: the same for the figures job (drawing and writing PNG and SVG);
* random: of the models, the random packings' generation and network-solver jobs
  (``random_packing``, ``random_properties``, ``sc_properties``), summed, and the DEM
  measurement of the random.dem states (``random_dem``: its engines' runs inside);
* ratio = wall / (engine + models + figures): how much of the job is outside the work
  itself (job start-up, imports, scheduling); also without the figures, as ``ratio_phys``;
* per-case overhead: wall time of a DEM case outside its engine (batched runs log it), and
  of it the time spent solving its exact references (the PMA and the network solver);
* jobs: how many ran, the sum of their wall times (start to finish in the Snakemake log, 1 s
  resolution) and the last job to start, with its start and finish.

Run from the project root: ``python benchmarks/bench_pipeline.py [--repo DIR] [--config F]``;
``--repo`` runs another checkout's pipeline for a before/after comparison (its jobs must
log their compute the same way).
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

ROOT = Path(__file__).resolve().parents[1]


def run_pipeline(repo: Path, config: Path, workdir: Path) -> float:
    """Wall time [s] of ``snakemake --cores 2`` of ``repo`` on ``config`` in ``workdir``."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(repo / "Snakefile")]
    cmd += ["--directory", str(workdir), "--configfile", str(config), "--cores", "2"]
    env = dict(os.environ, PYTHONPATH=str(repo))
    start = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def engine_seconds(workdir: Path) -> tuple[float, int]:
    """Sum of the engines' wall times over every case, and the number of cases."""
    runs = list((workdir / "results" / "dem").glob("*/*/run.json"))
    return sum(json.loads(p.read_text())["wall_time_s"] for p in runs), len(runs)


def case_overheads(workdir: Path) -> list[tuple[float, float]]:
    """Per case: wall time outside the engine, and of it the exact references' solves (the
    PMA and the network solver, model compute done in the batch), from the batch logs."""
    pattern = re.compile(r"outside the engine ([0-9.]+) s \(exact references ([0-9.]+) s\)")
    logs = (workdir / "results" / "logs" / "dem").glob("*/batch*.log")
    return [
        (float(m.group(1)), float(m.group(2)))
        for p in logs
        for m in pattern.finditer(p.read_text())
    ]


def job_compute(workdir: Path) -> dict[str, float]:
    """Seconds of compute per job log (``compute <s> s``, last line), by log name, the
    random packings' jobs (one log per packing in ``random_packing/``,
    ``random_properties/``) summed per rule; the DEM batches (whose engines
    ``engine_seconds`` counts) are left out."""
    pattern = re.compile(r"^compute ([0-9.]+) s$", re.MULTILINE)
    logs = workdir / "results" / "logs"
    out: dict[str, float] = {}
    paths = [*logs.glob("*.log"), *logs.glob("random_*/*.log")]
    for path in paths:
        found = pattern.findall(path.read_text())
        if not found:
            raise RuntimeError(f"{path}: no 'compute <s> s' line (job failed or not logged)")
        name = path.stem if path.parent == logs else path.parent.name
        out[name] = out.get(name, 0.0) + float(found[-1])
    return out


def job_walls(workdir: Path) -> list[tuple[str, float, float]]:
    """(rule, start, finish) [s from the first start] of every job in the run's Snakemake log."""
    log = sorted((workdir / ".snakemake" / "log").glob("*.snakemake.log"))[0].read_text()
    stamp, start, finish, rules = None, {}, {}, {}
    lines = log.splitlines()
    for k, line in enumerate(lines):
        if m := re.fullmatch(r"\[(.*)\]", line):
            stamp = time.mktime(time.strptime(m.group(1), "%a %b %d %H:%M:%S %Y"))
        elif m := re.match(r"(?:local)?rule (\w+):", line):
            job = next(re.search(r"jobid: (\d+)", x) for x in lines[k:] if "jobid:" in x)
            start[job.group(1)], rules[job.group(1)] = stamp, m.group(1)
        elif m := re.match(r"Finished jobid: (\d+)", line):
            finish[m.group(1)] = stamp
    first = min(start.values())
    return sorted(
        (rules[j], start[j] - first, finish[j] - first) for j in start if rules[j] != "all"
    )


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
        jobs = job_compute(workdir)
        overheads = case_overheads(workdir)
        walls = job_walls(workdir)
    figures = jobs.pop("figures", 0.0)
    models = sum(jobs.values())
    random = sum(jobs.get(k, 0.0) for k in ("random_packing", "random_properties", "sc_properties"))
    random_dem = jobs.get("random_dem", 0.0)
    load = os.getloadavg()[0]
    print(f"pipeline of {args.repo} on {args.config.name} (load average at the end {load:.1f})")
    print("compute per job [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in sorted(jobs.items())))
    head = ("wall s", "engine s", "models s", "figures s", "compute s", "ratio", "ratio_phys")
    print(" ".join(f"{h:>10}" for h in head), f"{'cases':>6}")
    compute = engine + models + figures
    values = (wall, engine, models, figures, compute)
    print(
        " ".join(f"{v:10.1f}" for v in values),
        f"{wall / compute:10.2f} {wall / (engine + models):10.2f} {n_cases:6d}",
    )
    print(
        f"of the models, the random packings' network jobs: {random:.1f} s, "
        f"their DEM measurement (random_dem): {random_dem:.1f} s"
    )
    last = max(walls, key=lambda w: w[1])
    print(
        f"jobs: {len(walls)}, their wall times summed {sum(f - s for _, s, f in walls):.0f} s; "
        f"last to start: {last[0]} at {last[1]:.0f} s, finished at {last[2]:.0f} s"
    )
    if overheads:
        outside = [o for o, _ in overheads]
        rest = [o - r for o, r in overheads]
        refs = [r for _, r in overheads]
        print(
            f"per-case time outside the engine: mean {statistics.mean(outside):.3f} s, "
            f"max {max(outside):.3f} s over {len(outside)} cases; of it the exact "
            f"references (PMA, network solver) mean {statistics.mean(refs):.3f} s; "
            f"the rest (input, parsing, record) mean {statistics.mean(rest):.3f} s, "
            f"max {max(rest):.3f} s"
        )


if __name__ == "__main__":
    main()
