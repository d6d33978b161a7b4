"""The engine base: typed input values, strict templates, executables, error lines."""

import math
import os
import stat

import numpy as np
import pytest

from analysis.dem.engines.base import (
    CaseFiles,
    check_ranks,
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
