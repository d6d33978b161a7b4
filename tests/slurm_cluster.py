"""A single-node SLURM cluster for the tests, from Debian's ``slurm-wlm`` and ``munge``.

``SlurmCluster(root)`` writes a munge key and a ``slurm.conf`` into ``root`` and starts
munged, slurmctld and slurmd in the foreground as children of this process, so that each
daemon is known by its PID and stopped by it. Process tracking is ``proctrack/linuxproc``
(no cgroups), there is no accounting (``accounting_storage/none``), and the node has the
CPUs and memory that ``slurmd -C`` reports for this machine. Clients (``sbatch``,
``squeue``, ``srun``, the Snakemake SLURM executor) find the cluster through the
``SLURM_CONF`` variable of ``cluster.env()``; the system's own SLURM and munge
configuration is not read, and ``/run/munge`` is not touched; ``/etc/slurm/slurm.conf``,
which must not exist, is a link to the generated file while the cluster runs (commands
inside the executor's jobs look there; ``DEFAULT_CONF``).

Needs root (slurmd runs jobs as their submitting user). ``MISSING`` names the executables
(and the PMIx library srun needs for Open MPI ranks) that are absent; ``INSTALL`` is
the command that installs them.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import time
from collections.abc import Mapping
from pathlib import Path

DAEMONS = {"munged": "munge", "slurmctld": "slurm-wlm", "slurmd": "slurm-wlm"}
CLIENTS = ("sbatch", "squeue", "sinfo", "scancel", "srun", "scontrol")
INSTALL = "apt-get update && apt-get install -y slurm-wlm munge libpmix-dev"
#: Finished jobs stay visible to ``squeue`` this long: the executor's status query needs
#: at least 3 × its first status interval (there is no accounting database to ask).
MIN_JOB_AGE_S = 600
#: Where SLURM commands look when ``SLURM_CONF`` is unset. The executor's job step runs
#: its command with ``SLURM_CONF`` removed, so an ``srun`` inside a job finds the cluster
#: only here: while the cluster runs this is a link to its ``slurm.conf`` (never a file
#: of the machine's own, which makes ``start`` refuse).
DEFAULT_CONF = Path("/etc/slurm/slurm.conf")


def _find(name: str) -> str | None:
    return shutil.which(name) or next(
        (str(p) for d in ("/usr/sbin", "/sbin") if (p := Path(d) / name).is_file()), None
    )


def _has_pmix() -> bool:
    """slurm's mpi/pmix plugin (srun of Open MPI ranks) loads the unversioned libpmix.so."""
    return any(Path("/usr/lib").glob("*/libpmix.so")) or Path("/usr/lib/libpmix.so").exists()


MISSING = [n for n in (*DAEMONS, *CLIENTS) if _find(n) is None]
if not _has_pmix():
    MISSING.append("libpmix.so (libpmix-dev)")


class ClusterError(RuntimeError):
    """A daemon did not start, or the node did not become idle."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def node_hardware() -> dict[str, int]:
    """``CPUs`` and ``RealMemory`` (MB) of this machine, as ``slurmd -C`` detects them."""
    out = subprocess.run(
        [_find("slurmd") or "slurmd", "-C"], capture_output=True, text=True, check=True
    ).stdout
    found = dict(re.findall(r"(CPUs|RealMemory)=(\d+)", out))
    return {k: int(v) for k, v in found.items()}


class SlurmCluster:
    """munged + slurmctld + slurmd on this host, configured and logged under ``root``."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.node = socket.gethostname().split(".")[0]
        self.procs: dict[str, subprocess.Popen] = {}
        self.conf = self.root / "slurm.conf"
        self.munge_socket = self.root / "munge" / "munge.socket"
        self.hardware = node_hardware()
        self.linked = False

    # -- configuration -------------------------------------------------------------------
    def env(self, base: Mapping[str, str] | None = None) -> dict[str, str]:
        """``base`` (default ``os.environ``) with ``SLURM_CONF`` pointing at this cluster."""
        env = dict(os.environ if base is None else base)
        env["SLURM_CONF"] = str(self.conf)
        # an outer allocation's variables would leak into the cluster's jobs
        for key in [k for k in env if k.startswith(("SLURM_", "SBATCH_", "SRUN_"))]:
            if key != "SLURM_CONF":
                del env[key]
        return env

    def _write_config(self) -> None:
        for sub in ("munge", "state", "spool", "log"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        (self.root / "munge").chmod(0o700)
        key = self.root / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        hw = self.hardware
        r = self.root
        lines = [
            "ClusterName=alphatilde",
            f"SlurmctldHost={self.node}(127.0.0.1)",
            f"SlurmctldPort={_free_port()}",
            f"SlurmdPort={_free_port()}",
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={self.munge_socket}",
            f"StateSaveLocation={r / 'state'}",
            f"SlurmdSpoolDir={r / 'spool'}",
            f"SlurmctldPidFile={r / 'slurmctld.pid'}",
            f"SlurmdPidFile={r / 'slurmd.pid'}",
            f"SlurmctldLogFile={r / 'log' / 'slurmctld.log'}",
            f"SlurmdLogFile={r / 'log' / 'slurmd.log'}",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "JobCompType=jobcomp/none",
            "SchedulerType=sched/backfill",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core_Memory",
            "MpiDefault=pmi2",
            "ReturnToService=2",
            f"MinJobAge={MIN_JOB_AGE_S}",
            "KillWait=5",
            "InactiveLimit=0",
            "SlurmctldTimeout=30",
            "SlurmdTimeout=30",
            f"NodeName={self.node} NodeAddr=127.0.0.1 CPUs={hw['CPUs']} "
            f"RealMemory={hw['RealMemory']} State=UNKNOWN",
            f"PartitionName=debug Nodes={self.node} Default=YES MaxTime=INFINITE State=UP",
        ]
        self.conf.write_text("\n".join(lines) + "\n")

    # -- processes ------------------------------------------------------------------------
    def _spawn(self, name: str, args: list[str]) -> None:
        log = (self.root / "log" / f"{name}.out").open("w")
        self.procs[name] = subprocess.Popen(
            [_find(name) or name, *args],
            stdout=log,
            stderr=subprocess.STDOUT,
            env=self.env(),
            start_new_session=True,
        )
        log.close()

    def _wait(self, what: str, ready, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for name, proc in self.procs.items():
                if proc.poll() is not None:
                    raise ClusterError(f"{name} exited ({proc.returncode}): {self.logs()}")
            if ready():
                return
            time.sleep(0.2)
        raise ClusterError(f"{what} not reached in {timeout:g} s: {self.logs()}")

    def start(self, timeout: float = 60) -> SlurmCluster:
        """Start the three daemons and wait until the node is idle."""
        if DEFAULT_CONF.is_symlink() and not DEFAULT_CONF.exists():
            DEFAULT_CONF.unlink()  # left by a test cluster that is gone
        if DEFAULT_CONF.exists() or DEFAULT_CONF.is_symlink():
            raise ClusterError(f"{DEFAULT_CONF} exists: this machine has a SLURM of its own")
        self._write_config()
        DEFAULT_CONF.parent.mkdir(parents=True, exist_ok=True)
        DEFAULT_CONF.symlink_to(self.conf)
        self.linked = True
        m = self.root / "munge"
        self._spawn(
            "munged",
            [
                "--foreground",
                "--force",
                f"--socket={self.munge_socket}",
                f"--key-file={m / 'munge.key'}",
                f"--pid-file={m / 'munged.pid'}",
                f"--seed-file={m / 'munged.seed'}",
                f"--log-file={self.root / 'log' / 'munged.log'}",
            ],
        )
        self._wait("munge socket", self.munge_socket.exists, timeout)
        self._spawn("slurmctld", ["-D", "-i", "-f", str(self.conf)])
        self._wait("slurmctld answering", lambda: self._ok("scontrol", "ping"), timeout)
        self._spawn("slurmd", ["-D", "-N", self.node, "-f", str(self.conf)])
        self._wait("node idle", lambda: self.node_state() == "idle", timeout)
        return self

    def _ok(self, *cmd: str) -> bool:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=self.env(), check=False)
        return proc.returncode == 0 and "DOWN" not in proc.stdout

    def run(self, *cmd: str, check: bool = True) -> subprocess.CompletedProcess:
        """A client command (``squeue``, ``sbatch``, …) against this cluster."""
        return subprocess.run(cmd, capture_output=True, text=True, env=self.env(), check=check)

    def node_state(self) -> str:
        proc = self.run("sinfo", "-h", "-N", "-n", self.node, "-o", "%T", check=False)
        return proc.stdout.strip().rstrip("*") if proc.returncode == 0 else ""

    def pids(self) -> dict[str, int]:
        return {name: proc.pid for name, proc in self.procs.items()}

    def logs(self) -> str:
        parts = []
        for path in sorted((self.root / "log").glob("*")):
            text = path.read_text(errors="replace")[-1500:]
            parts.append(f"--- {path.name}\n{text}")
        return "\n".join(parts)

    def stop(self, timeout: float = 30) -> None:
        """Cancel every job, then stop slurmd, slurmctld and munged, each by its PID."""
        if "slurmctld" in self.procs and self.procs["slurmctld"].poll() is None:
            self.run("scancel", "--full", "--user", str(os.getuid()), check=False)
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                out = self.run("squeue", "-h", "-t", "PD,R,CG", "-o", "%i", check=False)
                if out.returncode != 0 or not out.stdout.strip():
                    break
                time.sleep(0.5)
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.get(name)
            if proc is None or proc.poll() is not None:
                continue
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout)
        if self.linked and DEFAULT_CONF.is_symlink():
            DEFAULT_CONF.unlink()
            self.linked = False

    def __enter__(self) -> SlurmCluster:
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc: object) -> None:
        self.stop()


def alive(pid: int) -> bool:
    """Whether ``pid`` is a running (not zombie) process, read from ``ps``."""
    out = subprocess.run(
        ["ps", "-o", "stat=", "-p", str(pid)], capture_output=True, text=True, check=False
    ).stdout.strip()
    return bool(out) and not out.startswith("Z")
