"""The engine base: typed input values, strict templates, executables, error lines."""

import math
import os
import stat

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis.dem.engines.base import (
    CaseFiles,
    _Termination,
    check_ranks,
    compact_output,
    error_lines,
    find_executable,
    input_count,
    input_number,
    render,
)
from analysis.dem.errors import DEMError, EngineNotFoundError
from analysis.validation import ParameterError

FILES = CaseFiles("x", atoms="a.yaml")


@pytest.mark.parametrize("value", [0.1, 3, np.float64(1e-300), -2.5e7])
def test_numbers_round_trip_exactly(value):
    assert float(input_number(value)) == float(value)


@pytest.mark.parametrize("value", ["1.0\nrun 1000", "0.1", True, None, math.nan, math.inf])
def test_anything_but_a_finite_number_is_refused(value):
    with pytest.raises(ParameterError, match="engine input values must be"):
        input_number(value)


@pytest.mark.parametrize("value", [1.5, "3", False])
def test_counts_must_be_integers(value):
    with pytest.raises(ParameterError, match="engine input counts must be integers"):
        input_count(value)


def test_case_files_follow_the_extension():
    assert (FILES.input, FILES.data, FILES.log) == ("in.x", "data.x", "log.x")
    assert set(FILES.outputs) == {"history.jsonl", "result.json", "a.yaml", "run.json"}


def test_ranks():
    assert check_ranks(2) == 2
    for bad in (0, True, 1.0):
        with pytest.raises(ParameterError, match="np \\(MPI ranks\\) must be an integer >= 1"):
            check_ranks(bad)


def test_find_executable_override_and_missing(tmp_path, monkeypatch):
    exe = tmp_path / "engine"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("ALPHATILDE_TEST_ENGINE", str(exe))
    assert find_executable("no-such-engine", "ALPHATILDE_TEST_ENGINE", "hint") == exe
    monkeypatch.setenv("ALPHATILDE_TEST_ENGINE", str(tmp_path / "missing"))
    with pytest.raises(EngineNotFoundError, match="is not an executable; install me"):
        find_executable("no-such-engine", "ALPHATILDE_TEST_ENGINE", "install me")
    monkeypatch.delenv("ALPHATILDE_TEST_ENGINE")
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(EngineNotFoundError, match="`no-such-engine` not found; install me"):
        find_executable("no-such-engine", "ALPHATILDE_TEST_ENGINE", "install me")
    assert find_executable("x", "ALPHATILDE_TEST_ENGINE", "h", [exe]) == exe
    assert os.access(exe, os.X_OK)


def test_error_lines_are_distinct_and_ordered(tmp_path):
    (tmp_path / FILES.screen).write_text("ok\nERROR: Lost atoms: 3\nERROR: Lost atoms: 3\n")
    (tmp_path / FILES.log).write_text("ERROR on proc 0: Non-numeric\n")
    assert error_lines(tmp_path, FILES) == ["ERROR: Lost atoms: 3", "ERROR on proc 0: Non-numeric"]


def test_missing_template_says_how_to_install():
    with pytest.raises(DEMError, match="not in the installed package"):
        render("lammps", "no_such_template.j2")


def test_short_output_is_left_as_it_is(tmp_path):
    path = tmp_path / FILES.log
    path.write_bytes(b"step 1\n" * 100)
    assert compact_output(path, keep=1000) == 0
    assert path.read_bytes() == b"step 1\n" * 100


def test_long_output_keeps_its_ends_and_its_diagnostics(tmp_path):
    """A LIGGGHTS-like log: the first and last lines stay, the repeated middle goes, the
    middle's WARNING and ERROR lines stay once each where ``error_lines`` finds them."""
    lines = [f"setup {i}" for i in range(50)]
    lines += [f"  30 settings made for mass {i}" for i in range(10_000)]
    lines[3000] = lines[7000] = "WARNING: Dangerous builds"
    lines[8000] = "ERROR: Lost atoms: 1"
    lines += [f"Loop time {i}" for i in range(50)]
    text = "".join(f"{line}\n" for line in lines)
    path = tmp_path / FILES.screen
    path.write_text(text)
    removed = compact_output(path, keep=4096)
    out = path.read_text()
    assert removed == len(text) - len(out) > 0
    assert len(out) <= 2 * 4096 + 400
    assert text.startswith(out.split("[alphatilde: ")[0])
    assert out.endswith("Loop time 49\n")
    assert text.endswith(out.split("ERROR: Lost atoms: 1  [1 times]\n")[-1])
    assert "WARNING: Dangerous builds  [2 times]\n" in out
    assert error_lines(tmp_path, FILES) == ["ERROR: Lost atoms: 1  [1 times]"]


LINES = st.one_of(
    st.text(st.characters(codec="utf-8", exclude_characters="\n"), max_size=60),
    st.sampled_from(["ERROR: Lost atoms", "WARNING: Dangerous builds", "WARNING: other"]),
)


@given(st.lists(LINES, max_size=80))
def test_compacted_output_is_a_prefix_a_count_and_a_suffix(tmp_path_factory, lines):
    """The output is the text's head (≤ keep bytes), one marker with the count of the lines
    between head and tail, the middle's distinct diagnostics with counts, and the tail."""
    text = "".join(f"{line}\n" for line in lines).encode()
    path = tmp_path_factory.mktemp("out") / "log"
    path.write_bytes(text)
    removed = compact_output(path, keep=200)
    out = path.read_bytes()
    assert removed == len(text) - len(out)
    if removed == 0:
        assert out == text
        return
    at = out.index(b"[alphatilde: ")
    end = out.index(b"\n", at)
    head, marker = out[:at], out[at:end].decode()
    n_lines, n_bytes = (int(w.strip("(")) for w in marker.split()[1:4:2])
    middle = text[len(head) : len(head) + n_bytes]
    tail = text[len(head) + n_bytes :]
    assert text.startswith(head)
    assert head.endswith(b"\n")
    assert 0 < len(head) <= 200
    assert 0 < len(tail) <= 200
    assert out.endswith(tail)
    assert middle.count(b"\n") == n_lines
    assert middle.endswith(b"\n")
    diagnostics = [ln for ln in middle.split(b"\n") if ln.startswith((b"ERROR", b"WARNING"))]
    expected = b"".join(
        b"%s  [%d times]\n" % (ln, diagnostics.count(ln)) for ln in dict.fromkeys(diagnostics)
    )
    assert out[end + 1 : len(out) - len(tail)] == expected


def test_sigterm_during_a_launch_is_raised_once():
    """The launch's SIGTERM handler: noted while the engine starts and raised once it runs
    (exit status 143); a second SIGTERM during the clean-up is ignored."""
    starting = _Termination()
    assert starting(15, None) is None
    assert starting.pending
    with pytest.raises(SystemExit) as stop:
        starting.started()
    assert stop.value.code == 143
    assert starting(15, None) is None  # the clean-up goes on
    running = _Termination()
    running.started()
    with pytest.raises(SystemExit):
        running(15, None)
    assert running(15, None) is None
