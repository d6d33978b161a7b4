"""Packings as plain data, the simple-cubic lattice and the LAMMPS data-file format."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.geometry.io import DataFileError, read_data, write_data
from analysis.geometry.lattice import SimpleCubic, simple_cubic
from analysis.geometry.packing import Packing
from analysis.validation import ParameterError


def test_simple_cubic_chain_geometry():
    p = simple_cubic(10, radius=1e-3, strain=0.05)
    assert p.n == 10
    assert p.gap == pytest.approx(2 * 10 * 1e-3 * 0.95)
    assert np.allclose(p.positions[:, 0], (2 * np.arange(10) + 1) * 1e-3 * 0.95)
    assert p.periodic == (False, False, False)
    assert np.all(p.radii_ref == 1e-3)
    assert np.all(p.types == 1)
    assert np.array_equal(p.ids, np.arange(1, 11))
    assert p.walls == (0.0, p.gap)


def test_simple_cubic_bed_labels_and_views():
    lattice = SimpleCubic(5, 4, 3, radius=2e-3, strain=0.1, pitch=5e-3)
    p = lattice.packing()
    assert p.n == 60
    assert lattice.n_columns == 12
    assert p.periodic == (False, True, True)
    assert p.box_hi[1:] == pytest.approx((4 * 5e-3, 3 * 5e-3))
    cols, layers = lattice.columns, lattice.layers
    for c in range(12):
        col = cols == c
        assert np.ptp(p.positions[col, 1]) == 0.0
        assert np.ptp(p.positions[col, 2]) == 0.0
        assert np.array_equal(layers[col], np.arange(5))
        assert np.all(np.diff(p.positions[col, 0]) > 0.0)
    values = p.positions[:, 0] + cols * 1e-9
    assert np.allclose(lattice.layer_mean(values), p.positions[:5, 0] + 5.5e-9)
    assert lattice.layer_spread(values) == pytest.approx(11e-9)
    assert np.array_equal(lattice.column_sum(np.ones(60)), np.full(12, 5.0))
    assert SimpleCubic(2, 1, 3, 1e-3, 0.1).packing().periodic == (False, False, True)
    assert SimpleCubic(2, radius=1e-3, strain=0.1).pitch == 2e-3  # touching by default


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
        box_lo=good.box_lo,
        box_hi=good.box_hi,
    )
    with pytest.raises(ParameterError, match="outside the box"):
        Packing(**{**args, "positions": good.positions + np.array([1.0, 0, 0])})
    with pytest.raises(ParameterError, match="radii_ref"):
        Packing(**{**args, "radii_ref": np.array([1e-3, 0.0, 1e-3])})
    with pytest.raises(ParameterError, match="types"):
        Packing(**{**args, "types": np.zeros(3)})
    with pytest.raises(ParameterError, match="periodic"):
        Packing(**args, periodic=(True, True, True))
    with pytest.raises(ParameterError, match="ids"):
        Packing(**args, ids=np.array([1, 1, 2]))
    with pytest.raises(ParameterError, match="one entry per particle"):
        Packing(**{**args, "types": np.ones(2)})
    assert not good.positions.flags.writeable


def _random_packing(seed: int, n: int = 20) -> Packing:
    rng = np.random.default_rng(seed)
    box = np.array([10e-3, 5e-3, 5e-3])
    return Packing(
        positions=rng.uniform(0.1, 0.9, (n, 3)) * box,
        radii_ref=rng.uniform(0.9e-3, 1.1e-3, n),
        types=rng.integers(1, 3, n),
        box_lo=(0.0, 0.0, 0.0),
        box_hi=tuple(box),
        ids=rng.permutation(np.arange(1, 3 * n, 3))[:n],
    )


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_data_file_round_trip_is_exact(seed, tmp_path_factory):
    p = _random_packing(seed)
    path = write_data(p, tmp_path_factory.mktemp("rt") / "p.data", densities={1: 8e3, 2: 7e3})
    back = read_data(path)
    order = np.argsort(p.ids)
    assert np.array_equal(back.packing.ids, p.ids[order])
    assert np.array_equal(back.packing.positions, p.positions[order])
    assert np.array_equal(back.packing.radii_ref, p.radii_ref[order])
    assert np.array_equal(back.packing.types, p.types[order])
    assert back.packing.box_hi == p.box_hi
    assert np.array_equal(back.densities, np.where(p.types[order] == 1, 8e3, 7e3))


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), shift=st.integers(-3, 3))
def test_wrap_moves_periodic_coordinates_by_whole_box_lengths(seed, shift):
    p = _random_packing(seed)
    lengths = p.lengths
    moved = p.positions + shift * lengths * np.array([0.0, 1.0, 1.0]) + [0.0, 0.3, -0.7] * lengths
    wrapped = p.wrap(moved)
    lo, hi = np.asarray(p.box_lo), np.asarray(p.box_hi)
    assert np.array_equal(wrapped[:, 0], moved[:, 0])  # x is bounded by the walls, kept
    assert np.all((wrapped[:, 1:] >= lo[1:]) & (wrapped[:, 1:] <= hi[1:]))
    images = (moved[:, 1:] - wrapped[:, 1:]) / lengths[1:]
    assert np.allclose(images, np.round(images), atol=1e-9)
    assert np.array_equal(p.wrap(), p.wrap(p.positions))


def test_data_file_keeps_reference_masses(tmp_path):
    p = SimpleCubic(4, 2, 1, radius=1e-3, strain=0.05, pitch=2.1e-3).packing()
    radii = np.linspace(1.0e-3, 1.01e-3, p.n)
    path = write_data(
        p,
        tmp_path / "data.x",
        densities={1: 8000.0},
        radii=radii,
        sections={"Reference": np.column_stack((p.radii_ref, np.full(p.n, 1.7e-5)))},
    )
    data = read_data(path)
    assert np.array_equal(data.packing.radii_ref, radii)  # the written (current) radii
    mass = data.densities * 4 / 3 * math.pi * radii**3
    assert np.allclose(mass, 8000.0 * 4 / 3 * math.pi * 1e-9, rtol=1e-14)
    ref = path.read_text().split("Reference\n\n")[1].splitlines()[0].split()
    assert ref == ["1", "0.001", "1.7e-05"]


def test_writer_rejects_bad_input(tmp_path):
    p = simple_cubic(2, radius=1e-3, strain=0.05)
    with pytest.raises(ParameterError, match="densities missing"):
        write_data(p, tmp_path / "d", densities={2: 1.0})
    with pytest.raises(ParameterError, match="identifier"):
        write_data(p, tmp_path / "d", densities={1: 1.0}, sections={"a b": np.zeros(2)})
    with pytest.raises(ParameterError, match="finite"):
        write_data(p, tmp_path / "d", densities={1: 1.0}, sections={"X": [np.nan, 1]})
    with pytest.raises(ParameterError, match="radii"):
        write_data(p, tmp_path / "d", densities={1: 1.0}, radii=np.array([1e-3]))


LAMMPS_WRITTEN = """LAMMPS data file via write_data, version 29 Aug 2024, timestep = 0, units = si

3 atoms
1 atom types

0 0.006 xlo xhi
0 0.002 ylo yhi
0 0.002 zlo zhi

Atoms # sphere

2 1 0.002 8000 0.003 0.001 0.001 0 0 0
1 1 0.002 8000 0.001 0.001 0.001 0 0 0
3 1 0.002 8000 0.005 0.001 0.001 0 1 0

Velocities

1 0 0 0 0 0 0
2 0 0 0 0 0 0
3 0 0 0 0 0 0
"""


def test_reads_what_lammps_write_data_writes(tmp_path):
    path = tmp_path / "w.data"
    path.write_text(LAMMPS_WRITTEN)
    data = read_data(path)
    assert np.array_equal(data.packing.ids, [1, 2, 3])
    assert np.allclose(data.packing.positions[:, 0], [0.001, 0.003, 0.005])
    assert data.packing.periodic == (False, True, True)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda t: t.replace("3 atoms", "4 atoms"), r"truncated"),
        (lambda t: t.replace("3 atoms\n", ""), r"no 'N atoms' line"),
        (lambda t: t.replace("0 0.002 zlo zhi\n", ""), r"no 'zlo zhi' line"),
        (
            lambda t: t.replace("2 1 0.002 8000 0.003", "2 1 abc 8000 0.003"),
            r":12: diameter is not",
        ),
        (
            lambda t: t.replace("1 1 0.002 8000 0.001 0.001 0.001 0 0 0", "1 1 0.002"),
            r":13: expected 7",
        ),
        (
            lambda t: t.replace("3 1 0.002 8000 0.005", "2 1 0.002 8000 0.005"),
            r"duplicate atom id 2",
        ),
        (
            lambda t: t.replace("3 1 0.002 8000 0.005", "3 2 0.002 8000 0.005"),
            r":14: type 2 outside",
        ),
        (
            lambda t: t.replace("3 1 0.002 8000 0.005", "3 1 -0.002 8000 0.005"),
            r"diameter and density",
        ),
        (lambda t: t.replace("3 1 0.002 8000 0.005", "3 1 0.002 8000 0.007"), r"outside the box"),
        (lambda t: t.replace("Atoms # sphere", "Atoms # atomic"), r"'sphere' is needed"),
        (lambda t: t + "\n1 2 bonds\n", r"expected a section keyword"),
        (lambda t: t.replace("1 atom types", "1 atom types\n2 bonds"), r"bonds are not part"),
        (lambda t: t.split("Atoms")[0], r"no Atoms section"),
        (lambda t: t.replace("0 0.006 xlo xhi", "0 0.006 xlo xhi\n0 0 0 xy xz yz"), r"tilted"),
    ],
)
def test_malformed_files_name_the_line(tmp_path, edit, match):
    path = tmp_path / "bad.data"
    path.write_text(edit(LAMMPS_WRITTEN))
    with pytest.raises(DataFileError, match=match):
        read_data(path)


def test_missing_file_is_a_data_file_error(tmp_path):
    with pytest.raises(DataFileError, match="cannot read"):
        read_data(tmp_path / "none.data")
