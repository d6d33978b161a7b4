"""The pipeline on a real single-node SLURM cluster, through profiles/slurm.

The cluster (``tests/slurm_cluster.py``) runs munged, slurmctld and slurmd from Debian's
packages for this module and is stopped, daemon by daemon and by PID, when it ends. The
executor asks ``squeue`` for job states (there is no accounting database).
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from slurm_cluster import DEFAULT_CONF, INSTALL, MISSING, SlurmCluster, alive

pytestmark = [pytest.mark.slurm, pytest.mark.workflow]

ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = ROOT / "config" / "test.yaml"
PROFILE = ROOT / "profiles" / "slurm"
TIMEOUT_S = 900
#: The 2-rank cases: one per engine (the grid's hottest, most compressed one).
MPI_CASE = "eps0.05_dT1000"


def _unavailable(reason: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"CI must run the SLURM tests: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    if MISSING:
        _unavailable(f"{', '.join(MISSING)} not installed (run as root: {INSTALL})")
    if os.geteuid() != 0:
        _unavailable("the test cluster's daemons run as root")
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        _unavailable("the SLURM executor plugin is missing: pip install -e '.[slurm]'")
    if DEFAULT_CONF.exists():
        _unavailable(f"{DEFAULT_CONF} exists: this machine has a SLURM configuration of its own")

    def interrupted(signum, frame):  # a SIGTERM (timeout, CI cancel) still stops the daemons
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, interrupted)
    c = SlurmCluster(tmp_path_factory.mktemp("slurm"))
    try:
        with c:
            yield c
    finally:
        signal.signal(signal.SIGTERM, previous)
        left = {name: pid for name, pid in c.pids().items() if alive(pid)}
        assert not left, f"daemons still running after stop: {left}"
        assert not DEFAULT_CONF.is_symlink()


def _env(cluster: SlurmCluster) -> dict[str, str]:
    """The cluster's client environment with this tree first on the jobs' PYTHONPATH."""
    env = cluster.env()
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    return env


def _snakemake(workdir: Path, env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(ROOT / "Snakefile"),
        "--directory",
        str(workdir),
        "--configfile",
        str(TEST_CONFIG),
        *args,
    ]
    proc = subprocess.run(
        cmd, capture_output=True, text=True, env=env, timeout=TIMEOUT_S, check=False
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-6000:]
    return proc


def _on_slurm(cluster: SlurmCluster, workdir: Path, *args: str) -> subprocess.CompletedProcess:
    return _snakemake(
        workdir,
        _env(cluster),
        "--profile",
        str(PROFILE),
        "--slurm-status-command",
        "squeue",
        "--slurm-init-seconds-before-status-checks",
        "2",
        "--slurm-logdir",
        str(workdir / "slurm-logs"),
        "--slurm-keep-successful-logs",
        *args,
    )


def _jobs(cluster: SlurmCluster) -> dict[str, dict[str, str]]:
    """Every job the cluster still lists: id → state, tasks, CPUs and comment (rule)."""
    out = cluster.run("squeue", "-h", "-t", "all", "-O", "JobID:|,State:|,NumTasks:|,Comment:200")
    jobs = {}
    for line in out.stdout.splitlines():
        job, state, tasks, comment = (f.strip() for f in line.split("|", 3))
        jobs[job] = {"state": state, "tasks": tasks, "comment": comment}
    return jobs


@pytest.fixture(scope="module")
def local_run(tmp_path_factory) -> Path:
    workdir = tmp_path_factory.mktemp("local")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    _snakemake(workdir, env, "--cores", "2")
    return workdir


@pytest.fixture(scope="module")
def slurm_run(cluster, tmp_path_factory) -> tuple[Path, dict, float]:
    workdir = tmp_path_factory.mktemp("on-slurm")
    before = set(_jobs(cluster))
    start = time.perf_counter()
    _on_slurm(cluster, workdir)
    elapsed = time.perf_counter() - start
    jobs = {k: v for k, v in _jobs(cluster).items() if k not in before}
    return workdir, jobs, elapsed


def test_the_cluster_runs_a_two_task_job(cluster, tmp_path):
    out = tmp_path / "out.txt"
    cluster.run("sbatch", "--wait", "-n", "2", "-o", str(out), "--wrap", "srun hostname")
    assert out.read_text().split() == [cluster.node] * 2


def test_the_test_config_on_slurm_gives_the_local_tables_byte_for_byte(slurm_run, local_run):
    workdir, jobs, _ = slurm_run
    assert jobs, "no SLURM job was submitted"
    assert {j["state"] for j in jobs.values()} == {"COMPLETED"}, jobs
    rules = " ".join(j["comment"] for j in jobs.values())
    for rule in ("dem_batch", "model_curves", "claims", "dem_validation", "cross_engine"):
        assert rule in rules, rules
    local = sorted(p.name for p in (local_run / "results" / "tables").iterdir())
    remote = sorted(p.name for p in (workdir / "results" / "tables").iterdir())
    assert remote == local
    assert "cross_engine.csv" in local
    for name in local:
        a = (local_run / "results" / "tables" / name).read_bytes()
        b = (workdir / "results" / "tables" / name).read_bytes()
        assert a == b, f"{name} differs between the local and the SLURM run"


def _record(workdir: Path, engine: str) -> dict:
    return json.loads(
        (workdir / "results" / "dem" / engine / MPI_CASE / "record.json").read_text()
    )["result"]


def test_two_rank_cases_run_as_slurm_tasks_under_srun_and_equal_serial(
    cluster, local_run, tmp_path
):
    np2 = tmp_path / "np2.yaml"
    np2.write_text("dem:\n  np: 2\n  batch: 1\n")  # one case per job
    before = set(_jobs(cluster))
    config = yaml.safe_load(TEST_CONFIG.read_text())["dem"]
    order = [f"eps{e:g}_dT{t:g}" for e in config["strains"] for t in config["thermal_loads"]]
    batch = order.index(MPI_CASE)
    targets = [f"results/dem/{e}/batch{batch}.json" for e in ("lammps", "liggghts")]
    # targets first: every word after --configfile is read as another config file
    _on_slurm(cluster, tmp_path, *targets, "--configfile", str(TEST_CONFIG), str(np2))
    jobs = {k: v for k, v in _jobs(cluster).items() if k not in before}
    runs = [j for j in jobs.values() if "dem_batch" in j["comment"]]
    assert len(runs) == 2, jobs
    assert all(j["tasks"] == "2" and j["state"] == "COMPLETED" for j in runs), runs
    for engine, tol in (("lammps", 1e-9), ("liggghts", 1e-6)):
        case_dir = tmp_path / "results" / "dem" / engine / MPI_CASE
        run = json.loads((case_dir / "run.json").read_text())
        assert Path(run["command"][0]).name == "srun", run
        assert run["np"] == 2
        screen = (case_dir / "screen.txt").read_text()
        assert " on 2 procs " in screen, screen[-2000:]
        two, one = _record(tmp_path, engine), _record(local_run, engine)
        for key in ("force_N", "heat_W"):
            assert abs(two[key] / one[key] - 1.0) <= tol, (engine, key, two[key], one[key])
        t2, t1 = two["temperatures_K"], one["temperatures_K"]
        assert max(abs(a - b) for a, b in zip(t2, t1, strict=True)) <= 1e3 * tol
