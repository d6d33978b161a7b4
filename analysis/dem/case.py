"""Engine-agnostic DEM cases, in parts: the bed, the loads, the laws and the run control.

A ``DEMCase`` is the physics of one steady-state run; which engine runs it is a separate
choice (``analysis.dem.api``). Its parts:

* the bed: a simple-cubic lattice compressed by a strain (``LatticeBed``, the paper's
  chain when it has one column) or any packing (``PackingBed``, e.g. read from a LAMMPS
  data file), with the lateral constraint the solvers and engines apply;
* the loads: T1 at the wall at x_lo, T2 at the wall at x_hi, T_ref (default T1) at which
  the radii are R_ref;
* the laws: material, wall model and contact-conductance law (``None`` = the engine's own);
* the run control: tolerance, step limit, expansion cadence and numerics safety factors.

Every part is a frozen dataclass validated at construction; ``to_dict``/``from_dict``
round-trip a case through ``case.json`` exactly.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from analysis.contact import CONDUCTANCE_LAWS, RADIUS_LAWS, LawModel, law_model
from analysis.geometry.io import read_data
from analysis.geometry.lattice import SimpleCubic
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304, Material, get_material, material_radius
from analysis.models.pma import WALL_MODELS, Chain, Wall, resolve_walls
from analysis.validation import (
    ParameterError,
    choice,
    in_open_interval,
    integer_at_least,
    positive,
    real,
    temperature,
)

FloatArray = NDArray[np.float64]

#: Lateral constraints: ``locked`` moves particles along x only (a frictionless simple-cubic
#: lattice has no shear stiffness, so every solver and engine locks it the same way);
#: ``free`` is full 3D motion (random packings).
LATERAL_CONSTRAINTS: tuple[str, ...] = ("locked", "free")

#: Lateral clearance of the default lattice pitch: columns sit 2 R_max (1 + this) apart,
#: R_max the radius at the hottest wall temperature, so neighbouring columns never touch
#: (the paper's Section 2.1 assumption).
LATERAL_CLEARANCE = 1e-3

#: Heating paths: ``quasi-static`` (both wall temperatures ramp linearly from T_ref to T1,
#: T2 together, then hold until converged: the reference path) and ``sudden`` (walls at T1,
#: T2 from the first step, particles starting on the linear profile between them).
HEATING_PATHS: tuple[str, ...] = ("quasi-static", "sudden")


@dataclass(frozen=True)
class Loads:
    """Wall temperatures [K]: T1 (``t_cold``) at x_lo, T2 (``t_hot``) at x_hi, T_ref, and
    the heating path (one of ``HEATING_PATHS``; None: the bed's default, see ``DEMCase``)."""

    t_cold: float
    t_hot: float
    t_ref: float | None = None
    path: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "t_cold", temperature("t_cold", self.t_cold))
        object.__setattr__(self, "t_hot", temperature("t_hot", self.t_hot))
        t_ref = self.t_cold if self.t_ref is None else temperature("t_ref", self.t_ref)
        object.__setattr__(self, "t_ref", t_ref)
        if self.path is not None:
            choice("path", self.path, HEATING_PATHS)

    @property
    def delta_t(self) -> float:
        """T2 − T1 [K]."""
        return self.t_hot - self.t_cold


#: Largest Coulomb friction coefficient a case accepts.
MAX_FRICTION = 1.0


@dataclass(frozen=True)
class Laws:
    """Material, wall model (``same`` or ``rigid``), conductance law (None: the engine's) and
    the Coulomb friction coefficient μ of the contacts (particle–particle and particle–wall).

    ``friction`` = 0 (default) is the frictionless contact of the paper, the PMA and the
    network solver. μ in (0, ``MAX_FRICTION``] adds a history-dependent tangential force
    (|F_t| ≤ μ F_n): only engines that model it accept it (``TemplateEngine.friction``),
    and such a case has no exact reference (``analysis.dem.reference.no_reference``).
    """

    material: Material = STAINLESS_304
    wall: str = "same"
    conductance: str | None = None
    friction: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.material, Material):
            raise ParameterError(f"material must be a Material, got {self.material!r}")
        choice("wall", self.wall, WALL_MODELS)
        if self.conductance is not None:
            choice("conductance", self.conductance, CONDUCTANCE_LAWS)
        mu = real("friction", self.friction)
        if not 0.0 <= mu <= MAX_FRICTION:
            raise ParameterError(f"friction must lie in [0, {MAX_FRICTION:g}], got {mu!r}")
        object.__setattr__(self, "friction", mu)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view (material by name); ``friction`` only when it is not 0,
        so frictionless cases keep the description they had."""
        d: dict[str, Any] = {**asdict(self), "material": self.material.name}
        if self.friction == 0.0:
            del d["friction"]
        return d


@dataclass(frozen=True)
class RunControl:
    """How an engine runs a case to its steady state.

    Attributes:
        tolerance: convergence tolerance on the relative window change of wall force and
            heat flow and on the force and heat imbalances between the walls, in
            [1e-12, 1).
        max_steps: step limit (default: 200 slowest relaxation times).
        expansion_every: update radii from temperatures every this many steps; 0 keeps
            the initial radii (no thermal expansion update; for cost measurements).
        heat_capacity_scale: factor on the physical heat capacity (default: automatic).
        thermal_safety: fraction of the explicit temperature update's stability bound
            used by the automatic heat-capacity scaling, in (0, 1).
        timestep_safety: time step as a fraction of the explicit integrator's bound
            2/ω_max, in (0, 1).
        ramp_times: length of the quasi-static wall-temperature ramp in slowest relaxation
            times (the larger of the thermal and mechanical one), ≥ 1.
        heat_tolerance: tolerance of the two heat measures (window change, imbalance) on
            their own, in [1e-12, 1); ``None`` (default): ``tolerance``. The engines judge
            the largest of the force measures and the heat measures times ``heat_weight``
            against ``tolerance``.
    """

    tolerance: float = 1e-6
    max_steps: int | None = None
    expansion_every: int = 10
    heat_capacity_scale: float | None = None
    thermal_safety: float = 0.5
    timestep_safety: float = 0.25
    ramp_times: float = 50.0
    heat_tolerance: float | None = None

    def __post_init__(self) -> None:
        given = ("tolerance",) if self.heat_tolerance is None else ("tolerance", "heat_tolerance")
        for name in given:
            tol = in_open_interval(name, getattr(self, name), 0.0, 1.0)
            if tol < 1e-12:
                raise ParameterError(f"{name} must be >= 1e-12 (round-off level), got {tol!r}")
            object.__setattr__(self, name, tol)
        if self.max_steps is not None:
            object.__setattr__(self, "max_steps", integer_at_least("max_steps", self.max_steps, 1))
        object.__setattr__(
            self, "expansion_every", integer_at_least("expansion_every", self.expansion_every, 0)
        )
        if self.heat_capacity_scale is not None:
            scale = positive("heat_capacity_scale", self.heat_capacity_scale)
            object.__setattr__(self, "heat_capacity_scale", scale)
        for name in ("thermal_safety", "timestep_safety"):
            object.__setattr__(self, name, in_open_interval(name, getattr(self, name), 0.0, 1.0))
        ramp = positive("ramp_times", self.ramp_times)
        if ramp < 1.0:
            raise ParameterError(f"ramp_times must be >= 1 relaxation time, got {ramp!r}")
        object.__setattr__(self, "ramp_times", ramp)

    @property
    def heat_limit(self) -> float:
        """The heat measures' tolerance: ``heat_tolerance``, else ``tolerance``."""
        return self.tolerance if self.heat_tolerance is None else self.heat_tolerance

    @property
    def heat_weight(self) -> float:
        """tolerance / heat_limit: the factor on the heat measures before they are judged
        with the force measures against ``tolerance`` (1 by default)."""
        return self.tolerance / self.heat_limit

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view; a ``heat_tolerance`` of ``None`` is left out, so cases
        with one tolerance keep the description they had."""
        d = asdict(self)
        if self.heat_tolerance is None:
            del d["heat_tolerance"]
        return d


@dataclass(frozen=True)
class LatticeBed:
    """A simple-cubic bed of ``columns = (ny, nz)`` columns of ``n_particles`` spheres.

    Attributes:
        n_particles: spheres per column N (≥ 1).
        columns: (ny, nz), periodic in y (z) when ny (nz) > 1.
        radius: reference radius R_ref [m] at T_ref.
        strain: compaction strain ε ∈ (0, 1); wall gap L = 2 N R_ref (1 − ε).
        lateral_pitch: column spacing [m]; default 2 R_max (1 + 10⁻³), R_max the radius at
            the hottest wall, so columns never touch; 2 R_ref makes lateral neighbours
            touch, so heating closes lateral contacts.

    Lateral motion is locked: the frictionless lattice has no shear stiffness.
    """

    strain: float
    n_particles: int = 10
    columns: tuple[int, int] = (1, 1)
    radius: float = 1e-3
    lateral_pitch: float | None = None

    kind = "lattice"
    lateral = "locked"

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "n_particles", integer_at_least("n_particles", self.n_particles, 1)
        )
        cols = tuple(self.columns)
        if len(cols) != 2:
            raise ParameterError(f"columns must be (ny, nz), got {self.columns!r}")
        cols = (
            integer_at_least("columns ny", cols[0], 1),
            integer_at_least("columns nz", cols[1], 1),
        )
        object.__setattr__(self, "columns", cols)
        object.__setattr__(self, "radius", positive("radius", self.radius, "m"))
        object.__setattr__(self, "strain", in_open_interval("strain", self.strain, 0.0, 1.0))
        if self.lateral_pitch is not None:
            pitch = positive("lateral_pitch", self.lateral_pitch, "m")
            object.__setattr__(self, "lateral_pitch", pitch)

    def lattice(self, largest_radius: float) -> SimpleCubic:
        """The lattice, with the default pitch set from the largest radius the run reaches."""
        pitch = self.lateral_pitch
        if pitch is None:
            pitch = 2.0 * max(largest_radius, self.radius) * (1.0 + LATERAL_CLEARANCE)
        return SimpleCubic(self.n_particles, *self.columns, self.radius, self.strain, pitch)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable parameters."""
        return {"kind": self.kind, **asdict(self), "columns": list(self.columns)}


@dataclass(frozen=True, eq=False)
class PackingBed:
    """Any packing: the file's isothermal state at T_ref, walls at its x bounds.

    Attributes:
        packing: the packing (radii are R_ref at T_ref).
        source: the data file it was read from ('' if built in code).
        lateral: ``free`` (3D, the default) or ``locked`` (x only, for lattices).
    """

    packing: Packing
    source: str = ""
    lateral: str = "free"

    kind = "packing"

    def __post_init__(self) -> None:
        if not isinstance(self.packing, Packing):
            raise ParameterError(f"packing must be a Packing, got {self.packing!r}")
        choice("lateral", self.lateral, LATERAL_CONSTRAINTS)

    @classmethod
    def from_file(cls, path: Path, lateral: str = "free") -> PackingBed:
        """Read a LAMMPS data file (``atom_style sphere``; y and z periodic)."""
        return cls(read_data(Path(path)).packing, str(Path(path).resolve()), lateral)

    @property
    def digest(self) -> str:
        """SHA-256 of the packing's arrays and box: identifies the geometry."""
        p = self.packing
        h = hashlib.sha256()
        for a in (p.positions, p.radii_ref, p.types, p.ids):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(repr((p.box_lo, p.box_hi, p.periodic)).encode())
        return h.hexdigest()

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable description (the geometry is written to the case directory)."""
        return {"kind": self.kind, "source": self.source, "lateral": self.lateral,
                "n": self.packing.n, "periodic": list(self.packing.periodic),
                "sha256": self.digest}  # fmt: skip


Bed = LatticeBed | PackingBed


@dataclass(frozen=True, eq=False)
class DEMCase:
    """One steady-state case: bed, loads, laws and run control (SI units).

    The heating path defaults to ``quasi-static`` for a packing bed (a random packing can
    rearrange as it heats, so its state depends on the path; the ramp is the reference
    path) and to ``sudden`` for a lattice bed (a lattice does not rearrange, both paths
    reach the same state, and the sudden start is the shorter run and keeps the chain runs
    as they were).

    Raises ``ParameterError`` at construction if a radius would become non-positive at a
    wall temperature, or a lattice's spheres would not fill the gap at the coldest state.
    """

    bed: Bed
    loads: Loads
    laws: Laws = field(default_factory=Laws)
    control: RunControl = field(default_factory=RunControl)

    def __post_init__(self) -> None:
        for name, kind in (("bed", (LatticeBed, PackingBed)), ("loads", Loads),
                           ("laws", Laws), ("control", RunControl)):  # fmt: skip
            if not isinstance(getattr(self, name), kind):
                raise ParameterError(f"{name} must be a {kind}, got {getattr(self, name)!r}")
        if self.loads.path is None:
            default = "sudden" if isinstance(self.bed, LatticeBed) else "quasi-static"
            object.__setattr__(self, "loads", replace(self.loads, path=default))
        mat = self.laws.material
        walls = (self.loads.t_cold, self.loads.t_hot)
        mat.check_temperatures([*walls, self.t_ref], "the wall and reference temperatures")
        for name, t in zip(("t_cold", "t_hot"), walls, strict=True):
            strain = float(mat.thermal_strain(t - self.t_ref, self.t_ref, self.t_ref))
            if not strain > -1.0:
                raise ParameterError(
                    f"{name}: the thermal strain must be > -1 (radius stays positive), got "
                    f"{strain!r}"
                )
        if isinstance(self.bed, LatticeBed):
            bed = self.bed
            coldest = float(self._radius(bed.radius, self._t_extreme(False)))
            closure = 2.0 * bed.n_particles * (coldest - bed.radius * (1.0 - bed.strain))
            if not closure > 0.0:
                raise ParameterError(
                    f"strain {bed.strain!r} is too small: at {self._t_extreme(False)!r} K the "
                    "spheres do not fill the gap (thermal contraction below t_ref); raise "
                    "strain or t_ref"
                )

    @classmethod
    def lattice(
        cls,
        *,
        strain: float,
        t_cold: float,
        t_hot: float,
        t_ref: float | None = None,
        n_particles: int = 10,
        columns: tuple[int, int] = (1, 1),
        radius: float = 1e-3,
        lateral_pitch: float | None = None,
        path: str | None = None,
        material: Material = STAINLESS_304,
        wall: str = "same",
        conductance: str | None = None,
        friction: float = 0.0,
        **control: Any,
    ) -> DEMCase:
        """A simple-cubic case from flat keyword arguments (``control``: ``RunControl``'s)."""
        return cls(
            LatticeBed(strain, n_particles, columns, radius, lateral_pitch),
            Loads(t_cold, t_hot, t_ref, path),
            Laws(material, wall, conductance, friction),
            RunControl(**control),
        )

    # -- derived quantities -------------------------------------------------------------

    @property
    def t_ref(self) -> float:
        """T_ref [K]."""
        return float(self.loads.t_ref)  # type: ignore[arg-type]

    @property
    def path(self) -> str:
        """The heating path (``quasi-static`` or ``sudden``)."""
        return str(self.loads.path)

    @property
    def lateral(self) -> str:
        """``locked`` or ``free``."""
        return self.bed.lateral

    def _t_extreme(self, largest: bool) -> float:
        """Wall temperature at which the spheres are largest (or smallest)."""
        walls = (self.loads.t_cold, self.loads.t_hot)
        radii = [float(self._radius(1.0, t)) for t in walls]
        return walls[int(np.argmax(radii))] if largest else walls[int(np.argmin(radii))]

    @property
    def t_max_radius(self) -> float:
        """Wall temperature at which the spheres are largest [K]."""
        return self._t_extreme(True)

    @cached_property
    def lattice_geometry(self) -> SimpleCubic | None:
        """The simple-cubic lattice of a ``LatticeBed`` (None for other packings)."""
        if not isinstance(self.bed, LatticeBed):
            return None
        hottest = float(self._radius(self.bed.radius, self.t_max_radius))
        return self.bed.lattice(hottest)

    @cached_property
    def packing(self) -> Packing:
        """The packing at T_ref (lattices affinely compressed)."""
        lattice = self.lattice_geometry
        return self.bed.packing if lattice is None else lattice.packing()  # type: ignore[union-attr]

    @property
    def gap(self) -> float:
        """Wall gap L [m]."""
        return self.packing.gap

    @property
    def expansion(self) -> FloatArray:
        """α of every particle [1/K] (the constant coefficient, or the table's at T_ref)."""
        return np.full(self.packing.n, self.laws.material.expansion)

    def _radius(self, r_ref: FloatArray | float, t: FloatArray | float) -> FloatArray:
        """The one R(T) law (``analysis.materials.material_radius``)."""
        t = np.asarray(t, dtype=float)
        return material_radius(self.laws.material, r_ref, t - self.t_ref, self.t_ref, self.t_ref)

    def radius_at(self, t: FloatArray | float, radius_law: str = "linear") -> FloatArray:
        """Radius of every particle at temperature(s) ``t`` under ``radius_law``
        (``analysis.contact.RADIUS_LAWS``): ``linear`` is the one R(T) law, ``exponential``
        R_ref exp(α(T − T_ref)) with the material's constant α."""
        if radius_law == "linear":
            return self._radius(self.packing.radii_ref, t)
        choice("radius_law", radius_law, RADIUS_LAWS)
        if self.laws.material.thermal_strain_table is not None:
            raise ParameterError(
                f"radius_law {radius_law!r} needs a constant expansion coefficient"
            )
        alpha = self.laws.material.expansion
        return self.packing.radii_ref * np.exp(alpha * (np.asarray(t, dtype=float) - self.t_ref))

    def chain(self) -> Chain:
        """One column of a lattice as a PMA chain (``ParameterError`` for other packings)."""
        if not isinstance(self.bed, LatticeBed):
            raise ParameterError("only a lattice bed has a PMA chain; this case is a packing")
        return Chain.uniform(self.bed.n_particles, self.bed.radius, self.laws.material)

    @property
    def walls(self) -> tuple[Wall, Wall]:
        """(cold, hot) wall properties under the wall model."""
        if self.laws.wall == "rigid":
            return resolve_walls("rigid", Chain.uniform(1, 1.0, self.laws.material))
        wall = Wall.of(self.laws.material)
        return wall, wall

    @property
    def conductance(self) -> str:
        """The conductance law (``ParameterError`` while it is still the engine's default)."""
        if self.laws.conductance is None:
            raise ParameterError("the conductance law is not resolved: let an engine take the case")
        return self.laws.conductance

    @property
    def law_model(self) -> LawModel:
        """R(T), stiffness and walls the conductance law comes with (``analysis.contact``)."""
        return law_model(self.conductance)

    @property
    def wall_radius(self) -> float:
        """Radius of the walls under the law model [m] (inf: flat walls)."""
        return self.law_model.wall_radius_factor * float(np.max(self.packing.radii_ref))

    def with_conductance(self, law: str) -> DEMCase:
        """The same case under another conductance law."""
        return replace(self, laws=replace(self.laws, conductance=law))

    # -- serialisation ------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view; ``from_dict`` reads it back."""
        return {
            "bed": self.bed.to_dict(),
            "loads": asdict(self.loads),
            "laws": self.laws.to_dict(),
            "control": self.control.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any], packing: Packing | None = None) -> DEMCase:
        """The case ``to_dict`` wrote; a packing bed needs its ``packing`` (checked by hash)."""
        try:
            bed_d = dict(d["bed"])
            kind = bed_d.pop("kind")
            if kind == "lattice":
                bed_d["columns"] = tuple(bed_d["columns"])
                bed: Bed = LatticeBed(**bed_d)
            elif kind == "packing":
                if packing is None:
                    raise ParameterError("a packing case needs its packing to be read back")
                bed = PackingBed(packing, bed_d["source"], bed_d["lateral"])  # type: ignore[assignment]
                if bed.digest != bed_d["sha256"]:
                    raise ParameterError("the packing does not match the case's sha256")
            else:
                raise ParameterError(f"unknown bed kind {kind!r}")
            laws = dict(d["laws"])
            laws["material"] = get_material(laws["material"])
            return cls(bed, Loads(**d["loads"]), Laws(**laws), RunControl(**d["control"]))
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"not a DEM case description: {exc!r}") from None
