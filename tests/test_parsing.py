"""Readers of the engines' structured output."""

from __future__ import annotations

import pytest

from analysis.dem.output import OutputFormatError, read_atoms_yaml, read_history, read_result

DUMP = """---
creator: LAMMPS
timestep: 360
units: si
natoms: 2
boundary: [ f, f, f, f, f, f, ]
keywords: [ id, type, x, c_temp, "f_wall_cold_1[2]", ]
data:
  - [ 2, 1, 0.0028, 310.5, 0 ]
  - [ 1, 1, 0.00095, 303.25, 2913.98 ]
...
"""


def test_read_atoms_yaml(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(DUMP)
    table = read_atoms_yaml(path)
    assert list(table.columns) == ["id", "type", "x", "c_temp", "f_wall_cold_1[2]"]
    assert table["id"].tolist() == [2, 1]
    assert table["id"].dtype.kind == "i"
    assert table.loc[1, "f_wall_cold_1[2]"] == pytest.approx(2913.98)


def test_read_history_skips_blank_lines(tmp_path):
    path = tmp_path / "h.jsonl"
    path.write_text('\n{"step": 30, "force_change": 1.0}\n{"step": 60, "force_change": 0.5}\n')
    hist = read_history(path)
    assert hist["step"].tolist() == [30, 60]
    assert hist["force_change"].iloc[-1] == 0.5


def test_read_result(tmp_path):
    path = tmp_path / "r.json"
    path.write_text('{"converged": false, "steps": 90}')
    assert read_result(path) == {"converged": False, "steps": 90}


@pytest.mark.parametrize(
    ("reader", "text"),
    [
        (read_result, "not json"),
        (read_result, '{"steps": 3}'),
        (read_history, ""),
        (read_history, "{broken"),
        (read_atoms_yaml, "a: [1, 2"),
        (read_atoms_yaml, "creator: LAMMPS\n"),
    ],
)
def test_malformed_output_is_rejected(tmp_path, reader, text):
    path = tmp_path / "f"
    path.write_text(text)
    with pytest.raises(OutputFormatError):
        reader(path)


def test_missing_file_is_rejected(tmp_path):
    with pytest.raises(OutputFormatError):
        read_result(tmp_path / "missing.json")
