"""Packings as data: the simple cubic builder and the LAMMPS data-file writer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.geometry.lattice import Packing, simple_cubic, write_lammps_data
from analysis.validation import ParameterError


def test_simple_cubic_chain_geometry():
    p = simple_cubic(10, radius=1e-3, strain=0.05)
    assert p.n == 10
    assert p.n_columns == 1
    assert p.n_layers == 10
    assert p.gap == pytest.approx(2 * 10 * 1e-3 * 0.95)
    assert np.allclose(p.positions[:, 0], (2 * np.arange(10) + 1) * 1e-3 * 0.95)
    assert p.periodic == (False, False, False)
    assert np.all(p.radii_ref == 1e-3)
    assert np.all(p.types == 1)


def test_simple_cubic_bed_columns_and_periodicity():
    p = simple_cubic(5, 4, 3, radius=2e-3, strain=0.1, pitch=5e-3)
    assert p.n == 60
    assert p.n_columns == 12
    assert p.periodic == (False, True, True)
    assert p.box_hi[1:] == pytest.approx((4 * 5e-3, 3 * 5e-3))
    order = p.column_order().reshape(12, 5)
    # each column is one (y, z) line of spheres, layers in increasing x
    for col in order:
        assert np.ptp(p.positions[col, 1]) == 0.0
        assert np.ptp(p.positions[col, 2]) == 0.0
        assert np.all(np.diff(p.positions[col, 0]) > 0.0)
    lateral = {(round(y / 5e-3 - 0.5), round(z / 5e-3 - 0.5)) for y, z in p.positions[:, 1:]}
    assert lateral == {(j, k) for j in range(4) for k in range(3)}
    assert simple_cubic(2, 1, 3, radius=1e-3, strain=0.1).periodic == (False, False, True)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n": 0, "radius": 1e-3, "strain": 0.1}, "particles per column"),
        ({"n": 3, "radius": -1e-3, "strain": 0.1}, "radius"),
        ({"n": 3, "radius": 1e-3, "strain": 1.0}, "strain"),
        ({"n": 3, "radius": 1e-3, "strain": math.nan}, "strain"),
        ({"n": 3, "ny": 0, "radius": 1e-3, "strain": 0.1}, "ny"),
    ],
)
def test_simple_cubic_rejects_bad_parameters(kwargs, match):
    n = kwargs.pop("n")
    with pytest.raises(ParameterError, match=match):
        simple_cubic(n, **kwargs)


def test_packing_validation():
    good = simple_cubic(3, radius=1e-3, strain=0.1)
    args = dict(
        positions=good.positions,
        radii_ref=good.radii_ref,
        types=good.types,
        columns=good.columns,
        layers=good.layers,
        box_lo=good.box_lo,
        box_hi=good.box_hi,
    )
    with pytest.raises(ParameterError, match="inside the box"):
        Packing(**{**args, "positions": good.positions + np.array([1.0, 0, 0])})
    with pytest.raises(ParameterError, match="radii_ref"):
        Packing(**{**args, "radii_ref": np.array([1e-3, 0.0, 1e-3])})
    with pytest.raises(ParameterError, match="types"):
        Packing(**{**args, "types": np.zeros(3)})
    with pytest.raises(ParameterError, match="periodic"):
        Packing(**args, periodic=(True, True, True))
    with pytest.raises(ParameterError, match="one entry per particle"):
        Packing(**{**args, "columns": np.zeros(2)})
    assert not good.positions.flags.writeable


def _read_atoms(text):
    lines = text.splitlines()
    start = lines.index("Atoms # sphere") + 2
    rows = []
    for line in lines[start:]:
        if not line.strip():
            break
        rows.append([float(v) for v in line.split()])
    return np.array(rows)


def test_data_file_roundtrip_keeps_reference_masses(tmp_path):
    p = simple_cubic(4, 2, 1, radius=1e-3, strain=0.05, pitch=2.1e-3)
    radii = np.linspace(1.0e-3, 1.01e-3, p.n)
    path = write_lammps_data(
        p,
        tmp_path / "data.x",
        densities={1: 8000.0},
        radii=radii,
        sections={"Reference": np.column_stack((p.radii_ref, np.full(p.n, 1.7e-5)))},
    )
    text = path.read_text()
    assert f"{p.n} atoms" in text
    assert "1 atom types" in text
    atoms = _read_atoms(text)
    assert np.array_equal(atoms[:, 0], np.arange(1, p.n + 1))
    assert np.array_equal(atoms[:, 2], 2 * radii)  # exact round trip of the doubles
    assert np.array_equal(atoms[:, 4:], p.positions)
    mass = atoms[:, 3] * 4 / 3 * math.pi * (atoms[:, 2] / 2) ** 3
    assert np.allclose(mass, 8000.0 * 4 / 3 * math.pi * 1e-9, rtol=1e-14)
    ref = text.split("Reference\n\n")[1].splitlines()[0].split()
    assert ref == ["1", "0.001", "1.7e-05"]


def test_data_file_rejects_bad_input(tmp_path):
    p = simple_cubic(2, radius=1e-3, strain=0.05)
    with pytest.raises(ParameterError, match="densities missing"):
        write_lammps_data(p, tmp_path / "d", densities={2: 1.0})
    with pytest.raises(ParameterError, match="identifier"):
        write_lammps_data(p, tmp_path / "d", densities={1: 1.0}, sections={"a b": np.zeros(2)})
    with pytest.raises(ParameterError, match="finite"):
        write_lammps_data(p, tmp_path / "d", densities={1: 1.0}, sections={"X": [np.nan, 1]})
    with pytest.raises(ParameterError, match="radii"):
        write_lammps_data(p, tmp_path / "d", densities={1: 1.0}, radii=np.array([1e-3]))
