"""Particle Mechanics Approach: exact discrete steady state of a chain between walls (Eqs 1–10).

A chain of N spheres sits between a wall at x = 0 held at T1 and a wall at x = L held at T2,
with L = L_i (1 − ε) and L_i = 2 Σ R_ref,m (= 2 N R_ref for identical spheres). Particle
radii follow the linear expansion law R_m = R_ref,m [1 + α_m (T_m − T_ref)]. At steady
state every contact carries the same Hertz force F (Eq 1) and the same heat flow Q (Eq 2),
so the N + 1 contacts are in series:

    γ_c = g_c F^{2/3},  g_c = [3/(4 E_c √R_c)]^{2/3}                 (Eq 3 inverted)
    Σ_c γ_c = 2 Σ_m R_m − L  ⇒  F = [(2 Σ R_m − L)/Σ_c g_c]^{3/2}     (Eq 6 summed)
    Q = (T2 − T1)/Σ_c H_c^{-1},  T_m = T1 + Q Σ_{c<m} H_c^{-1}          (Eq 7 in series)

Given the temperatures everything is closed form, so the solver iterates T ↦ T(F, Q)
to a fixed point; every iteration is a handful of vectorised O(N) operations. The
contraction factor is ≈ α ΔT / 3, so a few iterations reach machine precision.

Temperature-dependent materials (``Material`` with property tables) are evaluated inside
the iteration: each particle's E, ν and k at its own temperature (``property_temperature
= "particle"``, default) or both bodies of a contact at the contact temperature
(T^m + T^n)/2 of Eq 20 (``"contact"``); radii follow R_ref[1 + ε_th(T) − ε_th(T_ref)].
A ``same`` wall has the properties of the adjacent particle's material at the wall's
temperature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from analysis.contact import (
    CONDUCTANCE_LAWS,
    NORMAL_LAWS,
    RADIUS_LAWS,
    STIFFNESS_MODELS,
    YIELD_ONSET_FACTOR,
    conductance,
    normal_force,
    reduced_modulus,
    reduced_radius,
    thornton_overlap,
    yield_overlap,
)
from analysis.materials import Material
from analysis.validation import (
    ParameterError,
    choice,
    expansion_factor,
    in_open_interval,
    integer_at_least,
    positive,
    real,
    temperature,
)

FloatArray = NDArray[np.float64]

#: Named wall models: ``same`` is a flat wall of the adjacent particle's material (what
#: LAMMPS ``fix wall/gran`` does); ``rigid`` is infinitely stiff and perfectly conducting.
WALL_MODELS: tuple[str, ...] = ("same", "rigid")
#: Where a contact's temperature-dependent properties are evaluated: ``particle`` (each
#: body at its own temperature, default) or ``contact`` (both at (T^m + T^n)/2, Eq 20).
PROPERTY_TEMPERATURES: tuple[str, ...] = ("particle", "contact")


class PMAConvergenceError(RuntimeError):
    """The PMA iteration did not reach the requested residual."""


class ContactLostError(RuntimeError):
    """The particles do not fill the gap: no compressive steady state exists."""


class OverlapTooLargeError(RuntimeError):
    """An overlap reaches a sphere's centre: outside the small-strain Hertz model."""


@dataclass(frozen=True)
class Wall:
    """Explicit flat-wall properties; ``inf`` modulus is rigid, ``inf`` conductivity is ideal."""

    youngs_modulus: float
    poisson_ratio: float
    conductivity: float

    def __post_init__(self) -> None:
        for name in ("youngs_modulus", "conductivity"):
            value = real(f"wall {name}", getattr(self, name))
            if value <= 0.0:
                raise ParameterError(f"wall {name} must be > 0 (inf allowed), got {value!r}")
            object.__setattr__(self, name, value)
        object.__setattr__(
            self,
            "poisson_ratio",
            in_open_interval("wall poisson_ratio", self.poisson_ratio, -1.0, 0.5),
        )

    @classmethod
    def of(cls, material: Material, t: float | None = None) -> Wall:
        """A wall made of ``material``; with ``t`` [K], its properties at that temperature."""
        if t is None:
            return cls(material.youngs_modulus, material.poisson_ratio, material.conductivity)
        return cls(
            float(material.youngs_modulus_at(t)),
            float(material.poisson_ratio_at(t)),
            float(material.conductivity_at(t)),
        )


RIGID_WALL = Wall(math.inf, 0.0, math.inf)


@dataclass(frozen=True, eq=False)
class Chain:
    """A chain of spheres, particle 1 touching the wall at x = 0.

    Stored as arrays so that chains of 10⁶ particles cost no Python loops.

    Attributes:
        radii_ref: reference radii R_ref,m [m] at T_ref, shape (N,), each > 0.
        material_index: index into ``materials`` for each particle, shape (N,).
        materials: the distinct materials of the chain.
    """

    radii_ref: FloatArray
    material_index: NDArray[np.intp]
    materials: tuple[Material, ...]

    def __post_init__(self) -> None:
        radii = np.array(self.radii_ref, dtype=float, ndmin=1)
        index = np.array(self.material_index, ndmin=1)
        if radii.ndim != 1:
            raise ParameterError(f"radii_ref must be one-dimensional, got shape {radii.shape}")
        if radii.size < 1:
            raise ParameterError("particles (N) must be an integer >= 1, got 0")
        if index.dtype.kind not in "iu":
            raise ParameterError(f"material_index must hold integers, got dtype {index.dtype}")
        index = index.astype(np.intp)
        if not np.all(np.isfinite(radii)) or not np.all(radii > 0.0):
            raise ParameterError("radius must be finite and > 0 m for every particle")
        if not self.materials or not all(isinstance(m, Material) for m in self.materials):
            raise ParameterError("materials must be a non-empty tuple of Material instances")
        if index.shape != radii.shape or index.min() < 0 or index.max() >= len(self.materials):
            raise ParameterError(
                f"material_index must have one entry per particle ({radii.size}) in "
                f"[0, {len(self.materials) - 1}]"
            )
        radii.flags.writeable = False
        index.flags.writeable = False
        object.__setattr__(self, "radii_ref", radii)
        object.__setattr__(self, "material_index", index)
        object.__setattr__(self, "materials", tuple(self.materials))

    @classmethod
    def uniform(cls, n: int, radius: float, material: Material) -> Chain:
        """N identical spheres of reference radius ``radius``."""
        n = integer_at_least("particles (N)", n, 1)
        radius = positive("radius", radius, "m")
        return cls(np.full(n, radius), np.zeros(n, dtype=np.intp), (material,))

    @classmethod
    def of(cls, radii: ArrayLike, materials: list[Material] | tuple[Material, ...]) -> Chain:
        """A heterogeneous chain: one radius and one material per particle."""
        distinct = tuple(dict.fromkeys(materials))
        index = np.array([distinct.index(m) for m in materials], dtype=np.intp)
        return cls(np.asarray(radii, dtype=float), index, distinct)

    @property
    def n(self) -> int:
        """Number of particles N."""
        return int(self.radii_ref.size)

    def prop(self, name: str) -> FloatArray:
        """Per-particle array of a ``Material`` attribute, e.g. ``prop("conductivity")``."""
        values = np.array([getattr(m, name) for m in self.materials], dtype=float)
        return values[self.material_index]

    @property
    def temperature_dependent(self) -> bool:
        """True if any particle's material tabulates a property against temperature."""
        return any(m.temperature_dependent for m in self.materials)

    def prop_at(self, name: str, t: FloatArray) -> FloatArray:
        """Per-particle ``name`` ∈ {conductivity, youngs_modulus, poisson_ratio,
        yield_strength} at temperatures ``t`` [K], shape (N,) (``Material.<name>_at``)."""
        out = np.empty(self.n)
        for i, m in enumerate(self.materials):
            mask = self.material_index == i
            out[mask] = getattr(m, f"{name}_at")(np.asarray(t, dtype=float)[mask])
        return out

    def thermal_strain(self, theta: FloatArray, t_origin: float, t_ref: float) -> FloatArray:
        """Per-particle ε_th(T) − ε_th(T_ref) at T = t_origin + θ (``Material.thermal_strain``)."""
        if len(self.materials) == 1:
            return self.materials[0].thermal_strain(theta, t_origin, t_ref)
        out = np.empty(self.n)
        for i, m in enumerate(self.materials):
            mask = self.material_index == i
            out[mask] = m.thermal_strain(np.asarray(theta)[mask], t_origin, t_ref)
        return out

    @property
    def initial_length(self) -> float:
        """L_i = 2 Σ R_ref,m [m]."""
        return 2.0 * np.sum(self.radii_ref)

    @property
    def initial_positions(self) -> FloatArray:
        """X_m: centres of touching, undeformed spheres at T_ref, X_1 = R_ref,1 [m]."""
        return np.cumsum(self.radii_ref) * 2.0 - self.radii_ref

    @property
    def cross_section(self) -> float:
        """Area of the square column a particle occupies, 4 max(R_ref)² [m²]."""
        return 4.0 * float(np.max(self.radii_ref)) ** 2


@dataclass(frozen=True)
class PMAResult:
    """Steady state of the chain. Positions are measured from the wall at x = 0."""

    force_N: float
    heat_W: float
    stress_Pa: float
    heat_flux_W_m2: float
    temperatures_K: FloatArray
    radii_m: FloatArray
    positions_m: FloatArray
    initial_positions_m: FloatArray
    displacements_m: FloatArray
    overlaps_m: FloatArray
    conductances_W_K: FloatArray
    gap_m: float
    iterations: int
    residuals: dict[str, float] = field(default_factory=dict)
    normal_law: str = "hertz"
    yield_overlaps_m: FloatArray | None = None

    @property
    def plastic_contacts(self) -> int:
        """Contacts loaded past their yield overlap δ_y (0 under ``hertz``)."""
        if self.yield_overlaps_m is None:
            return 0
        return int(np.count_nonzero(self.overlaps_m > self.yield_overlaps_m))


def resolve_walls(
    wall: str | Wall, chain: Chain, t_cold: float | None = None, t_hot: float | None = None
) -> tuple[Wall, Wall]:
    """(cold, hot) walls of ``chain`` under a wall model name or an explicit ``Wall``.

    A ``same`` wall takes the adjacent particle's material at the wall temperature
    ``t_cold`` / ``t_hot`` when given (temperature-dependent materials), else its scalars.
    """
    if isinstance(wall, Wall):
        return wall, wall
    if not isinstance(wall, str):
        raise ParameterError(f"wall must be one of {', '.join(WALL_MODELS)} or a Wall")
    choice("wall", wall, WALL_MODELS)
    if wall == "rigid":
        return RIGID_WALL, RIGID_WALL
    first, last = (
        chain.materials[chain.material_index[0]],
        chain.materials[chain.material_index[-1]],
    )
    return (
        Wall.of(first, t_cold if first.temperature_dependent else None),
        Wall.of(last, t_hot if last.temperature_dependent else None),
    )


@dataclass(frozen=True, eq=False)
class Contacts:
    """The N + 1 contacts of a chain between two walls.

    Contact c joins body c and body c + 1, body 0 being the wall at x = 0 and body N + 1
    the wall at x = L. Walls are flat (radius inf).

    Attributes:
        e_red: reduced moduli E^{mn} (Eq 5), shape (N + 1,).
        k_a, k_b: conductivities of the two bodies of each contact.
    """

    e_red: FloatArray
    k_a: FloatArray
    k_b: FloatArray

    @classmethod
    def of(
        cls,
        chain: Chain,
        wall_cold: Wall,
        wall_hot: Wall,
        temperatures: FloatArray | None = None,
        t_walls: tuple[float, float] | None = None,
        property_temperature: str = "particle",
    ) -> Contacts:
        """The contacts of ``chain`` between ``wall_cold`` (x = 0) and ``wall_hot``.

        Without ``temperatures`` the materials' scalar properties are used. With particle
        temperatures T_m [K] (and the wall temperatures ``t_walls`` = (T1, T2)) each
        particle's E, ν, k are evaluated at T_m (``property_temperature = "particle"``) or,
        for ``"contact"``, each body of contact c at that contact's temperature
        (T_c + T_{c+1})/2 (Eq 20), so a particle carries two property sets, one per contact.
        """
        if temperatures is None:
            e, nu = chain.prop("youngs_modulus"), chain.prop("poisson_ratio")
            k = chain.prop("conductivity")
            return cls._assemble(wall_cold, wall_hot, (e, nu, k), (e, nu, k))
        choice("property_temperature", property_temperature, PROPERTY_TEMPERATURES)
        t = np.asarray(temperatures, dtype=float)
        names = ("youngs_modulus", "poisson_ratio", "conductivity")
        if property_temperature == "particle":
            at = tuple(chain.prop_at(n, t) for n in names)
            return cls._assemble(wall_cold, wall_hot, at, at)
        if t_walls is None:
            raise ParameterError("t_walls is required for property_temperature='contact'")
        bodies = np.concatenate(([t_walls[0]], t, [t_walls[1]]))
        t_contact = 0.5 * (bodies[:-1] + bodies[1:])
        # particle m is body b of contact m − 1 (its cold side) and body a of contact m
        cold_side = tuple(chain.prop_at(n, t_contact[:-1]) for n in names)
        hot_side = tuple(chain.prop_at(n, t_contact[1:]) for n in names)
        return cls._assemble(wall_cold, wall_hot, cold_side, hot_side)

    @classmethod
    def _assemble(
        cls,
        wall_cold: Wall,
        wall_hot: Wall,
        cold_side: tuple[FloatArray, FloatArray, FloatArray],
        hot_side: tuple[FloatArray, FloatArray, FloatArray],
    ) -> Contacts:
        """Contacts from each particle's (E, ν, k) facing the cold and the hot neighbour."""
        (e_b, nu_b, k_b), (e_a, nu_a, k_a) = cold_side, hot_side
        e_red = reduced_modulus(
            np.concatenate(([wall_cold.youngs_modulus], e_a)),
            np.concatenate(([wall_cold.poisson_ratio], nu_a)),
            np.concatenate((e_b, [wall_hot.youngs_modulus])),
            np.concatenate((nu_b, [wall_hot.poisson_ratio])),
        )
        k_a = np.concatenate(([wall_cold.conductivity], k_a))
        k_b = np.concatenate((k_b, [wall_hot.conductivity]))
        return cls(e_red, k_a, k_b)

    @staticmethod
    def bodies(radii: FloatArray, wall_radius: float = math.inf) -> tuple[FloatArray, FloatArray]:
        """(R_a, R_b) of every contact for particle radii ``radii`` (walls: ``wall_radius``)."""
        wall = np.array([wall_radius])
        return np.concatenate((wall, radii)), np.concatenate((radii, wall))

    def equal_force(
        self, r_a: FloatArray, r_b: FloatArray, fill: float
    ) -> tuple[float, FloatArray]:
        """F and γ_c with one force through every contact and Σγ_c = ``fill`` = 2ΣR − L
        (``r_a``, ``r_b``: the radii the Hertz stiffness is evaluated with).

        γ_c = g_c F^{2/3}, g_c = [3/(4 E_c √R_c)]^{2/3} (Eq 3 inverted), so
        F = [fill/Σg_c]^{3/2} (Eqs 1 and 6).
        """
        g = (3.0 / (4.0 * self.e_red * np.sqrt(reduced_radius(r_a, r_b)))) ** (2.0 / 3.0)
        force = (fill / float(np.sum(g))) ** 1.5
        return force, g * force ** (2.0 / 3.0)

    def equal_force_plastic(
        self, r_a: FloatArray, r_b: FloatArray, fill: float, p_y: FloatArray
    ) -> tuple[float, FloatArray]:
        """``equal_force`` under ``thornton`` with limiting pressures p_y [Pa] per contact.

        While the Hertz solution leaves every contact at or below its yield force F_y it is
        the answer (bit for bit); otherwise F solves Σ_c γ_c(F) = fill, γ_c the inverse of
        the Thornton law (``thornton_overlap``), by Brent's method on [0, F_Hertz] (the
        plastic law is softer, so F ≤ F_Hertz) to the last bits of F.
        """
        force, gamma = self.equal_force(r_a, r_b, fill)
        r_red = reduced_radius(r_a, r_b)
        d_y = yield_overlap(self.e_red, r_red, p_y)
        if np.all(gamma <= d_y):
            return force, gamma

        def excess(f: float) -> float:
            return float(np.sum(thornton_overlap(f, self.e_red, r_red, p_y))) - fill

        if not excess(force) > 0.0:  # barely past yield: F_Hertz within round-off
            return force, thornton_overlap(force, self.e_red, r_red, p_y)
        force = brentq(excess, 0.0, force, xtol=1e-300, rtol=4.0 * np.finfo(float).eps)
        return force, thornton_overlap(force, self.e_red, r_red, p_y)

    def conductances(
        self, law: str, r_a: FloatArray, r_b: FloatArray, gamma: FloatArray
    ) -> FloatArray:
        """H_c of every contact under the conductance ``law`` (Eqs 7–9)."""
        return conductance(law, self.k_a, self.k_b, r_a, r_b, gamma)


def contact_yield_strength(
    chain: Chain, temperatures: ArrayLike, t_cold: float, t_hot: float
) -> FloatArray:
    """σ_y [Pa] of the N + 1 contacts at their temperatures T^{mn} = (T^m + T^n)/2 (Eq 20).

    The walls enter at T1 and T2; a contact between two materials takes the weaker, and a
    wall contact the particle's σ_y (for every wall model: the sphere is what yields against
    a rigid wall, and a ``same`` wall is of its material). inf: never yields.
    """
    t = np.asarray(temperatures, dtype=float)
    bodies = np.concatenate(([t_cold], t, [t_hot]))
    t_contact = 0.5 * (bodies[:-1] + bodies[1:])
    # particle m is the hot-side body of contact m − 1 and the cold-side body of contact m
    on_cold = chain.prop_at("yield_strength", t_contact[:-1])
    on_hot = chain.prop_at("yield_strength", t_contact[1:])
    return np.concatenate(([on_cold[0]], np.minimum(on_hot[:-1], on_cold[1:]), [on_hot[-1]]))


def validate_loads(
    chain: Chain, strain: float, t_cold: float, t_hot: float, t_ref: float | None
) -> tuple[float, float, float, float]:
    """Check ε ∈ (0, 1), T > 0 K and α(T − T_ref) > −1 at both wall temperatures.

    For a temperature-dependent material T1, T2 and T_ref must lie inside its tables'
    range (particle temperatures lie between the wall temperatures) and
    1 + ε_th(T) − ε_th(T_ref) > 0 at both walls.
    """
    strain = in_open_interval("strain", strain, 0.0, 1.0)
    t_cold = temperature("t_cold", t_cold)
    t_hot = temperature("t_hot", t_hot)
    t_ref = t_cold if t_ref is None else temperature("t_ref", t_ref)
    for m in chain.materials:
        if m.temperature_dependent:
            for name, t in (("t_cold", t_cold), ("t_hot", t_hot), ("t_ref", t_ref)):
                m.check_temperatures(t, name)
        for name, t in (("t_cold", t_cold), ("t_hot", t_hot)):
            if m.thermal_strain_table is None:
                expansion_factor(m.expansion, t, t_ref, name=f"{name} for material {m.name}")
            elif not float(m.thermal_strain(0.0, t, t_ref)) > -1.0:
                raise ParameterError(
                    f"{name} for material {m.name}: thermal strain must be > -1 (radius "
                    "stays positive)"
                )
    return strain, t_cold, t_hot, t_ref


def solve_pma(
    chain: Chain,
    strain: float,
    t_cold: float,
    t_hot: float,
    *,
    t_ref: float | None = None,
    wall: str | Wall = "same",
    conductance_law: str = "batchelor-obrien",
    rtol: float = 1e-10,
    max_iter: int = 200,
    property_temperature: str = "particle",
    radius_law: str = "linear",
    stiffness: str = "current",
    wall_radius: float = math.inf,
    frozen_radii: ArrayLike | None = None,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
) -> PMAResult:
    """Steady state of a compressed, heated chain (Eqs 1–10).

    Args:
        chain: the particles.
        strain: ε ∈ (0, 1); the gap is L = L_i (1 − ε).
        t_cold: T1 [K], temperature of the wall at x = 0.
        t_hot: T2 [K], temperature of the wall at x = L (may be below T1).
        t_ref: T_ref [K] at which radii equal R_ref; defaults to T1.
        wall: ``same``, ``rigid`` or an explicit ``Wall`` (both walls).
        conductance_law: a name from ``analysis.contact.CONDUCTANCE_LAWS``.
        rtol: required relative residual of force and heat balance.
        max_iter: iteration limit.
        property_temperature: for temperature-dependent materials, ``particle`` (each
            particle's E, ν, k at its own temperature) or ``contact`` (both bodies of a
            contact at (T^m + T^n)/2, Eq 20); no effect on constant-property materials.
        radius_law: ``linear`` (the paper's) or ``exponential`` R_ref exp(α(T − T_ref))
            (constant α only), the law an incremental expansion integrates to.
        stiffness: ``current`` (Eq 3) or ``frozen``: the Hertz stiffness of the radii the
            contacts formed with, F = 4/3 E* √(R*_0) γ^{3/2}.
        frozen_radii: with ``stiffness="frozen"``, the particle radii R_0 [m] the contacts
            formed with, shape (N,) (default R_ref); the walls keep ``wall_radius``.
        wall_radius: radius of the walls [m] (inf: flat, the paper's); a finite radius
            makes them spheres tangent to the wall planes, on the chain's axis.
        normal_law: ``hertz`` (Eq 3, default) or ``thornton``, the elastic–perfectly-plastic
            loading curve (``analysis.contact.thornton_force``; monotonic loading only) with
            the limiting pressure p_y = ``yield_pressure_factor`` × σ_y at each contact's
            temperature (``contact_yield_strength``), re-evaluated every iteration.
        yield_pressure_factor: p_y/σ_y of ``thornton`` (default 1.6, the onset of yield).

    Returns:
        The converged ``PMAResult``; Q > 0 when heat flows from the wall at x = L to x = 0.

    Raises:
        ParameterError: invalid input, before any work.
        ContactLostError: thermal contraction opens the gap (no compressive state).
        PMAConvergenceError: residuals above ``rtol`` after ``max_iter`` iterations.
    """
    strain, t_cold, t_hot, t_ref = validate_loads(chain, strain, t_cold, t_hot, t_ref)
    choice("conductance", conductance_law, CONDUCTANCE_LAWS)
    rtol = positive("rtol", rtol)
    max_iter = integer_at_least("max_iter", max_iter, 1)
    choice("property_temperature", property_temperature, PROPERTY_TEMPERATURES)
    choice("radius_law", radius_law, RADIUS_LAWS)
    choice("stiffness", stiffness, STIFFNESS_MODELS)
    choice("normal_law", normal_law, NORMAL_LAWS)
    yield_pressure_factor = positive("yield_pressure_factor", yield_pressure_factor)
    if not (isinstance(wall_radius, int | float) and wall_radius > 0.0):
        raise ParameterError(f"wall_radius must be > 0 m (inf: flat walls), got {wall_radius!r}")
    if radius_law == "exponential" and any(m.thermal_strain_table for m in chain.materials):
        raise ParameterError("radius_law 'exponential' needs a constant expansion coefficient")
    walls = resolve_walls(wall, chain, t_cold, t_hot)
    dependent = chain.temperature_dependent
    fixed = None if dependent else Contacts.of(chain, *walls)
    r_ref = np.asarray(chain.radii_ref, dtype=float)
    gap = chain.initial_length * (1.0 - strain)
    x0 = chain.initial_positions
    dt_walls = t_hot - t_cold

    alpha = chain.prop("expansion")
    if frozen_radii is not None and stiffness != "frozen":
        raise ParameterError("frozen_radii needs stiffness 'frozen'")
    r_formed = r_ref if frozen_radii is None else np.asarray(frozen_radii, dtype=float)
    if r_formed.shape != r_ref.shape or not np.all(r_formed > 0.0):
        raise ParameterError(f"frozen_radii must be {chain.n} radii > 0 m, one per particle")
    frozen = Contacts.bodies(r_formed, wall_radius) if stiffness == "frozen" else None

    # temperatures are carried as offsets θ = T − T1 so that small drops keep their digits
    def growth(theta: FloatArray) -> FloatArray:
        """R/R_ref − 1 under the radius law."""
        if radius_law == "exponential":
            return np.expm1(alpha * (theta + (t_cold - t_ref)))
        return chain.thermal_strain(theta, t_cold, t_ref)

    def radii(theta: FloatArray) -> FloatArray:
        return r_ref * (1.0 + growth(theta))

    def closure(theta: FloatArray) -> float:
        # 2ΣR − L = 2Σ R_ref [ε + R/R_ref − 1], evaluated without cancellation
        return 2.0 * float(np.sum(r_ref * (strain + growth(theta))))

    def contacts_at(theta: FloatArray) -> Contacts:
        """The contacts with properties at the temperatures T1 + θ (fixed if constant)."""
        if fixed is not None:
            return fixed
        return Contacts.of(chain, *walls, t_cold + theta, (t_cold, t_hot), property_temperature)

    def limiting_pressure(theta: FloatArray) -> FloatArray | None:
        """p_y of every contact at the temperatures T1 + θ (None under ``hertz``)."""
        if normal_law == "hertz":
            return None
        sigma = contact_yield_strength(chain, t_cold + theta, t_cold, t_hot)
        return yield_pressure_factor * sigma

    def state(theta: FloatArray) -> tuple[float, float, FloatArray, FloatArray]:
        """F, Q, overlaps γ_c and temperature drops δ_c implied by the radii at θ."""
        contacts = contacts_at(theta)
        r_a, r_b = Contacts.bodies(radii(theta), wall_radius)
        fill = closure(theta)
        if not fill > 0.0:
            raise ContactLostError(
                f"the particles no longer fill the gap (2ΣR − L = {fill:.3e} m): their radii "
                "fall below R_ref (1 − ε); raise the strain or lower T_ref"
            )
        p_y = limiting_pressure(theta)
        if p_y is None:
            force, gamma = contacts.equal_force(*(frozen or (r_a, r_b)), fill)
        else:
            force, gamma = contacts.equal_force_plastic(*(frozen or (r_a, r_b)), fill, p_y)
        _check_overlaps(gamma, r_a, r_b)
        resist = 1.0 / contacts.conductances(conductance_law, r_a, r_b, gamma)
        total = float(np.sum(resist))
        if total == 0.0:
            raise ParameterError(
                "every contact is perfectly conducting (infinite conductance): the heat flow is "
                "undefined; give the walls a finite conductivity or use another conductance law"
            )
        return force, dt_walls / total, gamma, dt_walls * (resist / total)

    theta = dt_walls * x0 / chain.initial_length
    force, heat, gamma, drops = state(theta)
    best, stalled, iteration = math.inf, 0, 0
    while True:
        iteration += 1
        theta = np.cumsum(drops)[:-1]
        residuals, h = _residuals(
            contacts_at(theta),
            radii(theta),
            closure(theta),
            force,
            heat,
            gamma,
            drops,
            conductance_law,
            wall_radius,
            frozen,
            normal_law,
            limiting_pressure(theta),
        )
        worst = max(residuals.values())
        # stop when converged, at the iteration limit, or when round-off stalls progress
        stalled = stalled + 1 if worst >= best else 0
        best = min(best, worst)
        if worst <= rtol or iteration >= max_iter or stalled >= 3:
            break
        force, heat, gamma, drops = state(theta)
    if worst > rtol:
        raise PMAConvergenceError(
            f"PMA did not converge to rtol={rtol:g} in {iteration} iterations: "
            f"force residual {residuals['force']:.2e}, heat residual {residuals['heat']:.2e}, "
            f"closure residual {residuals['closure']:.2e}"
        )

    r = radii(theta)
    # centre-to-centre (and wall-to-centre) distances; positions are their running sum
    spacing = np.concatenate(([r[0]], r[:-1] + r[1:], [r[-1]])) - gamma
    x = np.cumsum(spacing[:-1])
    t = t_cold + theta
    area = chain.cross_section
    p_y = limiting_pressure(theta)
    yield_overlaps = None
    if p_y is not None:
        r_a, r_b = frozen or Contacts.bodies(r, wall_radius)
        yield_overlaps = yield_overlap(contacts_at(theta).e_red, reduced_radius(r_a, r_b), p_y)
    return PMAResult(
        force_N=float(force),
        heat_W=float(heat),
        stress_Pa=float(force / area),
        heat_flux_W_m2=float(heat / area),
        temperatures_K=t,
        radii_m=r,
        positions_m=x,
        initial_positions_m=x0,
        displacements_m=x - x0,
        overlaps_m=gamma,
        conductances_W_K=h,
        gap_m=gap,
        iterations=iteration,
        residuals=residuals,
        normal_law=normal_law,
        yield_overlaps_m=yield_overlaps,
    )


def _check_overlaps(gamma: FloatArray, r_a: FloatArray, r_b: FloatArray) -> None:
    """Hertz (Eqs 3–6) is a small-strain law: an overlap may not reach a sphere's centre."""
    limit = np.minimum(r_a, r_b)
    bad = np.flatnonzero(gamma >= limit)
    if bad.size:
        c = int(bad[0])
        raise OverlapTooLargeError(
            f"contact {c} overlaps by {gamma[c] / limit[c]:.3g} of the radius: the strain is "
            "too large for Hertzian contact (Eq 10 assumes γ ≪ R); reduce the strain"
        )


def _residuals(
    contacts: Contacts,
    r: FloatArray,
    fill: float,
    force: float,
    heat: float,
    gamma: FloatArray,
    drops: FloatArray,
    law: str,
    wall_radius: float = math.inf,
    stiffness_radii: tuple[FloatArray, FloatArray] | None = None,
    normal_law: str = "hertz",
    p_y: FloatArray | None = None,
) -> tuple[dict[str, float], FloatArray]:
    """Relative residuals of Eqs 1, 2 and 6 at radii r, overlaps γ_c and temperature drops δ_c.

    force: max_c |F(γ_c, R_c) − F|/F (Eq 3, or the ``normal_law`` with limiting pressures
    p_y, per contact; Eq 1 balance); heat:
    max_c |H_c δ_c − Q|/|Q| (Eq 7 per contact, Eq 2 balance; a perfectly conducting contact
    must have δ_c = 0); closure: |Σγ_c − (2ΣR − L)|/(2ΣR − L) (Eq 6 summed). Also returns
    the conductances H_c at that state.
    """
    r_a, r_b = Contacts.bodies(r, wall_radius)
    r_red = reduced_radius(*(stiffness_radii or (r_a, r_b)))
    f = normal_force(normal_law, contacts.e_red, r_red, gamma, p_y)
    h = contacts.conductances(law, r_a, r_b, gamma)
    ideal = ~np.isfinite(h)
    q = np.where(ideal, heat, np.where(ideal, 0.0, h) * drops)
    heat_scale = abs(heat) if heat != 0.0 else 1.0
    ideal_jump = float(np.max(np.abs(drops[ideal]))) if np.any(ideal) else 0.0
    residuals = {
        "force": float(np.max(np.abs(f - force)) / force),
        "heat": max(float(np.max(np.abs(q - heat))) / heat_scale, ideal_jump),
        "closure": float(abs(np.sum(gamma) - fill) / fill),
    }
    return residuals, h
