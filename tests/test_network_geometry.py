"""The contact network: chains, simple-cubic beds, periodic images, walls, margin."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.geometry.network import ContactNetwork
from analysis.geometry.packing import Packing
from analysis.validation import ParameterError

R = 1e-3


def bed(n: int, ny: int, nz: int, strain: float, pitch: float, periodic=(False, True, True)):
    """ny × nz columns of n spheres of radius R, centres at (2m + 1) R (1 − ε)."""
    x = (2 * np.arange(n) + 1) * R * (1 - strain)
    jy, jz = np.meshgrid(np.arange(ny), np.arange(nz), indexing="ij")
    yz = (np.column_stack((jy.ravel(), jz.ravel())) + 0.5) * pitch
    pos = np.column_stack((np.tile(x, ny * nz), np.repeat(yz, n, axis=0)))
    gap = 2 * n * R * (1 - strain)
    return Packing(
        pos,
        np.full(pos.shape[0], R),
        np.ones(pos.shape[0], int),
        (0, 0, 0),
        (gap, ny * pitch, nz * pitch),
        periodic,
    )


def test_chain_contacts_and_overlaps():
    p = bed(10, 1, 1, 0.05, 2 * R, periodic=(False, False, False))
    net = ContactNetwork.build(p)
    assert net.pairs.tolist() == [[k, k + 1] for k in range(9)]
    assert np.all(net.shifts == 0.0)
    assert sorted(zip(net.wall_particles.tolist(), net.wall_sides.tolist(), strict=True)) == [
        (0, 0),
        (9, 1),
    ]
    pair, wall = net.overlaps(p.positions, p.radii_ref)
    assert pair == pytest.approx(np.full(9, 2 * R * 0.05), rel=1e-12)
    assert wall == pytest.approx(np.full(2, R * 0.05), rel=1e-12)
    assert net.normals(p.positions) == pytest.approx(np.tile([1.0, 0, 0], (9, 1)))


def test_spaced_columns_do_not_touch():
    p = bed(4, 3, 3, 0.05, 2.5 * R)
    net = ContactNetwork.build(p)
    assert net.n_pairs == 9 * 3
    assert np.all(net.normals(p.positions)[:, 0] == pytest.approx(1.0))
    assert net.n_wall_contacts == 18


def test_touching_columns_need_overlap_or_margin():
    # pitch exactly 2R: lateral neighbours touch with zero overlap; γ > −margin needs margin > 0
    p = bed(3, 3, 3, 0.05, 2 * R)
    assert ContactNetwork.build(p).n_pairs == 9 * 2
    net = ContactNetwork.build(p, margin=1e-9)
    # per column 2 axial; per layer of 9 sites 2·9 lateral (periodic 3 × 3)
    assert net.n_pairs == 9 * 2 + 3 * 18
    pair, _ = net.overlaps(p.positions, p.radii_ref)
    lateral = np.abs(net.normals(p.positions)[:, 0]) < 0.5
    assert np.allclose(pair[lateral], 0.0, atol=1e-18)
    # expanding the radii closes them: all overlaps then positive
    grown = ContactNetwork.build(p, radii=p.radii_ref * (1 + 1e-4))
    assert grown.n_pairs == net.n_pairs


def test_two_wide_box_gives_both_images():
    # two columns along y in a periodic box 4R wide: particles touch directly and via the image
    p = bed(2, 2, 1, 0.05, 2 * R, periodic=(False, True, False))
    net = ContactNetwork.build(p, radii=p.radii_ref * (1 + 1e-3))
    lateral = np.abs(net.normals(p.positions)[:, 1]) > 0.5
    assert lateral.sum() == 4  # 2 layers × 2 images
    by_pair = {}
    for (i, j), s in zip(net.pairs[lateral].tolist(), net.shifts[lateral].tolist(), strict=True):
        by_pair.setdefault((i, j), set()).add(round(s[1] / R))
    # j sits at y = 3R: it touches i at y = R directly and through its image at y = −R
    assert by_pair == {(0, 2): {0, -4}, (1, 3): {0, -4}}
    b = net.branches(p.positions)[lateral]
    assert np.allclose(np.linalg.norm(b, axis=1), 2 * R)


def test_shifts_follow_unwrapped_positions():
    p = bed(2, 3, 1, 0.05, 2 * R, periodic=(False, True, False))
    radii = p.radii_ref * (1 + 1e-3)
    ref = ContactNetwork.build(p, radii=radii)
    moved = p.positions.copy()
    moved[:, 1] += np.arange(p.n) % 3 * 6 * R - 6 * R  # whole box lengths, some outside
    net = ContactNetwork.build(p, positions=moved, radii=radii)
    assert net.n_pairs == ref.n_pairs
    assert np.sort(net.overlaps(moved, radii)[0]) == pytest.approx(
        np.sort(ref.overlaps(p.positions, radii)[0]), rel=1e-12
    )


def test_random_pairs_match_brute_force():
    rng = np.random.default_rng(3)
    n, box = 60, np.array([10 * R, 6 * R, 5 * R])
    pos = rng.uniform(0, 1, (n, 3)) * box
    radii = R * rng.uniform(0.9, 1.1, n)
    p = Packing(pos, radii, np.ones(n, int), (0, 0, 0), tuple(box))
    margin = 0.1 * R
    net = ContactNetwork.build(p, margin=margin)
    expect = set()
    for i in range(n):
        for j in range(i + 1, n):
            for sy in (-1, 0, 1):
                for sz in (-1, 0, 1):
                    s = np.array([0, sy * box[1], sz * box[2]])
                    if np.linalg.norm(pos[j] + s - pos[i]) < radii[i] + radii[j] + margin:
                        expect.add((i, j, sy, sz))
    got = {
        (i, j, round(s[1] / box[1]), round(s[2] / box[2]))
        for (i, j), s in zip(net.pairs.tolist(), net.shifts.tolist(), strict=True)
    }
    assert got == expect
    walls = {(i, 0) for i in range(n) if radii[i] - pos[i, 0] > -margin}
    walls |= {(i, 1) for i in range(n) if radii[i] - (box[0] - pos[i, 0]) > -margin}
    assert set(zip(net.wall_particles.tolist(), net.wall_sides.tolist(), strict=True)) == walls


def test_wall_overlap_sign_and_side():
    p = Packing(
        [[0.5 * R, R, R], [3.8 * R, R, R]],
        [R, R],
        [1, 1],
        (0, 0, 0),
        (4.5 * R, 2.1 * R, 2.1 * R),
        (False, False, False),
    )
    net = ContactNetwork.build(p)
    assert net.wall_particles.tolist() == [0, 1]
    assert net.wall_sides.tolist() == [0, 1]
    assert net.overlaps(p.positions, p.radii_ref)[1] == pytest.approx([0.5 * R, 0.3 * R])


def test_narrow_periodic_box_is_refused():
    p = bed(2, 1, 1, 0.05, 2 * R, periodic=(False, True, False))
    with pytest.raises(ParameterError, match="periodic box length along y"):
        ContactNetwork.build(p, margin=1e-9)
    with pytest.raises(ParameterError, match="margin"):
        ContactNetwork.build(p, margin=-1.0)
