"""Packings as data: particle positions, reference radii, types, box and walls.

A packing is the geometry a DEM engine starts from. It is built by a builder
(``simple_cubic``) or read from anywhere else, and written to a LAMMPS data file
(``write_lammps_data``) that the engine input reads, so no geometry is hard-coded in an
engine input. Columns and layers index a regular packing: particle ``i`` of a simple
cubic bed sits in column ``columns[i]`` (a line of spheres along x, the load axis) at
layer ``layers[i]`` (0 touches the wall at x = 0).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.validation import ParameterError, in_open_interval, integer_at_least, positive

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _frozen(a: ArrayLike, dtype: type, ndim: int, name: str) -> NDArray:
    arr = np.array(a, dtype=dtype)
    if arr.ndim != ndim:
        raise ParameterError(f"{name} must be a {ndim}-d array, got shape {arr.shape}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class Packing:
    """Spheres in an orthogonal box between two flat walls normal to x.

    Attributes:
        positions: centres [m], shape (n, 3).
        radii_ref: reference radii R_ref [m] (radius at T_ref), shape (n,), each > 0.
        types: engine particle types, shape (n,), integers ≥ 1.
        columns: column index of each particle, shape (n,), integers ≥ 0.
        layers: position of each particle along its column, shape (n,), 0 at x = 0.
        box_lo: lower box corner [m]; box_lo[0] is the wall at x = 0.
        box_hi: upper box corner [m]; box_hi[0] is the wall at x = L.
        periodic: periodicity of (x, y, z); x is bounded by the walls, never periodic.
    """

    positions: FloatArray
    radii_ref: FloatArray
    types: IntArray
    columns: IntArray
    layers: IntArray
    box_lo: tuple[float, float, float]
    box_hi: tuple[float, float, float]
    periodic: tuple[bool, bool, bool] = (False, True, True)

    def __post_init__(self) -> None:
        pos = _frozen(self.positions, float, 2, "positions")
        n = pos.shape[0]
        if n < 1 or pos.shape[1] != 3:
            raise ParameterError(f"positions must have shape (n >= 1, 3), got {pos.shape}")
        radii = _frozen(self.radii_ref, float, 1, "radii_ref")
        types = _frozen(self.types, np.int64, 1, "types")
        columns = _frozen(self.columns, np.int64, 1, "columns")
        layers = _frozen(self.layers, np.int64, 1, "layers")
        for name, arr in (("radii_ref", radii), ("types", types), ("columns", columns)):
            if arr.shape != (n,):
                raise ParameterError(f"{name} must have one entry per particle ({n})")
        if layers.shape != (n,):
            raise ParameterError(f"layers must have one entry per particle ({n})")
        if not np.all(np.isfinite(pos)):
            raise ParameterError("positions must be finite")
        if not (np.all(np.isfinite(radii)) and np.all(radii > 0.0)):
            raise ParameterError("radii_ref must be finite and > 0 m")
        if types.min() < 1:
            raise ParameterError("types must be integers >= 1")
        if columns.min() < 0 or layers.min() < 0:
            raise ParameterError("columns and layers must be integers >= 0")
        lo = tuple(float(v) for v in self.box_lo)
        hi = tuple(float(v) for v in self.box_hi)
        if len(lo) != 3 or len(hi) != 3 or not all(map(math.isfinite, lo + hi)):
            raise ParameterError("box_lo and box_hi must be 3 finite numbers each")
        if not all(h > low for low, h in zip(lo, hi, strict=True)):
            raise ParameterError(f"box_hi must exceed box_lo in every direction: {lo} {hi}")
        periodic = tuple(bool(p) for p in self.periodic)
        if len(periodic) != 3 or periodic[0]:
            raise ParameterError("periodic must be 3 flags and x (the wall normal) not periodic")
        if np.any(pos < np.array(lo)) or np.any(pos > np.array(hi)):
            raise ParameterError("every particle centre must lie inside the box")
        for name, value in (("positions", pos), ("radii_ref", radii), ("types", types)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "layers", layers)
        object.__setattr__(self, "box_lo", lo)
        object.__setattr__(self, "box_hi", hi)
        object.__setattr__(self, "periodic", periodic)

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.radii_ref.size)

    @property
    def n_columns(self) -> int:
        """Number of columns."""
        return int(self.columns.max()) + 1

    @property
    def n_layers(self) -> int:
        """Particles per column (the largest layer index + 1)."""
        return int(self.layers.max()) + 1

    @property
    def gap(self) -> float:
        """Distance L between the walls [m]."""
        return self.box_hi[0] - self.box_lo[0]

    def column_order(self) -> IntArray:
        """Particle indices sorted by (column, layer): reshape to (n_columns, n_layers)."""
        return np.lexsort((self.layers, self.columns))


def simple_cubic(
    n: int,
    ny: int = 1,
    nz: int = 1,
    *,
    radius: float,
    strain: float,
    pitch: float | None = None,
) -> Packing:
    """Simple cubic bed of ``ny × nz`` columns of ``n`` spheres, compressed along x.

    The walls are at x = 0 and x = L = 2 n R_ref (1 − ε); centres are placed affinely,
    x_m = (2m − 1) R_ref (1 − ε). The columns sit on a square lattice of spacing
    ``pitch`` (default 2 R_ref, touching) in the periodic y–z plane; a single column
    (ny = nz = 1) is the chain of the paper, Fig 1. The box is periodic along y (z) when
    there is more than one column along it; a single row needs no periodic images.
    """
    n = integer_at_least("particles per column (n)", n, 1)
    ny = integer_at_least("columns along y (ny)", ny, 1)
    nz = integer_at_least("columns along z (nz)", nz, 1)
    radius = positive("radius", radius, "m")
    strain = in_open_interval("strain", strain, 0.0, 1.0)
    pitch = 2.0 * radius if pitch is None else positive("pitch", pitch, "m")
    layer = np.arange(n)
    x = (2.0 * layer + 1.0) * radius * (1.0 - strain)
    jy, jz = np.meshgrid(np.arange(ny), np.arange(nz), indexing="ij")
    jy, jz = jy.ravel(), jz.ravel()
    columns = np.repeat(np.arange(ny * nz), n)
    layers = np.tile(layer, ny * nz)
    pos = np.column_stack(
        (np.tile(x, ny * nz), (np.repeat(jy, n) + 0.5) * pitch, (np.repeat(jz, n) + 0.5) * pitch)
    )
    gap = 2.0 * n * radius * (1.0 - strain)
    return Packing(
        positions=pos,
        radii_ref=np.full(n * ny * nz, radius),
        types=np.ones(n * ny * nz, dtype=np.int64),
        columns=columns,
        layers=layers,
        box_lo=(0.0, 0.0, 0.0),
        box_hi=(gap, ny * pitch, nz * pitch),
        periodic=(False, ny > 1, nz > 1),
    )


def _g(x: float) -> str:
    """Shortest text that reads back as exactly the same double."""
    return repr(float(x))


def write_lammps_data(
    packing: Packing,
    path: Path,
    *,
    densities: Mapping[int, float],
    radii: FloatArray | None = None,
    sections: Mapping[str, FloatArray] | None = None,
    title: str = "alphatilde packing",
) -> Path:
    """Write ``packing`` as a LAMMPS data file for ``atom_style sphere``.

    Atom lines are ``id type diameter density x y z``; atom ids are 1-based packing
    indices. The diameter is 2 R_ref, or 2 ``radii`` (current radii, e.g. thermally
    expanded) with the density scaled by (R_ref/R)³ so that every mass stays that of the
    reference sphere with density ``densities[type]`` [kg/m³].
    ``sections`` adds per-atom sections (name → array of shape (n,) or (n, k)) that
    ``read_data ... fix ID NULL name`` reads into ``fix property/atom`` values.
    """
    missing = sorted(set(int(t) for t in packing.types) - set(densities))
    if missing:
        raise ParameterError(f"densities missing for particle types {missing}")
    n = packing.n
    r = packing.radii_ref if radii is None else np.asarray(radii, dtype=float)
    if r.shape != (n,) or not (np.all(np.isfinite(r)) and np.all(r > 0.0)):
        raise ParameterError(f"radii must be {n} finite values > 0 m")
    lo, hi = packing.box_lo, packing.box_hi
    lines = [
        f"# {title}",
        "",
        f"{n} atoms",
        f"{int(packing.types.max())} atom types",
        "",
        f"{_g(lo[0])} {_g(hi[0])} xlo xhi",
        f"{_g(lo[1])} {_g(hi[1])} ylo yhi",
        f"{_g(lo[2])} {_g(hi[2])} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    for i in range(n):
        t = int(packing.types[i])
        rho = positive(f"density of type {t}", densities[t], "kg/m^3")
        rho *= (packing.radii_ref[i] / r[i]) ** 3
        x, y, z = packing.positions[i]
        lines.append(f"{i + 1} {t} {_g(2.0 * r[i])} {_g(rho)} {_g(x)} {_g(y)} {_g(z)}")
    for name, values in (sections or {}).items():
        if not name.isidentifier():
            raise ParameterError(f"data section name must be an identifier, got {name!r}")
        arr = np.asarray(values, dtype=float).reshape(n, -1)
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"data section {name} must be finite")
        lines += ["", name, ""]
        lines += [f"{i + 1} " + " ".join(_g(v) for v in arr[i]) for i in range(n)]
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path
