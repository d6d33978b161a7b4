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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.contact import (
    CONDUCTANCE_LAWS,
    conductance,
    hertz_force,
    reduced_modulus,
    reduced_radius,
)
from analysis.materials import Material
from analysis.validation import (
    ParameterError,
    choice,
    expansion_factor,
    in_open_interval,
    integer_at_least,
    positive,
    temperature,
)

FloatArray = NDArray[np.float64]

#: Named wall models: ``same`` is a flat wall of the adjacent particle's material (what
#: LAMMPS ``fix wall/gran`` does); ``rigid`` is infinitely stiff and perfectly conducting.
WALL_MODELS: tuple[str, ...] = ("same", "rigid")


class PMAConvergenceError(RuntimeError):
    """The PMA iteration did not reach the requested residual."""


class ContactLostError(RuntimeError):
    """The particles do not fill the gap: no compressive steady state exists."""


@dataclass(frozen=True)
class Wall:
    """Explicit flat-wall properties; ``inf`` modulus is rigid, ``inf`` conductivity is ideal."""

    youngs_modulus: float
    poisson_ratio: float
    conductivity: float

    def __post_init__(self) -> None:
        for name in ("youngs_modulus", "conductivity"):
            value = float(getattr(self, name))
            if math.isnan(value) or value <= 0.0:
                raise ParameterError(f"wall {name} must be > 0 (inf allowed), got {value!r}")
            object.__setattr__(self, name, value)
        object.__setattr__(
            self,
            "poisson_ratio",
            in_open_interval("wall poisson_ratio", self.poisson_ratio, -1.0, 0.5),
        )

    @classmethod
    def of(cls, material: Material) -> Wall:
        """A wall made of ``material``."""
        return cls(material.youngs_modulus, material.poisson_ratio, material.conductivity)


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
        index = np.array(self.material_index, dtype=np.intp, ndmin=1)
        if radii.ndim != 1 or radii.size < 1:
            raise ParameterError(f"particles (N) must be an integer >= 1, got {radii.size}")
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


def _walls(wall: str | Wall, chain: Chain) -> tuple[Wall, Wall]:
    if isinstance(wall, Wall):
        return wall, wall
    if not isinstance(wall, str):
        raise ParameterError(f"wall must be one of {', '.join(WALL_MODELS)} or a Wall")
    choice("wall", wall, WALL_MODELS)
    if wall == "rigid":
        return RIGID_WALL, RIGID_WALL
    return Wall.of(chain.materials[0]), Wall.of(chain.materials[-1])


def validate_loads(
    chain: Chain, strain: float, t_cold: float, t_hot: float, t_ref: float | None
) -> tuple[float, float, float, float]:
    """Check ε ∈ (0, 1), T > 0 K and α(T − T_ref) > −1 at both wall temperatures."""
    strain = in_open_interval("strain", strain, 0.0, 1.0)
    t_cold = temperature("t_cold", t_cold)
    t_hot = temperature("t_hot", t_hot)
    t_ref = t_cold if t_ref is None else temperature("t_ref", t_ref)
    for m in chain.materials:
        for name, t in (("t_cold", t_cold), ("t_hot", t_hot)):
            expansion_factor(m.expansion, t, t_ref, name=f"{name} for material {m.name}")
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
    wall_cold, wall_hot = _walls(wall, chain)

    r_ref = np.asarray(chain.radii_ref, dtype=float)
    e, nu = chain.prop("youngs_modulus"), chain.prop("poisson_ratio")
    k, alpha = chain.prop("conductivity"), chain.prop("expansion")
    # contact c joins body c (wall for c = 0) and body c + 1 (wall for c = N)
    e_a = np.concatenate(([wall_cold.youngs_modulus], e))
    nu_a = np.concatenate(([wall_cold.poisson_ratio], nu))
    e_b = np.concatenate((e, [wall_hot.youngs_modulus]))
    nu_b = np.concatenate((nu, [wall_hot.poisson_ratio]))
    e_red = reduced_modulus(e_a, nu_a, e_b, nu_b)
    k_a = np.concatenate(([wall_cold.conductivity], k))
    k_b = np.concatenate((k, [wall_hot.conductivity]))
    inf = np.array([np.inf])
    gap = chain.initial_length * (1.0 - strain)
    x0 = chain.initial_positions
    dt_walls = t_hot - t_cold

    def radii(t: FloatArray) -> FloatArray:
        return r_ref * (1.0 + alpha * (t - t_ref))

    def state(t: FloatArray) -> tuple[float, float, FloatArray, FloatArray, FloatArray]:
        r = radii(t)
        r_a, r_b = np.concatenate((inf, r)), np.concatenate((r, inf))
        r_red = reduced_radius(r_a, r_b)
        g = (3.0 / (4.0 * e_red * np.sqrt(r_red))) ** (2.0 / 3.0)
        closure = 2.0 * np.sum(r) - gap
        if not closure > 0.0:
            raise ContactLostError(
                f"the particles no longer fill the gap (2ΣR − L = {closure:.3e} m): "
                "thermal contraction below T_ref opens the chain; raise the strain or T_ref"
            )
        force = (closure / np.sum(g)) ** 1.5
        gamma = g * force ** (2.0 / 3.0)
        h = conductance(conductance_law, k_a, k_b, r_a, r_b, gamma)
        # running sum of the series resistances; its own last element is the total, so the
        # round-off of the sum cannot pile up on the last contact
        resist = np.cumsum(1.0 / h)
        heat = dt_walls / resist[-1]
        t_new = t_cold + dt_walls * (resist[:-1] / resist[-1])
        return force, heat, gamma, h, t_new

    t = t_cold + dt_walls * x0 / chain.initial_length
    previous = math.inf
    for iteration in range(1, max_iter + 1):
        force, heat, gamma, h, t_new = state(t)
        change = float(np.max(np.abs(t_new - t)))
        t = t_new
        # stop well below the smallest temperature step across a contact, or once the
        # iteration stagnates at the round-off level of the stored temperatures
        target = 1e-3 * rtol * float(np.min(np.abs(heat / h))) if heat != 0.0 else 0.0
        if change <= target or change == 0.0 or (iteration > 2 and change >= previous):
            break
        previous = change
    force, heat, gamma, h, _ = state(t)

    r = radii(t)
    # centre-to-centre (and wall-to-centre) distances; positions are their running sum
    spacing = np.concatenate(([r[0]], r[:-1] + r[1:], [r[-1]])) - gamma
    x = np.cumsum(spacing[:-1])
    residuals = _residuals(t, r, spacing, gap, t_cold, t_hot, e_red, k_a, k_b, conductance_law)
    # temperatures are stored to one ulp, which bounds how well Eq 2 can be checked
    finite_h = h[np.isfinite(h)]
    smallest_step = float(np.min(np.abs(heat / finite_h))) if heat != 0.0 else math.inf
    floor = 16.0 * np.finfo(float).eps * max(t_cold, t_hot) / smallest_step
    residuals["heat_floor"] = floor
    if residuals["force"] > rtol or residuals["closure"] > rtol or residuals["heat"] > rtol + floor:
        raise PMAConvergenceError(
            f"PMA did not converge to rtol={rtol:g} in {iteration} iterations: "
            f"force residual {residuals['force']:.2e}, heat residual {residuals['heat']:.2e}, "
            f"closure residual {residuals['closure']:.2e}"
        )
    area = chain.cross_section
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
    )


def _residuals(
    t: FloatArray,
    r: FloatArray,
    spacing: FloatArray,
    gap: float,
    t_cold: float,
    t_hot: float,
    e_red: FloatArray,
    k_a: FloatArray,
    k_b: FloatArray,
    law: str,
) -> dict[str, float]:
    """Relative residuals of Eqs 1, 2 and 6 recomputed from the final T, R and spacings alone."""
    inf = np.array([np.inf])
    r_a, r_b = np.concatenate((inf, r)), np.concatenate((r, inf))
    r_red = reduced_radius(r_a, r_b)
    gamma = np.concatenate(([r[0]], r[:-1] + r[1:], [r[-1]])) - spacing
    f = hertz_force(e_red, r_red, gamma)
    nodes = np.concatenate(([t_cold], t, [t_hot]))
    h = conductance(law, k_a, k_b, r_a, r_b, gamma)
    # a perfectly conducting contact (H = inf) carries whatever its neighbour carries and
    # must have no temperature jump; the others must carry the same Q
    jump = np.diff(nodes)
    ideal = ~np.isfinite(h)
    q = np.where(ideal, np.nan, np.where(ideal, 0.0, h) * jump)
    q = np.where(ideal, np.nanmean(q) if np.any(~ideal) else 0.0, q)
    f_scale = float(np.max(np.abs(f)))
    q_scale = max(float(np.max(np.abs(q))), np.finfo(float).tiny)
    ideal_jump = float(np.max(np.abs(jump[ideal]))) if np.any(ideal) else 0.0
    return {
        "force": float(np.max(np.abs(np.diff(f))) / f_scale),
        "heat": max(float(np.max(np.abs(np.diff(q))) / q_scale), ideal_jump),
        "closure": abs(np.sum(spacing) - gap) / np.sum(gamma),
    }
