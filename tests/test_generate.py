"""Random consolidated packings: reproducibility, force balance, targets, bounds, statistics."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.geometry.generate import (
    GeneratedPacking,
    PackingSpec,
    generate_packing,
    packing_statistics,
    write_packing,
)
from analysis.geometry.io import read_data
from analysis.validation import ParameterError


@pytest.fixture(scope="module")
def bed() -> GeneratedPacking:
    return generate_packing(PackingSpec(n=100, seed=1, stress=1e6))


def test_same_seed_same_file_bit_for_bit(bed, tmp_path):
    again = generate_packing(PackingSpec(n=100, seed=1, stress=1e6))
    a = write_packing(bed, tmp_path / "a.data").read_bytes()
    b = write_packing(again, tmp_path / "b.data").read_bytes()
    assert a == b


def test_force_balance_and_stress_target(bed):
    s = bed.stats
    assert s.force_residual <= bed.spec.force_tol
    assert s.wall_stress_hot == pytest.approx(1e6, rel=1e-9)
    assert s.wall_stress_cold == pytest.approx(1e6, rel=1e-9)


def test_geometry_inside_box_and_walls(bed):
    p = bed.packing
    assert np.all(p.positions >= np.asarray(p.box_lo))
    assert np.all(p.positions <= np.asarray(p.box_hi))
    x = p.positions[:, 0]
    assert np.all(x > 0.0)  # no wall overlap beyond a radius
    assert np.all(x < p.gap)
    r = p.radii_ref
    assert np.all(np.abs(r / 1e-3 - 1.0) <= 0.1)


def test_statistics_sane_and_round_trip(bed, tmp_path):
    s = bed.stats
    # measured: Z = 5.91, rattlers 3 %, phi = 0.592 at 1 MPa (n = 100, walls lower phi)
    assert 5.0 < s.coordination < 7.0
    assert 0.0 <= s.rattler_fraction < 0.2
    assert 0.55 < s.packing_fraction < 0.66
    assert np.sum(np.asarray(s.force_pdf) * np.diff(s.force_bins)) == pytest.approx(1.0)
    assert 0.0 < bed.strain < 0.05
    read = read_data(write_packing(bed, tmp_path / "p.data")).packing
    assert packing_statistics(read).to_dict() == s.to_dict()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n": 10, "stress": 1e6}, "n must"),
        ({"n": 100, "seed": -1, "stress": 1e6}, "seed"),
        ({"n": 100, "stress": 1e6, "strain": 0.01}, "exactly one"),
        ({"n": 100}, "exactly one"),
        ({"n": 100, "stress": 1.0}, "stress must lie"),
        ({"n": 100, "strain": 0.5}, "strain must lie"),
        ({"n": 100, "stress": 1e6, "polydispersity": 0.6}, "polydispersity"),
        ({"n": 100, "stress": 1e6, "size_ratio": 0.9}, "size_ratio"),
        ({"n": 100, "stress": 1e6, "aspect": 20.0}, "aspect"),
        ({"n": 100, "stress": 1e6, "force_tol": 1.0}, "force_tol"),
        ({"n": 100, "stress": 1e6, "radius": -1.0}, "radius"),
    ],
)
def test_bad_input_is_refused(kwargs, match):
    kwargs.setdefault("seed", 0)
    with pytest.raises(ParameterError, match=match):
        PackingSpec(**kwargs)
