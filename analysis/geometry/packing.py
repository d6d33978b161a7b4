"""Packings as plain data: positions, reference radii, types, box, periodicity and walls.

A packing is the geometry every solver and engine starts from, whether a builder made it
(``analysis.geometry.lattice``), a generator or a LAMMPS data file
(``analysis.geometry.io``). It carries no lattice labels: the two walls are flat, normal
to x, at the box's x bounds (``box_lo[0]`` the cold wall at T1, ``box_hi[0]`` the hot wall
at T2); y and z may be periodic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.validation import ParameterError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def frozen_array(a: ArrayLike, dtype: type, ndim: int, name: str) -> NDArray:
    """A read-only copy of ``a`` with ``ndim`` dimensions (else ``ParameterError``)."""
    arr = np.array(a, dtype=dtype)
    if arr.ndim != ndim:
        raise ParameterError(f"{name} must be a {ndim}-d array, got shape {arr.shape}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class Packing:
    """Spheres in an orthogonal box between two flat walls normal to x (SI units).

    Attributes:
        positions: centres [m], shape (n, 3).
        radii_ref: reference radii R_ref [m] (radius at T_ref), shape (n,), each > 0.
        types: particle (material) types, shape (n,), integers ≥ 1.
        box_lo: lower box corner [m]; ``box_lo[0]`` is the cold wall (T1).
        box_hi: upper box corner [m]; ``box_hi[0]`` is the hot wall (T2).
        periodic: periodicity of (x, y, z); x is bounded by the walls, never periodic.
        ids: particle ids (file ids), shape (n,), distinct integers ≥ 1; default 1..n.
    """

    positions: FloatArray
    radii_ref: FloatArray
    types: IntArray
    box_lo: tuple[float, float, float]
    box_hi: tuple[float, float, float]
    periodic: tuple[bool, bool, bool] = (False, True, True)
    ids: IntArray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        pos = frozen_array(self.positions, float, 2, "positions")
        n = pos.shape[0]
        if n < 1 or pos.shape[1] != 3:
            raise ParameterError(f"positions must have shape (n >= 1, 3), got {pos.shape}")
        radii = frozen_array(self.radii_ref, float, 1, "radii_ref")
        types = frozen_array(self.types, np.int64, 1, "types")
        ids = frozen_array(
            np.arange(1, n + 1) if self.ids is None else self.ids, np.int64, 1, "ids"
        )
        for name, arr in (("radii_ref", radii), ("types", types), ("ids", ids)):
            if arr.shape != (n,):
                raise ParameterError(f"{name} must have one entry per particle ({n})")
        if not np.all(np.isfinite(pos)):
            raise ParameterError("positions must be finite")
        if not (np.all(np.isfinite(radii)) and np.all(radii > 0.0)):
            raise ParameterError("radii_ref must be finite and > 0 m")
        if types.min() < 1:
            raise ParameterError("types must be integers >= 1")
        if ids.min() < 1 or np.unique(ids).size != n:
            raise ParameterError("ids must be distinct integers >= 1")
        lo = tuple(float(v) for v in self.box_lo)
        hi = tuple(float(v) for v in self.box_hi)
        if len(lo) != 3 or len(hi) != 3 or not all(map(math.isfinite, lo + hi)):
            raise ParameterError("box_lo and box_hi must be 3 finite numbers each")
        if not all(h > low for low, h in zip(lo, hi, strict=True)):
            raise ParameterError(f"box_hi must exceed box_lo in every direction: {lo} {hi}")
        periodic = tuple(bool(p) for p in self.periodic)
        if len(periodic) != 3 or periodic[0]:
            raise ParameterError("periodic must be 3 flags and x (the wall normal) not periodic")
        outside = np.flatnonzero(np.any((pos < np.array(lo)) | (pos > np.array(hi)), axis=1))
        if outside.size:
            i = int(outside[0])
            raise ParameterError(
                f"particle {int(ids[i])} at {pos[i].tolist()} lies outside the box {lo}–{hi}"
            )
        for name, value in (("positions", pos), ("radii_ref", radii), ("types", types)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "ids", ids)
        object.__setattr__(self, "box_lo", lo)
        object.__setattr__(self, "box_hi", hi)
        object.__setattr__(self, "periodic", periodic)

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.radii_ref.size)

    @property
    def n_types(self) -> int:
        """Largest particle type (types are 1..n_types)."""
        return int(self.types.max())

    @property
    def walls(self) -> tuple[float, float]:
        """x of the cold and the hot wall [m]."""
        return self.box_lo[0], self.box_hi[0]

    @property
    def gap(self) -> float:
        """Distance L between the walls [m]."""
        return self.box_hi[0] - self.box_lo[0]

    @property
    def lengths(self) -> FloatArray:
        """Box edge lengths [m]."""
        return np.asarray(self.box_hi) - np.asarray(self.box_lo)

    @property
    def cross_section(self) -> float:
        """Wall area A = L_y L_z [m²]."""
        return float(self.lengths[1] * self.lengths[2])

    def wrap(self, positions: ArrayLike | None = None) -> FloatArray:
        """``positions`` (default: the packing's own) with the periodic coordinates wrapped
        into the box, lo + ((x − lo) mod length); non-periodic ones as given."""
        pos = np.array(self.positions if positions is None else positions, dtype=float)
        lo, lengths = np.asarray(self.box_lo), self.lengths
        axes = np.array(self.periodic)
        pos[:, axes] = lo[axes] + np.mod(pos[:, axes] - lo[axes], lengths[axes])
        return pos

    def with_positions(self, positions: ArrayLike) -> Packing:
        """The same packing with other centres."""
        return Packing(
            positions, self.radii_ref, self.types, self.box_lo, self.box_hi, self.periodic, self.ids
        )
