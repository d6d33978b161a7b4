"""Hertzian contact mechanics and contact heat conduction (paper Eqs 3–9).

All functions are pure and vectorised (numpy broadcasting). A flat wall is a sphere of
infinite radius (``r_n = inf``); a rigid body has an infinite Young's modulus and a
perfectly conducting one an infinite conductivity.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.validation import ParameterError, choice

FloatArray = NDArray[np.float64]


def reduced_radius(r_m: ArrayLike, r_n: ArrayLike) -> FloatArray:
    """R^{mn} = [1/R^m + 1/R^n]^{-1} (Eq 4); R^n = inf gives R^m (a flat wall)."""
    return 1.0 / (1.0 / np.asarray(r_m, dtype=float) + 1.0 / np.asarray(r_n, dtype=float))


def reduced_modulus(e_m: ArrayLike, nu_m: ArrayLike, e_n: ArrayLike, nu_n: ArrayLike) -> FloatArray:
    """E^{mn} = [(1 − ν_m²)/E_m + (1 − ν_n²)/E_n]^{-1} (Eq 5); E_n = inf is a rigid body."""
    e_m, nu_m, e_n, nu_n = (np.asarray(v, dtype=float) for v in (e_m, nu_m, e_n, nu_n))
    return 1.0 / ((1.0 - nu_m**2) / e_m + (1.0 - nu_n**2) / e_n)


def hertz_force(e_red: ArrayLike, r_red: ArrayLike, overlap: ArrayLike) -> FloatArray:
    """F^{mn} = (4/3) E^{mn} (R^{mn})^{1/2} (γ^{mn})^{3/2} (Eq 3), zero for γ ≤ 0."""
    gamma = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    return 4.0 / 3.0 * np.asarray(e_red, dtype=float) * np.sqrt(r_red) * gamma**1.5


def hertz_overlap(force: ArrayLike, e_red: ArrayLike, r_red: ArrayLike) -> FloatArray:
    """Inverse of Eq 3: γ = [3F/(4 E^{mn} (R^{mn})^{1/2})]^{2/3}, zero for F ≤ 0."""
    f = np.maximum(np.asarray(force, dtype=float), 0.0)
    return (3.0 * f / (4.0 * np.asarray(e_red, dtype=float) * np.sqrt(r_red))) ** (2.0 / 3.0)


#: Normal force laws: ``hertz`` (Eq 3, the paper's, default) and ``thornton``, the
#: elastic–perfectly-plastic loading curve of Thornton (1997) (``thornton_force``).
NORMAL_LAWS: tuple[str, ...] = ("hertz", "thornton")
#: p_y/σ_y: the Hertz peak pressure at first yield, 1.60 σ_y for ν = 0.3, von Mises (Johnson,
#: *Contact Mechanics*, 1985, Sec 6.2); the default limiting pressure of ``thornton``.
YIELD_ONSET_FACTOR = 1.6


def yield_overlap(e_red: ArrayLike, r_red: ArrayLike, p_y: ArrayLike) -> FloatArray:
    """δ_y = (π p_y/(2 E^{mn}))² R^{mn}: the overlap at which the Hertz peak pressure
    p0 = 2 E^{mn} a/(π R^{mn}), a = √(R^{mn} δ), reaches p_y (Thornton 1997); inf for p_y = inf."""
    ratio = np.pi * np.asarray(p_y, dtype=float) / (2.0 * np.asarray(e_red, dtype=float))
    return ratio**2 * np.asarray(r_red, dtype=float)


def thornton_force(
    e_red: ArrayLike, r_red: ArrayLike, overlap: ArrayLike, p_y: ArrayLike
) -> FloatArray:
    """Elastic–perfectly-plastic normal force on monotonic loading (Thornton 1997).

    F = (4/3) E^{mn} (R^{mn})^{1/2} γ^{3/2} (Eq 3) for γ ≤ δ_y (``yield_overlap``); beyond,
    F = F_y + π p_y R^{mn} (γ − δ_y), F_y = (4/3) E^{mn} (R^{mn})^{1/2} δ_y^{3/2}. The plastic
    slope π p_y R^{mn} equals the Hertz slope 2 E^{mn} (R^{mn} δ_y)^{1/2} at δ_y, so F and
    dF/dγ are continuous (d²F/dγ² jumps from E^{mn}(R^{mn}/δ_y)^{1/2} to 0). Evaluated as
    F = F_H(γ_e) + k_H(γ_e)(γ − γ_e), γ_e = min(γ, δ_y), so p_y = inf is Hertz exactly.
    Zero for γ ≤ 0. Unloading (elastic, with a larger radius of curvature) is not modelled.
    """
    e = np.asarray(e_red, dtype=float)
    r = np.asarray(r_red, dtype=float)
    gamma = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    elastic = np.minimum(gamma, yield_overlap(e, r, p_y))
    return 4.0 / 3.0 * e * np.sqrt(r) * elastic**1.5 + 2.0 * e * np.sqrt(r * elastic) * (
        gamma - elastic
    )


def thornton_overlap(
    force: ArrayLike, e_red: ArrayLike, r_red: ArrayLike, p_y: ArrayLike
) -> FloatArray:
    """Inverse of ``thornton_force``: γ = [3F/(4 E^{mn} (R^{mn})^{1/2})]^{2/3} for F ≤ F_y,
    else δ_y + (F − F_y)/(π p_y R^{mn}); zero for F ≤ 0."""
    e = np.asarray(e_red, dtype=float)
    r = np.asarray(r_red, dtype=float)
    f = np.maximum(np.asarray(force, dtype=float), 0.0)
    d_y = yield_overlap(e, r, p_y)
    f_y = 4.0 / 3.0 * e * np.sqrt(r) * d_y**1.5
    elastic = np.minimum(f, f_y)
    gamma_e = (3.0 * elastic / (4.0 * e * np.sqrt(r))) ** (2.0 / 3.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        plastic = np.where(f > elastic, (f - elastic) / (2.0 * e * np.sqrt(r * d_y)), 0.0)
    return gamma_e + plastic


def thornton_stiffness(
    e_red: ArrayLike, r_red: ArrayLike, overlap: ArrayLike, p_y: ArrayLike
) -> FloatArray:
    """dF/dγ of ``thornton_force``: 2 E^{mn} (R^{mn} γ)^{1/2} up to δ_y, then π p_y R^{mn}
    (= its value at δ_y); zero for γ ≤ 0."""
    e = np.asarray(e_red, dtype=float)
    r = np.asarray(r_red, dtype=float)
    gamma = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    return 2.0 * e * np.sqrt(r * np.minimum(gamma, yield_overlap(e, r, p_y)))


def thornton_energy(
    e_red: ArrayLike, r_red: ArrayLike, overlap: ArrayLike, p_y: ArrayLike
) -> FloatArray:
    """U = ∫₀^γ F: (8/15) E^{mn} (R^{mn})^{1/2} γ^{5/2} up to δ_y, then
    U_y + F_y (γ − δ_y) + ½ π p_y R^{mn} (γ − δ_y)² (the work of monotonic loading)."""
    e = np.asarray(e_red, dtype=float)
    r = np.asarray(r_red, dtype=float)
    gamma = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    elastic = np.minimum(gamma, yield_overlap(e, r, p_y))
    excess = gamma - elastic
    return (
        8.0 / 15.0 * e * np.sqrt(r) * elastic**2.5
        + 4.0 / 3.0 * e * np.sqrt(r) * elastic**1.5 * excess
        + e * np.sqrt(r * elastic) * excess**2
    )


def normal_force(
    law: str, e_red: ArrayLike, r_red: ArrayLike, overlap: ArrayLike, p_y: ArrayLike
) -> FloatArray:
    """F under a named normal force law (``NORMAL_LAWS``): ``hertz`` (Eq 3, ``p_y`` unused)
    or ``thornton`` (limiting pressure ``p_y`` [Pa] per contact)."""
    if choice("normal_law", law, NORMAL_LAWS) == "hertz":
        return hertz_force(e_red, r_red, overlap)
    return thornton_force(e_red, r_red, overlap, p_y)


def contact_radius(overlap: ArrayLike, r_red: ArrayLike) -> FloatArray:
    """Hertz contact radius a^{mn} = (γ^{mn} R^{mn})^{1/2} (Eq 9), zero for γ ≤ 0."""
    return np.sqrt(np.maximum(np.asarray(overlap, dtype=float), 0.0) * np.asarray(r_red))


def harmonic_conductivity(k_m: ArrayLike, k_n: ArrayLike) -> FloatArray:
    """k^{mn} = 2 k_m k_n/(k_m + k_n) = 2[1/k_m + 1/k_n]^{-1}; k_n = inf gives 2 k_m."""
    return 2.0 / (1.0 / np.asarray(k_m, dtype=float) + 1.0 / np.asarray(k_n, dtype=float))


def _batchelor_obrien(k_m, k_n, r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """H = 2 a k^{mn}, a from Eq 9, k^{mn} the harmonic mean (Eq 7)."""
    a = contact_radius(overlap, reduced_radius(r_m, r_n))
    return 2.0 * a * harmonic_conductivity(k_m, k_n)


def _eq8_printed(k_m, k_n, r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """H = 2 a k^{mn} with Eq 8 exactly as printed: k^{mn} = ½[1/k_m + 1/k_n]^{-1}."""
    a = contact_radius(overlap, reduced_radius(r_m, r_n))
    return 2.0 * a * 0.25 * harmonic_conductivity(k_m, k_n)


def _arithmetic(k_m, k_n, r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """H = 2 a k^{mn} with the arithmetic mean the text names: k^{mn} = (k_m + k_n)/2."""
    a = contact_radius(overlap, reduced_radius(r_m, r_n))
    return a * (np.asarray(k_m, dtype=float) + np.asarray(k_n, dtype=float))


def _lens_area(r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """Area A = π a_g² of the circle in which two undeformed spheres (or a sphere and a flat
    wall, radius inf) intersect, as LIGGGHTS evaluates it (see ``_liggghts``)."""
    r_m, r_n = np.asarray(r_m, dtype=float), np.asarray(r_n, dtype=float)
    # A is symmetric in the two bodies: let R_m be the smaller, so a wall is always s = 0
    small, s = np.minimum(r_m, r_n), 1.0 / np.maximum(r_m, r_n)
    gamma = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    lens = (2.0 - gamma * s) * (2.0 * small * s + 2.0 - gamma * s)
    lens = lens / (4.0 * (small * s + 1.0 - gamma * s) ** 2)
    area = np.pi * np.maximum(gamma * (2.0 * small - gamma) * lens, 0.0)
    # the engine's branch for a centre inside the other sphere (r < max R): A = π min(R)²
    inside = (s > 0.0) & (gamma > small)
    return np.where(inside, np.pi * small**2, area)


def _liggghts(k_m, k_n, r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """What LIGGGHTS 3.8 ``fix heat/gran/conduction`` (``contact_area overlap``) computes.

    H = 4 k_m k_n/(k_m + k_n) · √A (src/fix_heat_gran_conduction.cpp, post_force_eval;
    src/fix_wall_gran.cpp, addHeatFlux), i.e. 2 k^{mn} √A with the harmonic k^{mn} above,
    where A = π a_g² is the area of the circle in which the two undeformed spheres
    intersect (not the Hertz area π γ R^{mn}). With r = R_m + R_n − γ the engine evaluates
    A = −π/4 (r − R_m − R_n)(r + R_m − R_n)(r − R_m + R_n)(r + R_m + R_n)/r², which in
    terms of γ and s = 1/R_n is

        A = π γ (2R_m − γ) (2 − γ s)(2 R_m s + 2 − γ s) / [4 (R_m s + 1 − γ s)²],

    (R_m the smaller radius), and a flat wall (s = 0) gives the engine's wall formula A = π (R_m² − (R_m − γ)²)
    = π γ (2R_m − γ). Between spheres, a centre inside the other sphere (γ > min R)
    gets A = π min(R)². The wall conducts with the conductivity of its atom type. For small
    γ, A ≈ 2π γ R^{mn}, so H ≈ √(2π) × the batchelor-obrien value.
    """
    return 2.0 * harmonic_conductivity(k_m, k_n) * np.sqrt(_lens_area(r_m, r_n, overlap))


def _yade(k_m, k_n, r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """What YADE 2023.02a ``ThermalEngine`` computes by default between two spheres.

    H = 2 (k_m + k_n) R_m R_n / d with d = R_m + R_n − γ the distance of the centres
    (pkg/pfv/Thermal.cpp, computeSolidSolidFluxes): the particle radii, not the contact
    radius, so H does not vanish as γ → 0 (for equal spheres and small γ, H ≈ 2 k R, against
    2 k a of Eq 7). A flat wall (R_n = inf) is the limit H = 2 (k_m + k_n) R_m; YADE itself
    conducts only between spheres, so its walls are large spheres.
    """
    r_m, r_n = np.asarray(r_m, dtype=float), np.asarray(r_n, dtype=float)
    small, big = np.minimum(r_m, r_n), np.maximum(r_m, r_n)
    gamma = np.asarray(overlap, dtype=float)
    k_sum = np.asarray(k_m, dtype=float) + np.asarray(k_n, dtype=float)
    return np.where(gamma > 0.0, 2.0 * k_sum * small / (1.0 + (small - gamma) / big), 0.0)


def _yade_kern(k_m, k_n, r_m, r_n, overlap) -> FloatArray:  # noqa: ANN001
    """YADE 2023.02a ``ThermalEngine`` with ``useKernMethod``: H = 2 (k_m + k_n) r_c²/d.

    r_c is the radius of the circle in which the undeformed spheres intersect (Kern and
    Bland, as in ``_lens_area``: r_c² = A/π) and d = R_m + R_n − γ the distance of the
    centres, so H is an area over a length that grows with the sphere sizes: a wall sphere
    of radius R_w conducts ∝ 1/R_w. YADE has no flat wall that conducts; for one
    (R_n = inf) d is taken as the centre's distance to the plane, R_m − γ, so the law stays
    usable by the flat-wall solvers (not what YADE computes).
    """
    r_m, r_n = np.asarray(r_m, dtype=float), np.asarray(r_n, dtype=float)
    small, big = np.minimum(r_m, r_n), np.maximum(r_m, r_n)
    gamma = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    k_sum = np.asarray(k_m, dtype=float) + np.asarray(k_n, dtype=float)
    distance = np.where(np.isinf(big), small - gamma, small + big - gamma)
    return 2.0 * k_sum * (_lens_area(r_m, r_n, gamma) / np.pi) / distance


ConductanceLaw = Callable[..., FloatArray]

#: Named contact-conductance laws H(k_m, k_n, R_m, R_n, γ) [W/K], Q^{mn} = H (T^m − T^n).
CONDUCTANCE: dict[str, ConductanceLaw] = {
    "batchelor-obrien": _batchelor_obrien,
    "eq8-printed": _eq8_printed,
    "arithmetic": _arithmetic,
    "liggghts": _liggghts,
    "yade": _yade,
    "yade-kern": _yade_kern,
}
CONDUCTANCE_LAWS: tuple[str, ...] = tuple(CONDUCTANCE)

#: The laws the readings studies compare (``analysis.readings.ALTERNATIVES``): the paper's
#: three readings of Eq 8 and the LIGGGHTS law, which differs from them in the conductance
#: alone. YADE's laws come with YADE's other departures from the paper (incremental
#: expansion, frozen stiffness, sphere walls; docs/engine-yade.md), so the law alone is not
#: a reading of the paper's model and is left out of those studies.
READING_LAWS: tuple[str, ...] = ("batchelor-obrien", "eq8-printed", "arithmetic", "liggghts")

#: One line per conductance law: what an engine running it computes and what follows for
#: its heat flow against the paper's law (the cross-engine table's explanation).
CONDUCTANCE_SUMMARIES: dict[str, str] = {
    "batchelor-obrien": "H = 2 a k with the Hertz radius a = sqrt(gamma R*) (the paper's law)",
    "eq8-printed": "H = 2 a k with Eq 8 as printed, a quarter of the paper's k",
    "arithmetic": "H = 2 a k with the arithmetic mean of the conductivities",
    "liggghts": (
        "H = 2 k sqrt(A), A ~ 2 pi gamma R* the sphere-intersection area, so Q/Q_paper ~ sqrt(2 pi)"
    ),
    "yade": (
        "ThermalEngine H = 2 (k1 + k2) R1 R2/d with the particle radii (~2 k R, Q/Q_paper 4 to "
        "15 on the paper's chains), R += alpha R dT per step, kno frozen at contact, wall spheres"
    ),
    "yade-kern": (
        "ThermalEngine H = 2 (k1 + k2) rc^2/d (Kern, ~2 k gamma between equal spheres; a wall "
        "sphere of radius R_w conducts ~1/R_w), walls spheres of the particles' radius: "
        "Q/Q_paper 0.13 to 0.45, F -5.3 to -5.6 % on the paper's chains"
    ),
}


#: R(T) laws: ``linear`` R_ref [1 + ε_th(T) − ε_th(T_ref)] (the paper's), ``exponential``
#: R_ref exp(α (T − T_ref)), what an expansion applied incrementally every step
#: (R += α R ΔT, YADE's ThermalEngine) integrates to.
RADIUS_LAWS: tuple[str, ...] = ("linear", "exponential")
#: Hertz stiffness: ``current`` (Eq 3 with the current radii) or ``frozen`` at the radii
#: the contacts formed with (YADE's Mindlin kno is fixed when a contact forms).
STIFFNESS_MODELS: tuple[str, ...] = ("current", "frozen")


@dataclass(frozen=True)
class LawModel:
    """The rest of the model a conductance law comes with: what an engine running the law
    also computes, and so what its exact reference must solve.

    Attributes:
        radius_law: one of ``RADIUS_LAWS`` (``linear``: the paper's Eq 10).
        stiffness: one of ``STIFFNESS_MODELS`` (``current``: Eq 3); ``frozen`` is the
            stiffness of the radii the contacts formed with, those of the heating path's
            initial temperatures under ``radius_law``.
        wall_radius_factor: walls are flat (inf, the paper's) or spheres of this many
            times the largest reference radius, tangent to the wall planes on a column's
            axis (the PMA's ``wall_radius``).
    """

    radius_law: str = "linear"
    stiffness: str = "current"
    wall_radius_factor: float = math.inf

    def __post_init__(self) -> None:
        choice("radius_law", self.radius_law, RADIUS_LAWS)
        choice("stiffness", self.stiffness, STIFFNESS_MODELS)
        if not self.wall_radius_factor > 0.0:
            raise ParameterError(
                f"wall_radius_factor must be > 0 (inf: flat walls), got {self.wall_radius_factor!r}"
            )

    @property
    def paper(self) -> bool:
        """Whether this is the paper's model (linear R(T), current stiffness, flat walls)."""
        return self == LawModel()

    def describe(self) -> str:
        """One line: the R(T), stiffness and walls of the model."""
        walls = (
            "flat walls"
            if math.isinf(self.wall_radius_factor)
            else f"wall spheres of {self.wall_radius_factor:g} R_ref"
        )
        return f"{self.radius_law} R(T), {self.stiffness} Hertz stiffness, {walls}"


#: YADE's ThermalEngine (docs/engine-yade.md): R += α R ΔT every step, Mindlin kno fixed
#: when a contact forms, and walls that are fixed-temperature spheres (it conducts between
#: spheres only). ``yade`` walls are spheres of 10⁶ R_ref, whose conductance is the
#: flat-wall limit 2 (k1 + k2) R. A Kern wall sphere conducts ∝ 1/R_w (there is no
#: flat-wall limit), so ``yade-kern`` walls are spheres of the particles' own reference
#: radius: with 10⁶ R_ref the bed's slowest thermal mode is 10⁷ time steps long, beyond any
#: explicit run (docs/assumptions.md).
LAW_MODELS: dict[str, LawModel] = {
    "yade": LawModel("exponential", "frozen", 1e6),
    "yade-kern": LawModel("exponential", "frozen", 1.0),
}


def law_model(law: str) -> LawModel:
    """The model conductance law ``law`` comes with (the paper's unless ``LAW_MODELS`` has one)."""
    choice("conductance", law, CONDUCTANCE_LAWS)
    return LAW_MODELS.get(law, LawModel())


def conductance(
    law: str,
    k_m: ArrayLike,
    k_n: ArrayLike,
    r_m: ArrayLike,
    r_n: ArrayLike,
    overlap: ArrayLike,
) -> FloatArray:
    """Contact conductance H^{mn} [W/K] under a named law, so that Q^{mn} = H^{mn}(T^m − T^n).

    ``batchelor-obrien`` (default): H = 2 a^{mn} k^{mn}, k^{mn} = 2 k_m k_n/(k_m + k_n)
    (Eq 7 with Eq 9; LAMMPS ``heat radius`` computes 2 a k for equal conductivities and
    mixes unlike types geometrically, so the engine writes every pair coefficient itself). ``eq8-printed``: Eq 8 as
    printed, k^{mn} = ½[1/k_m + 1/k_n]^{-1} (a quarter of the default for equal k).
    ``arithmetic``: k^{mn} = (k_m + k_n)/2, the "arithmetic mean" the text names.
    Walls enter with ``r_n = inf`` and, for a perfectly conducting wall, ``k_n = inf``.
    """
    choice("conductance", law, CONDUCTANCE_LAWS)
    return CONDUCTANCE[law](k_m, k_n, r_m, r_n, overlap)
