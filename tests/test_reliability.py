"""Every bad input and fault alphatilde is tried with, and what must happen.

Each list below is a parametrisation: a trial is a test, and ``docs/reliability.md`` is
generated from the same lists (``python tests/test_reliability.py``), so the table states
exactly what the tests try. ``test_reliability_doc_is_current`` fails when it is stale.

Outcomes: a bad input is refused before any work with exit status 2 (CLI) or a
``ConfigError`` (pipeline), one line naming the parameter; an unusable file or directory
exits 3; a bad engine output or record raises naming the file, so nothing reaches a table.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import pandas as pd
import pytest
import yaml
from processes import processes_in

from analysis.cli import main
from analysis.dem.api import LOCK_FILE, locked, parse_case, simulate, write_case
from analysis.dem.case import DEMCase
from analysis.dem.errors import DEMError
from analysis.dem.reference import case_record
from analysis.materials import STAINLESS_304
from analysis.models.solve import MODELS, Setup, solve_model
from analysis.readings import Readings
from analysis.report.dem_tables import (
    RecordError,
    ValidationError,
    check_record,
    dem_tables,
    dem_validation,
    judge_validation,
    read_records,
)

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reliability.md"
TEST_CONFIG = ROOT / "config" / "test.yaml"
PYTHON = sys.executable


@dataclass(frozen=True)
class Trial:
    """One bad input or fault: what is tried and what must happen."""

    what: str
    outcome: str


def _cli_env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


# -- the CLI --------------------------------------------------------------------------

SOLVE_BASE = {"--strain": "0.005", "--t-cold": "300", "--t-hot": "1300"}

#: (flag, value, message): physical limits, the same for every model and for simulate.
PHYSICAL: list[tuple[str, str, str]] = [
    ("--strain", "1.5", r"strain must lie in \(0, 1\)"),
    ("--strain", "1", r"strain must lie in \(0, 1\)"),
    ("--strain", "0", r"strain must lie in \(0, 1\)"),
    ("--strain", "-0.1", r"strain must lie in \(0, 1\)"),
    ("--strain", "nan", "strain must be finite"),
    ("--strain", "inf", "strain must be finite"),
    ("--strain", "0.99", "largest contact overlap would be .* lower the strain"),
    ("--strain", "0.7", "largest contact overlap would be .* lower the strain"),
    ("--t-cold", "0", r"t_cold must be > 0 K"),
    ("--t-cold", "-1", r"t_cold must be > 0 K"),
    ("--t-cold", "nan", "t_cold must be finite"),
    ("--t-cold", "inf", "t_cold must be finite"),
    ("--t-cold", "20000", "t_cold must be <= 10000 K"),
    ("--t-hot", "0", r"t_hot must be > 0 K"),
    ("--t-hot", "-5", r"t_hot must be > 0 K"),
    ("--t-hot", "nan", "t_hot must be finite"),
    ("--t-hot", "-inf", "t_hot must be finite"),
    ("--t-hot", "1e6", "t_hot must be <= 10000 K"),
    ("--t-ref", "0", r"t_ref must be > 0 K"),
    ("--t-ref", "nan", "t_ref must be finite"),
    ("--t-ref", "2000", "do not fill the gap.* lower t_ref"),
    ("--t-ref", "1e5", "t_ref must be <= 10000 K"),
    ("--particles", "0", r"particles \(N\) must be an integer >= 1"),
    ("--particles", "-3", r"particles \(N\) must be an integer >= 1"),
    ("--particles", "1001", r"particles \(N\) must be <= 1000"),
    ("--particles", "1000000000", r"particles \(N\) must be <= 1000"),
    ("--radius", "0", "radius must be > 0 m"),
    ("--radius", "-1e-3", "radius must be > 0 m"),
    ("--radius", "nan", "radius must be finite"),
    ("--radius", "inf", "radius must be finite"),
    ("--radius", "1e300", r"radius must lie in \[1e-06, 1\] m"),
    ("--radius", "1e-300", r"radius must lie in \[1e-06, 1\] m"),
    ("--radius", "1e-7", r"radius must lie in \[1e-06, 1\] m"),
    ("--radius", "2", r"radius must lie in \[1e-06, 1\] m"),
]

LOADS = ["--t-cold", "300", "--t-hot", "1300"]
PMA = ["--model", "pma", *LOADS, "--strain", "0.005"]

#: (argv after ``solve``, message) refused by the parser: status 2, one line.
SOLVE_SYNTAX: list[tuple[list[str], str]] = [
    (["--model", "pma", *LOADS, "--strain", "abc"], "invalid float value: 'abc'"),
    (["--model", "pma", *LOADS, "--strain", ""], "invalid float value: ''"),
    ([*PMA, "--particles", "1.5"], "invalid int value: '1.5'"),
    ([*PMA, "--radius", "1 mm"], "invalid float value: '1 mm'"),
    (["--model", "fem", *LOADS, "--strain", "0.005"], "invalid choice: 'fem'"),
    ([*PMA, "--material", "steel"], "invalid choice: 'steel'"),
    ([*PMA, "--wall", "soft"], "invalid choice: 'soft'"),
    ([*PMA, "--conductance", "x"], "invalid choice: 'x'"),
    ([*PMA, "--packing-fraction", "x"], "invalid choice: 'x'"),
    ([*PMA, "--modulus", "x"], "invalid choice: 'x'"),
    ([*PMA, "--eq18-temperature", "x"], "invalid choice: 'x'"),
    ([*PMA, "--alpha-tilde", "eq24"], "invalid choice: 'eq24'"),
    ([*PMA, "--continuum-length", "x"], "invalid choice: 'x'"),
    ([*PMA, "--strain", "0.2"], "--strain: given more than once"),
    ([*PMA, "--model", "cma"], "--model: given more than once"),
    ([*PMA, "--json", "--json"], "--json: given more than once"),
    ([*PMA, "--t-hot", "400"], "--t-hot: given more than once"),
    ([*PMA, "--t-cold", "300"], "--t-cold: given more than once"),
    ([*PMA, "--radius", "1e-3", "--radius", "2e-3"], "--radius: given more than once"),
    ([*PMA, "--wall", "same", "--wall", "rigid"], "--wall: given more than once"),
    ([*PMA, "--foo", "1"], "unrecognized arguments: --foo"),
    ([*PMA, "extra"], "unrecognized arguments: extra"),
    ([*LOADS, "--strain", "0.005"], "the following arguments are required: --model"),
    (["--model", "pma", "--strain", "0.005", "--t-hot", "1300"], "required: --t-cold"),
]


def _solve_argv(model: str, flag: str, value: str) -> list[str]:
    args = {**SOLVE_BASE, flag: value}
    return ["solve", "--model", model, *[f"{k}={v}" for k, v in args.items()]]


def _one_error_line(err: str, pattern: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("alphatilde"), err
    assert "error: " in lines[0], err
    assert re.search(pattern, lines[0]), err


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize(("flag", "value", "message"), PHYSICAL)
def test_every_model_refuses_the_same_loads(model, flag, value, message, capsys):
    assert main(_solve_argv(model, flag, value)) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    _one_error_line(captured.err, message)


@pytest.mark.parametrize(("argv", "message"), SOLVE_SYNTAX)
def test_solve_syntax_errors_are_one_line(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["solve", *argv])
    assert exc.value.code == 2
    _one_error_line(capsys.readouterr().err, re.escape(message))


SIM_BASE = ["simulate", "--strain", "0.005", "--t-cold", "300", "--t-hot", "1300"]
SIM_BASE += ["--particles", "4", "--quiet"]

#: (extra simulate argv, exit status, message): refused before any engine runs.
SIMULATE_BAD: list[tuple[list[str], int, str]] = [
    (["--np", "0"], 2, r"np \(MPI ranks\) must be an integer >= 1"),
    (["--np", "-1"], 2, r"np \(MPI ranks\) must be an integer >= 1"),
    (["--np", "99"], 2, r"must be <= the \d+ available core\(s\), got 99; ask for --oversubscribe"),
    (["--np", "x"], 2, "invalid int value: 'x'"),
    (["--columns", "0", "1"], 2, "--columns NY must be an integer >= 1"),
    (["--columns", "1", "-1"], 2, "--columns NZ must be an integer >= 1"),
    (["--columns", "1000", "1000"], 2, "4000000 spheres: about 80 GB of memory, above the"),
    (["--columns", "3"], 2, "--columns: expected 2 arguments"),
    (["--columns", "1", "1", "--columns", "2", "2"], 2, "--columns: given more than once"),
    (["--max-memory-mb", "0.01"], 2, "4 spheres: about 0.08 MB of memory, above the 0.01 MB"),
    (["--max-time", "1e-9"], 2, "above the time budget of 1e-09 s"),
    (["--max-time", "0"], 2, "time budget must be a finite number of seconds > 0"),
    (["--max-time", "nan"], 2, "time budget must be a finite number of seconds > 0"),
    (["--progress-every", "0"], 2, "--progress-every must be > 0 s"),
    (["--tolerance", "0"], 2, "tolerance"),
    (["--tolerance", "-1"], 2, "tolerance"),
    (["--tolerance", "nan"], 2, "tolerance must be finite"),
    (["--tolerance", "1"], 2, "tolerance"),
    (["--max-steps", "-5"], 2, "max_steps"),
    (["--max-steps", "0"], 2, "max_steps"),
    (["--lateral-pitch", "-1"], 2, "lateral_pitch"),
    (["--lateral-pitch", "nan"], 2, "lateral_pitch must be finite"),
    (["--engine", "gromacs"], 2, "invalid choice: 'gromacs'"),
    (["--engine", "liggghts", "--wall", "rigid"], 2, "LIGGGHTS walls"),
    (["--engine", "lammps", "--conductance", "liggghts"], 2, "conductance"),
    (["--material", "304ss-t"], 2, "the DEM engines hold conductivity"),
    (["--packing", "/nonexistent/packing.data"], 2, "packing.data: cannot read the data file"),
    (["--packing", str(ROOT / "README.md")], 2, "README.md: header: no 'N atoms' line"),
    (["--quiet"], 2, "--quiet: given more than once"),
    (["--np", "1", "--np", "1"], 2, "--np: given more than once"),
    (["--workdir", str(ROOT / "README.md")], 3, "README.md exists and is not a directory"),
    (["--workdir", "/proc/x"], 3, "cannot create workdir /proc/x: No such file or directory"),
    (["--workdir", "/dev/null/x"], 3, "cannot create workdir /dev/null/x: Not a directory"),
]


@pytest.mark.parametrize(("flag", "value", "message"), PHYSICAL)
def test_simulate_refuses_the_model_limits_before_any_work(flag, value, message, capsys, tmp_path):
    argv = [*SIM_BASE, "--workdir", str(tmp_path / "w")]
    if flag in argv:
        i = argv.index(flag)
        del argv[i : i + 2]
    assert main([*argv, f"{flag}={value}"]) == 2
    _one_error_line(capsys.readouterr().err, message)
    assert not (tmp_path / "w").exists()


@pytest.mark.parametrize(("extra", "code", "message"), SIMULATE_BAD)
def test_simulate_refuses_bad_options_before_any_work(extra, code, message, capsys, tmp_path):
    argv = [*SIM_BASE, *extra]
    if "--workdir" not in extra:
        argv += ["--workdir", str(tmp_path / "w")]
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code
    assert status == code
    _one_error_line(capsys.readouterr().err, message)
    assert not (tmp_path / "w").exists()


def test_simulate_refuses_a_directory_it_did_not_write(tmp_path, capsys):
    (tmp_path / "thesis.tex").write_text("irreplaceable")
    assert main([*SIM_BASE, "--workdir", str(tmp_path)]) == 3
    _one_error_line(capsys.readouterr().err, r"holds 1 file\(s\) alphatilde did not write")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thesis.tex"]


def test_simulate_refuses_a_directory_in_use(tmp_path, capsys):
    workdir = tmp_path / "w"
    workdir.mkdir()
    with locked(workdir):
        assert main([*SIM_BASE, "--workdir", str(workdir)]) == 3
    _one_error_line(capsys.readouterr().err, "is in use by another alphatilde run")
    assert sorted(p.name for p in workdir.iterdir()) == [LOCK_FILE]


#: (what, call, message): library calls refused by the same validation.
LIBRARY_BAD: list[tuple[str, Callable[[], object], str]] = [
    ("solve_model with Material(expansion=1.0)",
     lambda: solve_model("cma", 0.005, 300.0, 1300.0, material=replace(STAINLESS_304, expansion=1.0)),
     r"expansion must lie in \[-0.001, 0.001\] 1/K, got 1.0"),
    ("Setup with Material(expansion=-0.01)",
     lambda: Setup(replace(STAINLESS_304, expansion=-0.01), 10, 1e-3, 300.0, 300.0),
     r"expansion must lie in \[-0.001, 0.001\] 1/K"),
    ("Setup with n_particles 5000", lambda: Setup(STAINLESS_304, 5000, 1e-3, 300.0, 300.0),
     "n_particles must be <= 1000"),
    ("Setup with radius 1e300", lambda: Setup(STAINLESS_304, 10, 1e300, 300.0, 300.0),
     r"radius must lie in \[1e-06, 1\] m"),
    ("solve_model icma at T2 = 1e6 K", lambda: solve_model("icma", 0.005, 300.0, 1e6),
     "t_hot must be <= 10000 K"),
]  # fmt: skip


@pytest.mark.parametrize(("what", "call", "message"), LIBRARY_BAD, ids=[b[0] for b in LIBRARY_BAD])
def test_library_calls_share_the_validation(what, call, message):
    with pytest.raises(ValueError, match=message):
        call()


# -- real engines: concurrency, read-back, progress, disk full -------------------------


@pytest.mark.engine
@pytest.mark.parametrize("engine", ["lammps", "liggghts"])
def test_a_step_limit_too_small_says_so(engine, tmp_path, capsys):
    argv = [*SIM_BASE, "--engine", engine, "--max-steps", "10", "--workdir", str(tmp_path)]
    assert main(argv) == 4
    err = capsys.readouterr().err
    _one_error_line(err, r"did not converge within \d+ steps \(max_steps 10\): worst relative")
    worst = float(re.search(r"worst relative residual (\S+) >", err).group(1))
    assert worst > 1e-6


def _simulate_cmd(strain: float, workdir: Path, *extra: str) -> list[str]:
    return [
        PYTHON, "-m", "analysis.cli", "simulate", "--strain", f"{strain:g}", "--t-cold", "300",
        "--t-hot", "1300", "--particles", "4", "--workdir", str(workdir), "--json", *extra,
    ]  # fmt: skip


def _pma_force(strain: float) -> float:
    return solve_model("pma", strain, 300.0, 1300.0, n_particles=4).force_N


@pytest.mark.engine
@pytest.mark.parametrize("order", [(0.005, 0.05), (0.05, 0.005)])
def test_two_simulate_processes_on_one_workdir_never_swap_results(order, tmp_path):
    """Two real ``alphatilde simulate`` processes on one --workdir: each either returns its
    own case's force or is refused (status 3) because the other holds the directory."""
    procs = [
        subprocess.Popen(
            _simulate_cmd(strain, tmp_path / "shared", "--quiet"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=_cli_env(),
        )
        for strain in order
    ]
    outcomes = [(p, *p.communicate(timeout=600)) for p in procs]
    succeeded = 0
    for strain, (proc, out, err) in zip(order, outcomes, strict=True):
        if proc.returncode == 0:
            succeeded += 1
            assert json.loads(out)["force_N"] == pytest.approx(_pma_force(strain), rel=1e-4)
        else:
            assert proc.returncode == 3, err
            assert "in use by another alphatilde run" in err
    assert succeeded >= 1


@pytest.fixture(scope="module")
def engine_runs(tmp_path_factory) -> dict[str, Path]:
    """One converged 4-sphere case directory per engine (ε = 0.01, ΔT = 500 K)."""
    runs = {}
    for name in ("lammps", "liggghts"):
        workdir = tmp_path_factory.mktemp(name)
        case = DEMCase.lattice(n_particles=4, strain=0.01, t_cold=300.0, t_hot=800.0)
        simulate(case, name, workdir)
        runs[name] = workdir
    return runs


@pytest.mark.engine
def test_a_case_rewritten_after_its_run_is_not_read_as_its_result(engine_runs, tmp_path):
    workdir = tmp_path / "w"
    shutil.copytree(engine_runs["lammps"], workdir)
    other = DEMCase.lattice(n_particles=4, strain=0.05, t_cold=300.0, t_hot=800.0)
    write_case(other, workdir, "lammps")
    (workdir / "result.json").write_bytes((engine_runs["lammps"] / "result.json").read_bytes())
    for name in ("history.jsonl", "particles.yaml", "run.json"):
        shutil.copy(engine_runs["lammps"] / name, workdir / name)
    with pytest.raises(DEMError, match=r"the engine ran another case than the case\.json"):
        parse_case(workdir)


@pytest.mark.engine
def test_simulate_reports_progress_unless_quiet(tmp_path):
    loud = subprocess.run(
        _simulate_cmd(0.005, tmp_path / "a", "--progress-every", "0.2"),
        capture_output=True,
        text=True,
        env=_cli_env(),
        check=True,
    )
    lines = loud.stderr.strip().splitlines()
    assert re.match(r"alphatilde: lammps: 4 spheres, about .* at most \d+ steps", lines[0])
    pattern = r"alphatilde: step \d+/\d+: worst convergence measure \S+ \(tolerance 1e-06\), "
    assert all(re.match(pattern, ln) for ln in lines[1:]), lines
    assert "finished after" in lines[-1]
    quiet = subprocess.run(
        _simulate_cmd(0.005, tmp_path / "b", "--quiet"),
        capture_output=True,
        text=True,
        env=_cli_env(),
        check=True,
    )
    assert quiet.stderr == ""
    assert json.loads(quiet.stdout)["force_N"] == json.loads(loud.stdout)["force_N"]


@pytest.mark.engine
def test_a_terminated_simulate_stops_its_engine(tmp_path):
    """SIGTERM to ``alphatilde simulate`` while the engine runs: status 143 and no engine
    process left writing into the case directory (whose lock is released)."""
    workdir = tmp_path / "case"
    cmd = _simulate_cmd(0.005, workdir, "--quiet", "--columns", "10", "10")
    cmd[cmd.index("--particles") + 1] = "10"
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_cli_env())
    try:
        while not processes_in(workdir):
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=0.05)
                pytest.fail("the run ended before its engine started")
        proc.terminate()
        assert proc.wait(timeout=120) == 143
    finally:
        proc.kill()
        proc.communicate()
    assert processes_in(workdir) == []
    assert not (workdir / "result.json").exists()


@contextlib.contextmanager
def _tiny_filesystem(path: Path) -> Iterator[Path]:
    path.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=4k", "tmpfs", str(path)],
        capture_output=True,
        check=False,
    )
    if mounted.returncode != 0:
        pytest.skip("cannot mount a 4 kB tmpfs here (needs root): the full-disk trial needs one")
    try:
        yield path
    finally:
        subprocess.run(["umount", str(path)], check=True)


def test_a_full_disk_is_one_line_and_status_3(tmp_path):
    with _tiny_filesystem(tmp_path / "full") as full:
        proc = subprocess.run(
            _simulate_cmd(0.005, full / "case", "--quiet"),
            capture_output=True,
            text=True,
            env=_cli_env(),
            check=False,
        )
    assert proc.returncode == 3, proc.stderr
    _one_error_line(proc.stderr, "No space left on device")
    assert proc.stdout == ""


def test_a_full_stdout_is_one_line_and_status_3():
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [
                PYTHON,
                "-m",
                "analysis.cli",
                "solve",
                "--model",
                "cma",
                "--json",
                *[x for kv in SOLVE_BASE.items() for x in kv],
            ],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            env=_cli_env(),
            check=False,
        )
    assert proc.returncode == 3
    _one_error_line(proc.stderr, "cannot write the result to stdout: No space left on device")


# -- engine output: every field checked at parse, the file named -----------------------


def _edit_text(name: str, old: str | re.Pattern[str], new: str) -> Callable[[Path, str], None]:
    def edit(workdir: Path, engine: str) -> None:
        path = workdir / name
        text = path.read_text()
        pattern = old if isinstance(old, re.Pattern) else re.compile(re.escape(old))
        changed, n = pattern.subn(new, text, count=1)
        assert n == 1, (name, pattern.pattern)
        path.write_text(changed)

    return edit


def _result_field(key: str, value: str) -> Callable[[Path, str], None]:
    return _edit_text("result.json", re.compile(rf'"{key}": [^,}}]+'), f'"{key}": {value}')


def _truncate(name: str) -> Callable[[Path, str], None]:
    def edit(workdir: Path, engine: str) -> None:
        path = workdir / name
        path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])

    return edit


def _delete(name: str) -> Callable[[Path, str], None]:
    return lambda workdir, engine: (workdir / name).unlink()


def _particle(column: str, value: str) -> Callable[[Path, str], None]:
    """Set one per-particle value of the first particle in the engine's own format."""

    def edit(workdir: Path, engine: str) -> None:
        if engine == "liggghts":
            path = workdir / "particles.jsonl"
            lines = path.read_text().splitlines()
            i = next(k for k, ln in enumerate(lines) if ln.strip())
            lines[i] = re.sub(rf'"{column}": [^,}}]+', f'"{column}": {value}', lines[i], count=1)
            path.write_text("\n".join(lines) + "\n")
            return
        path = workdir / "particles.yaml"
        doc = path.read_text()
        keys = yaml.safe_load(doc)["keywords"]
        name = {"radius": "radius", "temperature": "c_temp", "x": "x"}[column]
        row = re.search(r"^  - \[ 1 ,.*$", doc, flags=re.MULTILINE)
        assert row is not None
        cells = [c.strip() for c in row.group(0)[5:].rstrip("], ").split(",")]
        cells[keys.index(name)] = value
        path.write_text(doc.replace(row.group(0), "  - [ " + " , ".join(cells) + ", ]"))

    return edit


def _drop_particle(workdir: Path, engine: str) -> None:
    if engine == "liggghts":
        path = workdir / "particles.jsonl"
        lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
        path.write_text("\n".join(lines[1:]) + "\n")
    else:
        path = workdir / "particles.yaml"
        path.write_text(re.sub(r"^  - \[ 1 ,.*\n", "", path.read_text(), flags=re.MULTILINE))


def _duplicate_id(workdir: Path, engine: str) -> None:
    if engine == "liggghts":
        _particle("id", "2")(workdir, engine)
    else:
        path = workdir / "particles.yaml"
        path.write_text(path.read_text().replace("  - [ 1 ,", "  - [ 2 ,", 1))


def _history_nan(workdir: Path, engine: str) -> None:
    path = workdir / "history.jsonl"
    lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
    lines[-1] = re.sub(r'"force_cold_N": [^,]+', '"force_cold_N": NaN', lines[-1])
    path.write_text("\n".join(lines) + "\n")


def _one_window(workdir: Path, engine: str) -> None:
    path = workdir / "history.jsonl"
    lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
    path.write_text(lines[-1] + "\n")


def _rewrite_case(workdir: Path, engine: str) -> None:
    path = workdir / "case.json"
    meta = json.loads(path.read_text())
    meta["case"]["loads"]["t_hot"] = 900.0
    path.write_text(json.dumps(meta, indent=1))


def _other_engine(workdir: Path, engine: str) -> None:
    path = workdir / "case.json"
    meta = json.loads(path.read_text())
    meta["engine"] = "liggghts" if engine == "lammps" else "lammps"
    path.write_text(json.dumps(meta, indent=1))


def _run_field(key: str, value: object) -> Callable[[Path, str], None]:
    def edit(workdir: Path, engine: str) -> None:
        path = workdir / "run.json"
        run = json.loads(path.read_text())
        run[key] = value
        path.write_text(json.dumps(run))

    return edit


#: (what, edit, message): a fault in a converged case directory, refused by parse_case.
OUTPUT_FAULTS: list[tuple[str, Callable[[Path, str], None], str]] = [
    ("result.json heat_hot_W NaN", _result_field("heat_hot_W", "NaN"), "result.json: heat_hot_W is not a finite"),
    ("result.json force_cold_N NaN", _result_field("force_cold_N", "NaN"), "result.json: force_cold_N is not a finite"),
    ("result.json force_hot_N Infinity", _result_field("force_hot_N", "Infinity"), "result.json: force_hot_N is not a finite"),
    ("result.json heat_cold_W a string", _result_field("heat_cold_W", '"1.0"'), "result.json: heat_cold_W is not a finite"),
    ("result.json steps NaN", _result_field("steps", "NaN"), "result.json: steps is not a finite"),
    ("result.json steps 170.5", _result_field("steps", "170.5"), "result.json: steps is not a count"),
    ("result.json force_change NaN", _result_field("force_change", "NaN"), "result.json: force_change is not a finite"),
    ("result.json heat_imbalance missing", _result_field("heat_imbalance", "null"), "result.json: heat_imbalance is not a finite"),
    ("result.json atoms 3 (another case)", _result_field("atoms", "3"), "result.json: 3 atoms, the case has 4"),
    ("result.json tolerance 1e-3 (another case)", _result_field("tolerance", "1e-3"), "result.json: tolerance 0.001 is not the case's"),
    ("result.json timestep doubled (another case)", _result_field("timestep_s", "1.0"), "result.json: timestep_s 1.0 is not the case's"),
    ("result.json heat_capacity_scale NaN", _result_field("heat_capacity_scale", "NaN"), "result.json: heat_capacity_scale is not a finite"),
    ("result.json converged false", _result_field("converged", "false"), "is not converged"),
    ("result.json truncated", _truncate("result.json"), "result.json: not a JSON result file"),
    ("result.json deleted", _delete("result.json"), "result.json missing"),
    ("history.jsonl truncated", _truncate("history.jsonl"), "history.jsonl"),
    ("history.jsonl deleted", _delete("history.jsonl"), "history.jsonl"),
    ("history.jsonl last window force NaN", _history_nan, "does not meet the tolerance"),
    ("history.jsonl one window", _one_window, "1 convergence windows, at least 2 expected"),
    ("particle radius NaN", _particle("radius", "NaN"), r"particles\.\w+: .*(non-finite|not valid)"),
    ("particle radius negative", _particle("radius", "-0.001"), "a particle radius is not > 0"),
    ("particle temperature NaN", _particle("temperature", "NaN"), r"particles\.\w+: .*(non-finite|not valid)"),
    ("particle x NaN", _particle("x", "NaN"), r"particles\.\w+: .*(non-finite|not valid)"),
    ("particle missing", _drop_particle, "3 particles in the output, expected the packing's 4"),
    ("particle id repeated", _duplicate_id, "expected the packing's 4 ids"),
    ("particle file truncated", lambda w, e: _truncate("particles.jsonl" if e == "liggghts" else "particles.yaml")(w, e), r"particles\.\w+"),
    ("run.json deleted", _delete("run.json"), "run.json is missing or not a run record"),
    ("run.json truncated", _truncate("run.json"), "run.json is missing or not a run record"),
    ("run.json wall_time_s NaN", _run_field("wall_time_s", math.nan), "wall_time_s nan"),
    ("case.json rewritten after the run", _rewrite_case, "the engine ran another case"),
    ("case.json truncated", _truncate("case.json"), "case.json is not a case written by write_case"),
    ("case.json claims the other engine", _other_engine, "the engine ran another case"),
]  # fmt: skip


@pytest.mark.engine
@pytest.mark.parametrize("engine", ["lammps", "liggghts"])
@pytest.mark.parametrize(
    ("what", "edit", "message"), OUTPUT_FAULTS, ids=[f[0] for f in OUTPUT_FAULTS]
)
def test_a_bad_engine_output_is_refused_naming_the_file(
    engine_runs, engine, what, edit, message, tmp_path
):
    workdir = tmp_path / "case"
    shutil.copytree(engine_runs[engine], workdir)
    parse_case(workdir)  # the untouched copy parses
    edit(workdir, engine)
    with pytest.raises(DEMError, match=message):
        parse_case(workdir)


# -- records: every number checked again at tabulation ----------------------------------


@pytest.fixture(scope="module")
def record(engine_runs) -> dict:
    workdir = engine_runs["lammps"]
    return json.loads(json.dumps(case_record(workdir, "eps0.01_dT500", parse_case(workdir))))


def _leaves(value: object, path: tuple) -> Iterator[tuple]:
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(value, list) and value:
        yield from _leaves(value[0], (*path, 0))
    elif isinstance(value, float | int) and not isinstance(value, bool):
        yield path


#: The numeric fields of a simple-cubic record (result, reference, network, lattice view).
RECORD_LEAVES: list[tuple] = [
    ("result", k) for k in ("force_N", "heat_W", "force_cold_N", "force_hot_N", "heat_cold_W",
                            "heat_hot_W", "steps", "wall_time_s", "heat_capacity_scale",
                            "timestep_s", "n_ranks")
] + [
    ("result", k, 0) for k in ("temperatures_K", "radii_m")
] + [
    ("result", k, 0, 0) for k in ("positions_m", "wall_forces_N", "wall_heats_W")
] + [
    ("result", "convergence", k)
    for k in ("force_change", "heat_change", "force_imbalance", "heat_imbalance")
] + [
    ("reference", k) for k in ("force_N", "heat_W")
] + [
    ("reference", k, 0) for k in ("temperatures_K", "x_m")
] + [
    ("network", k) for k in ("force_N", "heat_W")
] + [
    ("network", k, 0) for k in ("temperatures_K", "x_m")
] + [
    ("lattice", k) for k in ("n_columns", "force_per_column_N", "heat_per_column_W")
] + [
    ("lattice", k, 0) for k in ("layer_temperatures_K", "layer_x_m", "layer_radii_m",
                                "column_force_N", "column_heat_W")
] + [
    ("lattice", "column_spread", k) for k in ("force", "heat", "temperature_K", "position_m")
]  # fmt: skip


def _set(record: dict, path: tuple, value: object) -> dict:
    spoiled = json.loads(json.dumps(record))
    target = spoiled
    for k in path[:-1]:
        target = target[k]
    target[path[-1]] = value
    return spoiled


def _key(path: tuple) -> str:
    out = str(path[0])
    for k in path[1:]:
        out += f"[{k}]" if isinstance(k, int) else f".{k}"
    return out


@pytest.mark.engine
def test_the_record_leaves_are_every_number_of_a_record(record):
    found = {
        p
        for part in ("result", "reference", "network", "lattice")
        for p in _leaves(record[part], (part,))
    }
    assert found == set(RECORD_LEAVES)


@pytest.mark.engine
@pytest.mark.parametrize("path", RECORD_LEAVES, ids=_key)
def test_a_nan_anywhere_in_a_record_is_refused_naming_the_file_and_key(record, path):
    check_record(record, "record.json")
    spoiled = _set(record, path, math.nan)
    with pytest.raises(RecordError, match=rf"^dem/x/record\.json: {re.escape(_key(path))}"):
        dem_tables([("dem/x/record.json", spoiled)])


RECORD_FAULTS: list[tuple[str, tuple, object, str]] = [
    ("a radius <= 0", ("result", "radii_m", 0), -1e-3, r"a particle radius \(radii_m\) is not > 0"),
    ("steps not a count", ("result", "steps"), 12.5, "steps is not a count"),
    ("converged false", ("result", "converged"), False, "is not converged"),
    ("force a string", ("result", "force_N"), "413", "force_N is not a finite number"),
    ("radii of 3 particles", ("result", "radii_m"), [1e-3] * 3, "radii_m must be 4 finite values"),
    ("no lattice view", ("lattice",), None, "no lattice view"),
    ("case without loads", ("case", "loads"), {}, "not a complete DEM record"),
    ("reference of another law", ("reference", "law"), "liggghts", "solved under law 'liggghts', the case ran 'batchelor-obrien'"),
    ("reference without its law", ("reference",), {"force_N": 1.0}, "not a complete DEM record"),
    ("reference law model not a text", ("reference", "law_model"), 1.0, "reference law_model is not a text"),
    ("no network state", ("network",), None, "no network state beside the PMA reference"),
    ("network without its force", ("network",), {"heat_W": 1.0}, "not a complete DEM record"),
    ("network of 3 particles", ("network", "x_m"), [0.0] * 3, "network x_m must be 4 finite values"),
]  # fmt: skip


@pytest.mark.engine
@pytest.mark.parametrize(("what", "path", "value", "message"), RECORD_FAULTS)
def test_a_bad_record_field_is_refused(record, what, path, value, message):
    with pytest.raises(RecordError, match=rf"^record\.json: .*{message}"):
        dem_tables([("record.json", _set(record, path, value))])


RECORD_FILE_FAULTS: list[tuple[str, str]] = [
    ("record.json truncated", '{"case_id": '),
    ("record.json empty", ""),
    ("record.json not JSON", "NaN NaN"),
]


@pytest.mark.parametrize(("what", "text"), RECORD_FILE_FAULTS)
def test_an_unreadable_record_is_named_with_the_recovery(what, text, tmp_path):
    path = tmp_path / "record.json"
    path.write_text(text)
    with pytest.raises(RecordError, match=r"record.json: not a readable DEM record .* delete it"):
        read_records([path])


# -- validation: a DEM result off its reference fails the run --------------------------


@pytest.fixture(scope="module")
def validation_tables(record) -> tuple[pd.DataFrame, pd.DataFrame]:
    return dem_tables([("record.json", record)])


def _judge(validation_tables, spoil: Callable[[pd.DataFrame, pd.DataFrame], None], **kw):
    cases, particles = (t.copy() for t in validation_tables)
    spoil(cases, particles)
    return judge_validation(dem_validation(cases, particles, Readings()), **kw)


def _scale(column: str, factor: float) -> Callable[[pd.DataFrame, pd.DataFrame], None]:
    def spoil(cases: pd.DataFrame, particles: pd.DataFrame) -> None:
        target = cases if column in cases.columns else particles
        target[column] = target[column] * factor

    return spoil


VALIDATION_FAULTS: list[tuple[str, str, float, str]] = [
    ("force x 1.5", "force_N", 1.5, r"lammps case eps0.01_dT500: force: DEM \S+ N vs PMA \(batchelor-obrien law\) \S+ N, relative error 0.5 > tolerance 0.0001"),
    ("heat x 1.001", "heat_W", 1.001, r"eps0.01_dT500: heat: DEM \S+ W vs PMA \(batchelor-obrien law\) \S+ W, relative error 0.001 > tolerance"),
    ("temperatures x 1.01", "temperature_K", 1.01, r"eps0.01_dT500: temperature: DEM vs PMA, relative error \S+ > tolerance"),
    ("displacements x 1.01", "displacement_m", 1.01, r"eps0.01_dT500: position: DEM vs PMA, relative error \S+ > tolerance"),
]  # fmt: skip


@pytest.mark.engine
@pytest.mark.parametrize(("what", "column", "factor", "message"), VALIDATION_FAULTS)
def test_a_dem_result_off_its_reference_fails_by_default(
    validation_tables, what, column, factor, message
):
    assert not _judge(validation_tables, _scale("force_N", 1.0), tolerance=1e-4)["flagged"].any()
    with pytest.raises(ValidationError, match=message):
        _judge(validation_tables, _scale(column, factor), tolerance=1e-4)
    flagged = _judge(validation_tables, _scale(column, factor), tolerance=1e-4, on_failure="flag")
    assert flagged["flagged"].tolist() == [True]
    assert re.search(message.split(": ", 1)[1], flagged["flag"].iloc[0])


VALIDATION_SETTINGS: list[tuple[str, dict, str]] = [
    ("on_failure 'ignore'", {"tolerance": 1e-4, "on_failure": "ignore"}, "on_failure must be one of fail, flag"),
    ("tolerance NaN", {"tolerance": math.nan}, "validation tolerance must be finite and > 0"),
    ("tolerance 0", {"tolerance": 0.0}, "validation tolerance must be finite and > 0"),
]  # fmt: skip


@pytest.mark.engine
@pytest.mark.parametrize(("what", "kwargs", "message"), VALIDATION_SETTINGS)
def test_bad_validation_settings_are_refused(validation_tables, what, kwargs, message):
    with pytest.raises(ValueError, match=message):
        _judge(validation_tables, _scale("force_N", 1.0), **kwargs)


# -- the pipeline's config check --------------------------------------------------------

#: (config overlay, message): refused when the workflow loads, before any job.
CONFIG_BAD: list[tuple[dict, str]] = [
    ({"curves": {"alpha_tilde_thermal_loads": [40.0, float("nan")]}}, "curves.alpha_tilde_thermal_loads[1]: must be a finite number"),
    ({"sensitivity_loads": [[0.005, float("nan")]]}, "sensitivity_loads[0][1]: must be a finite number"),
    ({"sensitivity_loads": [[float("nan"), 40.0]]}, "sensitivity_loads[0][0]: must be a finite number"),
    ({"map": {"thermal_load": {"min": 0.0, "max": float("inf"), "n": 5}}}, "inf is greater than the maximum of 5000"),
    ({"dem": {"tolerance": float("nan")}}, "dem.tolerance: must be a finite number"),
    ({"dem": {"strains": [0.9]}}, "dem.strains/thermal_loads (strain 0.9, thermal load 0 K): the largest contact overlap"),
    ({"sensitivity_loads": [[0.8, 40.0]]}, "sensitivity_loads (strain 0.8, thermal load 40 K): the largest contact overlap"),
    ({"curves": {"strain": {"min": 0.002, "max": 0.9, "n": 5}}}, "curves.strain/thermal_load (strain 0.9"),
    ({"t_ref": 2000.0}, "the spheres do not fill the gap"),
    ({"dem": {"columns": [1000, 1000]}}, "has 5000000 spheres: about 100 GB of memory"),
    ({"dem": {"max_time_s": 1e-6}}, "above the time budget of 1e-06 s"),
    ({"dem": {"max_memory_mb": 0.01}}, "has 5 spheres: about 0.1 MB of memory, above the 0.01 MB"),
    ({"radius": 1e-300}, "1e-300 is less than the minimum of 1e-06"),
    ({"dem": {"validation": {"on_failure": "ignore"}}}, "'ignore' is not one of ['fail', 'flag']"),
]  # fmt: skip


@pytest.mark.workflow
@pytest.mark.parametrize(("overlay", "message"), CONFIG_BAD, ids=[m[:40] for _, m in CONFIG_BAD])
def test_a_bad_config_is_refused_before_any_job(overlay, message, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(overlay))
    proc = subprocess.run(
        [
            PYTHON,
            "-m",
            "snakemake",
            "--snakefile",
            str(ROOT / "Snakefile"),
            "--directory",
            str(tmp_path),
            "-n",
            "--configfile",
            str(TEST_CONFIG),
            str(bad),
        ],
        capture_output=True,
        text=True,
        env=_cli_env(),
        check=False,
        timeout=600,
    )
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-3000:]
    assert not (tmp_path / "results").exists()


def _pipeline(
    workdir: Path, target: str, *args: str, configs: tuple[Path, ...] = (TEST_CONFIG,)
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            PYTHON,
            "-m",
            "snakemake",
            target,
            "-c1",
            "--snakefile",
            str(ROOT / "Snakefile"),
            "--directory",
            str(workdir),
            *args,
            "--configfile",
            *map(str, configs),
        ],
        capture_output=True,
        text=True,
        env=_cli_env(),
        check=False,
        timeout=1800,
    )


@pytest.mark.workflow
def test_the_pipeline_fails_on_a_dem_result_off_its_reference(tmp_path):
    """The real pipeline to validation.csv, then the LAMMPS ε = 0.005, ΔT = 0 force × 1.5 in
    dem_cases.csv: the dem_validation job fails naming the case, the quantity and both
    numbers; with dem.validation.on_failure: flag it writes a flagged row instead."""
    target = "results/tables/validation.csv"
    first = _pipeline(tmp_path, target)
    assert first.returncode == 0, first.stderr[-3000:]
    assert not pd.read_csv(tmp_path / target)["flagged"].any()
    cases_csv = tmp_path / "results" / "tables" / "dem_cases.csv"
    cases = pd.read_csv(cases_csv)
    row = cases.index[(cases["engine"] == "lammps") & (cases["case"] == "eps0.005_dT0")][0]
    cases.loc[row, "force_N"] *= 1.5
    cases.to_csv(cases_csv, index=False)
    rerun = ("--allowed-rules", "dem_validation", "--rerun-triggers", "mtime", "params")
    failed = _pipeline(tmp_path, target, *rerun)
    assert failed.returncode != 0
    log = (tmp_path / "results" / "logs" / "dem_validation.log").read_text()
    assert re.search(
        r"lammps case eps0.005_dT0: force: DEM \S+ N vs PMA \(batchelor-obrien law\) \S+ N, relative error 0.5",
        log,
    )
    flag = tmp_path / "flag.yaml"
    flag.write_text("dem: {validation: {on_failure: flag}}\n")
    flagged = _pipeline(tmp_path, target, *rerun, configs=(TEST_CONFIG, flag))
    assert flagged.returncode == 0, flagged.stderr[-3000:]
    table = pd.read_csv(tmp_path / target)
    assert table.loc[table["flagged"], "case"].tolist() == ["eps0.005_dT0"]


# -- the table in docs/reliability.md ---------------------------------------------------


def _plain(pattern: str) -> str:
    """A message pattern as text for the table (regex escapes dropped, ``.*`` as …)."""
    for token in (r"\S+", r"\w+", ".*"):
        pattern = pattern.replace(token, "…")
    return re.sub(r"\\(.)", r"\1", pattern)


def trials() -> dict[str, list[Trial]]:
    """Every trial above, by area, with the outcome the tests require."""
    physical = [
        Trial(f"solve --model {m} {flag} {value}", f"exit 2: `{_plain(msg)}`")
        for m in MODELS
        for flag, value, msg in PHYSICAL
    ]
    return {
        "solve: physical limits, the same for the PMA, CMA and Improved-CMA": physical,
        "solve: command-line syntax": [
            Trial("solve " + " ".join(a), f"exit 2, one line: `{_plain(m)}`")
            for a, m in SOLVE_SYNTAX
        ],
        "simulate: the models' limits, before any file is written": [
            Trial(f"simulate {flag} {value}", f"exit 2: `{_plain(msg)}`")
            for flag, value, msg in PHYSICAL
        ],
        "simulate: options, budgets and case directories, before any engine runs": [
            Trial("simulate " + " ".join(a), f"exit {c}: `{_plain(m)}`") for a, c, m in SIMULATE_BAD
        ]
        + [
            Trial(
                "simulate --workdir DIR holding a file alphatilde did not write",
                "exit 3, the file untouched",
            ),
            Trial("simulate --workdir DIR locked by another run", "exit 3, nothing written"),
        ],
        "library calls, through the same validation": [
            Trial(w, f"refused: `{_plain(m)}`") for w, _, m in LIBRARY_BAD
        ],
        "faults with real engines and processes": [
            Trial(
                f"simulate --engine {e} --max-steps 10",
                "exit 4: did not converge within … steps, worst residual above the tolerance",
            )
            for e in ("lammps", "liggghts")
        ]
        + [
            Trial(
                "two real `simulate` processes on one --workdir, ε = 0.005 then 0.05",
                "each returns its own case's force (PMA to 1e-4) or exits 3 (in use)",
            ),
            Trial(
                "the same, ε = 0.05 then 0.005",
                "each returns its own case's force (PMA to 1e-4) or exits 3 (in use)",
            ),
            Trial(
                "case.json rewritten between the run and the parse",
                "refused: the engine ran another case",
            ),
            Trial(
                "a full disk (4 kB tmpfs) under --workdir",
                "exit 3, one line: No space left on device",
            ),
            Trial("stdout on a full device (/dev/full)", "exit 3, one line"),
            Trial(
                "SIGTERM to `simulate` while its engine runs",
                "exit 143, no engine process left in the case directory",
            ),
        ],
        "engine output (LAMMPS and LIGGGHTS each), refused by parse_case naming the file": [
            Trial(f"{engine}: {what}", f"refused: `{_plain(msg)}`")
            for engine in ("lammps", "liggghts")
            for what, _, msg in OUTPUT_FAULTS
        ],
        "records, refused by dem_tables naming the file and the key": [
            Trial(f"NaN in {_key(p)}", "refused naming the key") for p in RECORD_LEAVES
        ]
        + [Trial(w, f"refused: `{_plain(m)}`") for w, _, _, m in RECORD_FAULTS]
        + [
            Trial(w, "refused: delete it; the pipeline re-runs that case")
            for w, _ in RECORD_FILE_FAULTS
        ],
        "validation against the PMA (tolerance 1e-4)": [
            Trial(
                f"DEM {w}",
                "the run fails naming case, quantity and both numbers; "
                "with on_failure: flag, a flagged row",
            )
            for w, _, _, _ in VALIDATION_FAULTS
        ]
        + [Trial(w, f"refused: `{_plain(m)}`") for w, _, m in VALIDATION_SETTINGS],
        "the real pipeline": [
            Trial(
                "a DEM force x 1.5 in dem_cases.csv, then the pipeline",
                "the dem_validation job fails naming case, quantity and both numbers; "
                "with dem.validation.on_failure: flag, one flagged row and status 0",
            ),
        ],
        "pipeline config, refused when the workflow loads (snakemake -n)": [
            Trial(f"`{json.dumps(o)}`", f"ConfigError: `{_plain(m)}`") for o, m in CONFIG_BAD
        ],
    }


def reliability_markdown() -> str:
    """The text of docs/reliability.md."""
    groups = trials()
    total = sum(len(v) for v in groups.values())
    out = [
        "# Reliability: every bad input and fault the tests try",
        "",
        "Generated from `tests/test_reliability.py` (`python tests/test_reliability.py`);",
        "`test_reliability_doc_is_current` fails when this file is stale. Each row is one",
        "parametrised test case: the input or fault, and the outcome the test requires.",
        "Exit statuses: 2 bad input (refused before any work), 3 a file or directory that",
        "cannot be used, 4 a failed computation; a user error is one line on stderr.",
        "",
        f"**{total} kinds, all refused cleanly or survived with nothing lost.**",
        "",
    ]
    for title, rows in groups.items():
        out += [
            f"## {title} ({len(rows)})",
            "",
            "| # | input or fault | outcome |",
            "|---|---|---|",
        ]
        for i, t in enumerate(rows, 1):
            # paths inside the checkout are written relative to it, so any clone agrees
            what = t.what.replace(f"{ROOT}/", "").replace("|", "\\|")
            outcome = t.outcome.replace("|", "\\|")
            out.append(f"| {i} | {what} | {outcome} |")
        out.append("")
    return "\n".join(out)


def test_reliability_doc_is_current():
    assert DOC.read_text() == reliability_markdown(), "run: python tests/test_reliability.py"


def test_at_least_150_kinds():
    assert sum(len(v) for v in trials().values()) >= 150


if __name__ == "__main__":
    DOC.write_text(reliability_markdown())
    print(f"wrote {DOC}")
