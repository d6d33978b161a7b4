"""The contact network of a packing: sphere pairs (with periodic images) and wall contacts.

A pair contact (i, j, s) joins particle i and the periodic image x_j + s of particle j,
with s a sum of periodic box vectors (y and z only; x is bounded by the flat walls at
``box_lo[0]``, the cold wall, and ``box_hi[0]``, the hot wall). Its branch vector is
b = x_j + s − x_i and its overlap γ = R_i + R_j − |b| (paper Eq 6 for one contact).
A wall contact (i, side) has overlap γ = R_i − d, d the distance from the centre to the
wall (side 0: x_i − box_lo[0], side 1: box_hi[0] − x_i).

Periodic images: every pair is searched against its neighbours' images shifted by
s ∈ {−1, 0, 1}² box lengths (periodic directions only) with a KD-tree, so a pair that
touches through *more than one* image (a box only two particles wide) gives one contact
per image, each with its own shift. A box whose periodic length is at most the search
distance 2 max R + margin is refused (``ParameterError``): a particle would then meet its
own image, and {−1, 0, 1} shifts would no longer find every contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from analysis.geometry.packing import Packing, frozen_array
from analysis.validation import ParameterError, finite

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _image_shifts(lengths: FloatArray, periodic: tuple[bool, bool, bool]) -> FloatArray:
    """Half of the nonzero image offsets s ∈ {−1, 0, 1}³·L over the periodic axes [m].

    Only one of s and −s is listed: the pair (i, j, s) is the pair (j, i, −s).
    """
    steps = [np.array([-1, 0, 1]) if p else np.array([0]) for p in periodic]
    grid = np.array(np.meshgrid(*steps, indexing="ij")).reshape(3, -1).T
    first = np.array([next((v for v in row if v != 0), 0) for row in grid])
    return grid[first > 0] * lengths


@dataclass(frozen=True, eq=False)
class ContactNetwork:
    """Pair and wall contacts of ``n`` particles (indices into the packing).

    Attributes:
        n: number of particles.
        pairs: (m, 2) particle indices, i < j in every row.
        shifts: (m, 3) periodic image offset [m] added to x_j.
        wall_particles: (w,) particle index of each wall contact.
        wall_sides: (w,) 0 = cold wall (``box_lo[0]``), 1 = hot wall (``box_hi[0]``).
        walls: x of the cold and the hot wall [m].
    """

    n: int
    pairs: IntArray
    shifts: FloatArray
    wall_particles: IntArray
    wall_sides: IntArray
    walls: tuple[float, float]

    def __post_init__(self) -> None:
        pairs = frozen_array(np.reshape(self.pairs, (-1, 2)), np.int64, 2, "pairs")
        shifts = frozen_array(np.reshape(self.shifts, (-1, 3)), float, 2, "shifts")
        wp = frozen_array(self.wall_particles, np.int64, 1, "wall_particles")
        ws = frozen_array(self.wall_sides, np.int64, 1, "wall_sides")
        if shifts.shape[0] != pairs.shape[0] or ws.shape != wp.shape:
            raise ParameterError("shifts (wall_sides) need one row per pair (wall contact)")
        if pairs.size and not (np.all(pairs[:, 0] < pairs[:, 1]) and pairs.min() >= 0):
            raise ParameterError("pairs must be rows i < j of indices >= 0")
        if (pairs.size and pairs.max() >= self.n) or (
            wp.size and not 0 <= wp.min() <= wp.max() < self.n
        ):
            raise ParameterError(f"contact particle indices must lie in 0..{self.n - 1}")
        if not np.all((ws == 0) | (ws == 1)):
            raise ParameterError("wall_sides must be 0 (cold wall) or 1 (hot wall)")
        object.__setattr__(self, "pairs", pairs)
        object.__setattr__(self, "shifts", shifts)
        object.__setattr__(self, "wall_particles", wp)
        object.__setattr__(self, "wall_sides", ws)
        object.__setattr__(self, "walls", (float(self.walls[0]), float(self.walls[1])))

    @classmethod
    def build(
        cls,
        packing: Packing,
        positions: ArrayLike | None = None,
        radii: ArrayLike | None = None,
        margin: float = 0.0,
        walls: tuple[float, float] | None = None,
    ) -> ContactNetwork:
        """Every contact with overlap γ > −``margin`` at ``positions`` and ``radii``.

        Defaults are the packing's positions, its reference radii R_ref and its walls
        (``walls``: x of the cold and the hot wall, for a wall that has moved). Positions may
        lie outside the box along periodic axes (the shifts refer to the positions as
        given). Raises ``ParameterError`` for a periodic length ≤ 2 max R + margin.
        """
        n = packing.n
        pos = packing.positions if positions is None else np.asarray(positions, dtype=float)
        r = packing.radii_ref if radii is None else np.asarray(radii, dtype=float)
        if pos.shape != (n, 3) or not np.all(np.isfinite(pos)):
            raise ParameterError(f"positions must be finite with shape ({n}, 3)")
        if r.shape != (n,) or not (np.all(np.isfinite(r)) and np.all(r > 0.0)):
            raise ParameterError(f"radii must be {n} finite values > 0 m")
        margin = finite("margin", margin)
        if margin < 0.0:
            raise ParameterError(f"margin must be >= 0 m, got {margin!r}")
        reach = 2.0 * float(r.max()) + margin
        lo, lengths = np.asarray(packing.box_lo), packing.lengths
        for axis in (1, 2):
            if packing.periodic[axis] and not lengths[axis] > reach:
                raise ParameterError(
                    f"periodic box length along {'xyz'[axis]} ({lengths[axis]:.6g} m) must exceed "
                    f"2 max R + margin = {reach:.6g} m (a particle would touch its own image)"
                )
        # wrap the periodic coordinates into the box; ``offset`` undoes the wrap in the shifts
        wrapped = packing.wrap(pos)
        offset = wrapped - pos
        tree = cKDTree(wrapped)
        found_i, found_j, found_s = [], [], []
        same = tree.query_pairs(reach, output_type="ndarray").astype(np.int64)
        found_i.append(same[:, 0])
        found_j.append(same[:, 1])
        found_s.append(np.zeros((same.shape[0], 3)))
        for s in _image_shifts(lengths, packing.periodic):
            image = wrapped + s
            near = np.flatnonzero(
                np.all((image >= lo - reach) & (image <= lo + lengths + reach), axis=1)
            )
            if near.size == 0:
                continue
            hits = tree.sparse_distance_matrix(cKDTree(image[near]), reach, output_type="ndarray")
            found_i.append(hits["i"].astype(np.int64))
            found_j.append(near[hits["j"]])
            found_s.append(np.broadcast_to(s, (hits.size, 3)))
        i, j = np.concatenate(found_i), np.concatenate(found_j)
        s = np.concatenate(found_s)
        # s is relative to the wrapped positions: x_j + s − x_i in the given coordinates
        s = s + offset[j] - offset[i]
        swap = i > j
        i, j = np.where(swap, j, i), np.where(swap, i, j)
        s = np.where(swap[:, None], -s, s)
        gap = np.linalg.norm(pos[j] + s - pos[i], axis=1) - r[i] - r[j]
        keep = gap < margin
        order = np.lexsort((j[keep], i[keep]))
        pairs = np.column_stack((i[keep], j[keep]))[order]
        shifts = s[keep][order]
        cold, hot = packing.walls if walls is None else (float(walls[0]), float(walls[1]))
        wall_overlap = np.concatenate((r - (pos[:, 0] - cold), r - (hot - pos[:, 0])))
        touching = np.flatnonzero(wall_overlap > -margin)
        return cls(
            n=n,
            pairs=pairs,
            shifts=shifts,
            wall_particles=touching % n,
            wall_sides=touching // n,
            walls=(cold, hot),
        )

    @property
    def n_pairs(self) -> int:
        """Number of pair contacts m."""
        return int(self.pairs.shape[0])

    @property
    def n_wall_contacts(self) -> int:
        """Number of wall contacts w."""
        return int(self.wall_particles.size)

    def branches(self, positions: ArrayLike) -> FloatArray:
        """Branch vectors b = x_j + s − x_i [m], shape (m, 3)."""
        pos = np.asarray(positions, dtype=float)
        return pos[self.pairs[:, 1]] + self.shifts - pos[self.pairs[:, 0]]

    def normals(self, positions: ArrayLike) -> FloatArray:
        """Unit branch vectors n = b/|b|, shape (m, 3) (from i towards j)."""
        b = self.branches(positions)
        return b / np.linalg.norm(b, axis=1, keepdims=True)

    def wall_distances(self, positions: ArrayLike) -> FloatArray:
        """Distance d from each wall contact's centre to its wall [m], shape (w,)."""
        x = np.asarray(positions, dtype=float)[self.wall_particles, 0]
        return np.where(self.wall_sides == 0, x - self.walls[0], self.walls[1] - x)

    def overlaps(self, positions: ArrayLike, radii: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(pair overlaps R_i + R_j − |b|, shape (m,); wall overlaps R_i − d, shape (w,)) [m]."""
        r = np.asarray(radii, dtype=float)
        dist = np.linalg.norm(self.branches(positions), axis=1)
        pair = r[self.pairs[:, 0]] + r[self.pairs[:, 1]] - dist
        return pair, r[self.wall_particles] - self.wall_distances(positions)
