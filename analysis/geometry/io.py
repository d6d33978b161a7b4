"""LAMMPS data files (``atom_style sphere``) as the interchange format for packings.

``write_data`` writes what ``read_data`` in LAMMPS and LIGGGHTS reads, and ``read_data``
here reads what LAMMPS ``write_data`` writes for ``atom_style sphere``: a header with the
atom count, the number of atom types and the orthogonal box bounds, then an ``Atoms``
section of ``id type diameter density x y z`` lines (optional image flags ``ix iy iz``
are accepted and ignored, so are ``Velocities`` and other per-atom sections). A data file
does not store boundary flags: y and z are periodic unless told otherwise, x never (the
walls sit at the x bounds). Every malformed line is reported with its number.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from analysis.geometry.packing import Packing
from analysis.validation import ParameterError, positive

FloatArray = NDArray[np.float64]

ATOM_FIELDS = ("id", "type", "diameter", "density", "x", "y", "z")


class DataFileError(ParameterError):
    """A data file is missing, truncated or malformed (the message names the line)."""


@dataclass(frozen=True, eq=False)
class LammpsData:
    """A packing read from a data file, with the per-particle densities [kg/m³]."""

    packing: Packing
    densities: FloatArray


def _g(x: float) -> str:
    """Shortest text that reads back as exactly the same double."""
    return repr(float(x))


def write_data(
    packing: Packing,
    path: Path,
    *,
    densities: Mapping[int, float],
    radii: FloatArray | None = None,
    sections: Mapping[str, FloatArray] | None = None,
    title: str = "alphatilde packing",
) -> Path:
    """Write ``packing`` as a LAMMPS data file for ``atom_style sphere``.

    Atom lines are ``id type diameter density x y z`` with the packing's ids. The diameter
    is 2 R_ref, or 2 ``radii`` (current radii, e.g. thermally expanded) with the density
    scaled by (R_ref/R)³ so that every mass stays that of the reference sphere of density
    ``densities[type]``. ``sections`` adds per-atom sections (name → array of shape (n,) or
    (n, k)) that ``read_data ... fix ID NULL name`` reads into ``fix property/atom`` values.
    """
    missing = sorted(set(int(t) for t in packing.types) - set(densities))
    if missing:
        raise ParameterError(f"densities missing for particle types {missing}")
    n = packing.n
    r = packing.radii_ref if radii is None else np.asarray(radii, dtype=float)
    if r.shape != (n,) or not (np.all(np.isfinite(r)) and np.all(r > 0.0)):
        raise ParameterError(f"radii must be {n} finite values > 0 m")
    rho_type = {t: positive(f"density of type {t}", densities[t], "kg/m^3") for t in densities}
    rho = np.array([rho_type[int(t)] for t in packing.types]) * (packing.radii_ref / r) ** 3
    lo, hi = packing.box_lo, packing.box_hi
    lines = [
        f"# {title}",
        "",
        f"{n} atoms",
        f"{packing.n_types} atom types",
        "",
        f"{_g(lo[0])} {_g(hi[0])} xlo xhi",
        f"{_g(lo[1])} {_g(hi[1])} ylo yhi",
        f"{_g(lo[2])} {_g(hi[2])} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    ids, types, pos = packing.ids, packing.types, packing.positions
    lines += [
        f"{ids[i]} {types[i]} {_g(2.0 * r[i])} {_g(rho[i])} "
        f"{_g(pos[i, 0])} {_g(pos[i, 1])} {_g(pos[i, 2])}"
        for i in range(n)
    ]
    for name, values in (sections or {}).items():
        if not name.isidentifier():
            raise ParameterError(f"data section name must be an identifier, got {name!r}")
        arr = np.asarray(values, dtype=float).reshape(n, -1)
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"data section {name} must be finite")
        lines += ["", name, ""]
        lines += [f"{ids[i]} " + " ".join(_g(v) for v in arr[i]) for i in range(n)]
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path


def _number(text: str, what: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise DataFileError(f"{where}: {what} is not a number: {text!r}") from None
    if not np.isfinite(value):
        raise DataFileError(f"{where}: {what} must be finite, got {text!r}")
    return value


def _integer(text: str, what: str, where: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise DataFileError(f"{where}: {what} is not an integer: {text!r}") from None


def read_data(path: Path, *, periodic: tuple[bool, bool, bool] = (False, True, True)) -> LammpsData:
    """Read an ``atom_style sphere`` data file; the x box bounds are the walls.

    Raises ``DataFileError`` naming the file and line for a missing or malformed header,
    a tilted box, a truncated or malformed ``Atoms`` section, duplicate ids, a type outside
    ``1..atom types``, a non-positive diameter or density, or a centre outside the box.
    """
    path = Path(path)
    try:
        raw = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(f"{path}: cannot read the data file: {exc}") from None
    lines = [ln.split("#", 1)[0].strip() for ln in raw]
    comments = [ln.split("#", 1)[1].strip() if "#" in ln else "" for ln in raw]
    n_atoms = n_types = None
    bounds: dict[str, tuple[float, float]] = {}
    i = 1  # the first line is the title
    while i < len(lines):
        words = lines[i].split()
        where = f"{path}:{i + 1}"
        if not words:
            i += 1
            continue
        if words[0][0].isalpha():
            break  # first section keyword
        if words[-2:] in (["xlo", "xhi"], ["ylo", "yhi"], ["zlo", "zhi"]) and len(words) == 4:
            lo, hi = (_number(w, f"{words[-2]}/{words[-1]}", where) for w in words[:2])
            bounds[words[-2][0]] = (lo, hi)
        elif words[-3:] == ["xy", "xz", "yz"]:
            raise DataFileError(f"{where}: a tilted (triclinic) box is not supported")
        elif words[1:] == ["atoms"]:
            n_atoms = _integer(words[0], "the atom count", where)
        elif words[1:] == ["atom", "types"]:
            n_types = _integer(words[0], "the number of atom types", where)
        elif len(words) >= 2 and _integer(words[0], f"the count of {words[1]}", where) != 0:
            raise DataFileError(f"{where}: {' '.join(words[1:])} are not part of a sphere packing")
        i += 1
    header = f"{path}: header"
    if n_atoms is None or n_atoms < 1:
        raise DataFileError(f"{header}: no 'N atoms' line with N >= 1")
    if n_types is None or n_types < 1:
        raise DataFileError(f"{header}: no 'N atom types' line with N >= 1")
    for axis in "xyz":
        if axis not in bounds:
            raise DataFileError(f"{header}: no '{axis}lo {axis}hi' line")
    rows: list[list[float]] | None = None
    while i < len(lines):
        words = lines[i].split()
        if not words:
            i += 1
            continue
        section, start = words[0], i
        if len(words) != 1 or not section.isidentifier():
            raise DataFileError(f"{path}:{i + 1}: expected a section keyword, got {raw[i]!r}")
        i += 1
        body: list[tuple[int, list[str]]] = []
        while i < len(lines) and len(body) < n_atoms:
            if lines[i]:
                if lines[i].split()[0][0].isalpha() and len(lines[i].split()) == 1:
                    break
                body.append((i, lines[i].split()))
            i += 1
        if len(body) < n_atoms:
            raise DataFileError(
                f"{path}:{i}: section {section} (line {start + 1}) ends after {len(body)} of "
                f"{n_atoms} lines: the file is truncated"
            )
        if section != "Atoms":
            continue  # Velocities and per-atom property sections are not geometry
        style = comments[start].split()
        if style and style[0] != "sphere":
            raise DataFileError(
                f"{path}:{start + 1}: Atoms section of style {style[0]!r}; 'sphere' is needed"
            )
        rows = []
        for j, words in body:
            where = f"{path}:{j + 1}"
            if len(words) not in (7, 10):
                raise DataFileError(
                    f"{where}: expected 7 fields ({' '.join(ATOM_FIELDS)}) or 10 with image "
                    f"flags, got {len(words)}"
                )
            atom_id = _integer(words[0], "id", where)
            atom_type = _integer(words[1], "type", where)
            values = [
                _number(w, f, where) for w, f in zip(words[2:7], ATOM_FIELDS[2:], strict=True)
            ]
            if atom_id < 1:
                raise DataFileError(f"{where}: id must be >= 1, got {atom_id}")
            if not 1 <= atom_type <= n_types:
                raise DataFileError(f"{where}: type {atom_type} outside 1..{n_types}")
            if values[0] <= 0.0 or values[1] <= 0.0:
                raise DataFileError(f"{where}: diameter and density must be > 0")
            rows.append([atom_id, atom_type, *values, j + 1])
    if rows is None:
        raise DataFileError(f"{path}: no Atoms section")
    table = np.array(rows, dtype=float)
    order = np.argsort(table[:, 0], kind="stable")
    table = table[order]
    ids = table[:, 0].astype(np.int64)
    dup = np.flatnonzero(np.diff(ids) == 0)
    if dup.size:
        raise DataFileError(f"{path}:{int(table[dup[0] + 1, 7])}: duplicate atom id {ids[dup[0]]}")
    lo = tuple(bounds[a][0] for a in "xyz")
    hi = tuple(bounds[a][1] for a in "xyz")
    outside = np.flatnonzero(np.any((table[:, 4:7] < lo) | (table[:, 4:7] > hi), axis=1))
    if outside.size:
        k = int(outside[0])
        raise DataFileError(
            f"{path}:{int(table[k, 7])}: atom {ids[k]} lies outside the box {lo}–{hi}"
        )
    try:
        packing = Packing(
            positions=table[:, 4:7],
            radii_ref=0.5 * table[:, 2],
            types=table[:, 1].astype(np.int64),
            box_lo=lo,
            box_hi=hi,
            periodic=periodic,
            ids=ids,
        )
    except ParameterError as exc:
        raise DataFileError(f"{path}: {exc}") from None
    return LammpsData(packing, table[:, 3].copy())
