"""One entry point for the three models (PMA, CMA, Improved-CMA) on the same loads, and
the one physical validation of a column's loads that every model, the DEM wing, the CLI
and the workflow's config check share (``check_column``, ``check_loads``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from analysis.contact import NORMAL_LAWS
from analysis.materials import STAINLESS_304, Material, get_material
from analysis.models.alpha_tilde import ALPHA_TILDE
from analysis.models.cma import cma_column
from analysis.models.effective_medium import packing_fraction
from analysis.models.icma import icma_column
from analysis.models.pma import Chain, Contacts, resolve_walls, solve_pma, validate_loads
from analysis.models.validity import pma_validity
from analysis.readings import DEFAULT_READINGS, Readings
from analysis.validation import (
    ParameterError,
    choice,
    in_open_interval,
    integer_at_least,
    positive,
    temperature,
)

FloatArray = NDArray[np.float64]

MODELS: tuple[str, ...] = ("pma", "cma", "icma")

#: Reference radii R_ref [m] the models and engines accept: 1 µm (below, the Hertz
#: constants and the DEM time step underflow in double precision) to 1 m.
RADIUS_RANGE_M: tuple[float, float] = (1e-6, 1.0)
#: Particles per column N the models accept.
MAX_PARTICLES = 1000
#: Highest wall or reference temperature [K] accepted (above every solid's melting point).
MAX_TEMPERATURE_K = 10_000.0


def check_column(n_particles: int, radius: float, name: str = "particles (N)") -> tuple[int, float]:
    """N in [1, ``MAX_PARTICLES``] and R_ref in ``RADIUS_RANGE_M`` (else ``ParameterError``
    naming N as ``name``)."""
    n = integer_at_least(name, n_particles, 1)
    if n > MAX_PARTICLES:
        raise ParameterError(f"{name} must be <= {MAX_PARTICLES}, got {n}")
    r = positive("radius", radius, "m")
    low, high = RADIUS_RANGE_M
    if not low <= r <= high:
        raise ParameterError(f"radius must lie in [{low:g}, {high:g}] m, got {r!r}")
    return n, r


def check_material(material: Material) -> Material:
    """``material`` if it is a ``Material`` (which checks its own values, |α| included)."""
    if not isinstance(material, Material):
        raise ParameterError(f"material must be a Material instance, got {material!r}")
    return material


def check_loads(
    strain: float,
    t_cold: float,
    t_hot: float,
    t_ref: float | None = None,
    *,
    n_particles: int = 10,
    radius: float = 1e-3,
    material: Material = STAINLESS_304,
    wall: str = "same",
) -> tuple[float, float, float, float]:
    """(ε, T1, T2, T_ref) if a column of N spheres has a small-overlap Hertz state under
    these loads, else ``ParameterError`` naming the parameter that takes it out.

    Checked, before any model runs: ε ∈ (0, 1); 0 < T ≤ ``MAX_TEMPERATURE_K``; N, R_ref
    and the material (``check_column``, ``check_material``); radii stay positive
    (``validate_loads``). Then the closure 2ΣR − L and the overlaps are estimated with
    the temperatures linear between the walls and one force through every contact (the
    PMA's equal-force split, Eqs 1, 3 and 6): the spheres must fill the gap, and no
    overlap may reach the smaller radius (the PMA's own limit). The message says whether
    the strain or the thermal expansion is the cause.
    """
    check_column(n_particles, radius)
    check_material(material)
    strain = in_open_interval("strain", strain, 0.0, 1.0)
    for name, t in (("t_cold", t_cold), ("t_hot", t_hot), ("t_ref", t_ref)):
        if t is not None and temperature(name, t) > MAX_TEMPERATURE_K:
            raise ParameterError(f"{name} must be <= {MAX_TEMPERATURE_K:g} K, got {t!r}")
    chain = Chain.uniform(n_particles, radius, material)
    strain, t_cold, t_hot, t_ref = validate_loads(chain, strain, t_cold, t_hot, t_ref)
    theta = (t_hot - t_cold) * chain.initial_positions / chain.initial_length
    thermal = chain.thermal_strain(theta, t_cold, t_ref)
    fill = 2.0 * float(np.sum(chain.radii_ref * (strain + thermal)))
    if not fill > 0.0:
        raise ParameterError(
            f"the spheres do not fill the gap: their thermal contraction below t_ref = "
            f"{t_ref:g} K (mean thermal strain {float(np.mean(thermal)):.3g}) exceeds the "
            f"strain {strain:g}; raise the strain or lower t_ref"
        )
    radii = chain.radii_ref * (1.0 + thermal)
    r_a, r_b = Contacts.bodies(radii)
    walls = resolve_walls(wall, chain, t_cold, t_hot)
    contacts = Contacts.of(chain, *walls, t_cold + theta, (t_cold, t_hot))
    _, gamma = contacts.equal_force(r_a, r_b, fill)
    worst = float(np.max(gamma / np.minimum(r_a, r_b)))
    if not worst < 1.0:
        mean_thermal = float(np.mean(thermal))
        if mean_thermal > strain:
            cause = (
                f"the thermal expansion (mean thermal strain {mean_thermal:.3g} between "
                f"t_cold = {t_cold:g} K and t_hot = {t_hot:g} K, above the strain "
                f"{strain:g}) is the main cause; lower t_hot (or raise t_ref)"
            )
        else:
            cause = f"the strain {strain:g} is the main cause; lower the strain"
        raise ParameterError(
            f"the largest contact overlap would be {worst:.3g} of the radius (Hertz needs "
            f"an overlap well below the radius): {cause}"
        )
    return strain, t_cold, t_hot, t_ref


@dataclass(frozen=True)
class ModelResult:
    """A model's prediction; continuum fields are sampled at the particle sites X_m."""

    model: str
    force_N: float
    heat_W: float
    stress_Pa: float
    heat_flux_W_m2: float
    temperatures_K: FloatArray
    displacements_m: FloatArray
    initial_positions_m: FloatArray
    alpha_tilde_per_K: float | None = None
    validity: dict[str, object] | None = None

    def to_dict(self) -> dict[str, object]:
        """JSON-serialisable view (SI units in the key names; ``validity`` when computed)."""
        extra = {} if self.validity is None else {"validity": dict(self.validity)}
        return {
            "model": self.model,
            "force_N": self.force_N,
            "heat_W": self.heat_W,
            "stress_Pa": self.stress_Pa,
            "heat_flux_W_m2": self.heat_flux_W_m2,
            "temperatures_K": self.temperatures_K.tolist(),
            "displacements_m": self.displacements_m.tolist(),
            "initial_positions_m": self.initial_positions_m.tolist(),
            "alpha_tilde_per_K": self.alpha_tilde_per_K,
            **extra,
        }


def solve_model(
    model: str,
    strain: float,
    t_cold: float,
    t_hot: float,
    *,
    n_particles: int = 10,
    radius: float = 1e-3,
    material: Material = STAINLESS_304,
    t_ref: float | None = None,
    readings: Readings = DEFAULT_READINGS,
    rtol: float = 1e-10,
    validity: bool = False,
    normal_law: str = "hertz",
) -> ModelResult:
    """Solve ``model`` ∈ {pma, cma, icma} for a column of N spheres of radius R_ref.

    Every model takes the same loads, checked by ``check_loads`` before any work.
    The continuum models use L_i = 2 N R_ref and report T(X_m), u(X_m) at the PMA's
    reference sites X_m = (2m − 1) R_ref. For ``icma`` the reported α̃ is Eq 22 (or 23,
    per ``readings.alpha_tilde``) at the mean wall temperature and the model's stress.
    ``rtol`` is the PMA's required relative residual of Eqs 1, 2 and 6 (``solve_pma``);
    the closed-form continuum models ignore it. With ``validity`` the PMA's result carries
    ``analysis.models.validity.pma_validity`` (elastic limit, contact size, Biot number).
    ``normal_law``: ``hertz`` (Eq 3) or, for the PMA only, ``thornton`` (elastic–perfectly-
    plastic on monotonic loading, p_y = 1.6 σ_y at each contact's temperature; the
    continuum models are built on Hertz contacts, Eqs 11–16, and refuse it).
    """
    choice("model", model, MODELS)
    choice("normal_law", normal_law, NORMAL_LAWS)
    if normal_law != "hertz" and model != "pma":
        raise ParameterError(
            f"normal_law {normal_law!r} is carried by the pma (and network) models only: "
            f"{model} is built on Hertz contacts (Eqs 11-16); use normal_law 'hertz'"
        )
    if not isinstance(readings, Readings):
        raise ParameterError(f"readings must be a Readings instance, got {readings!r}")
    strain, t_cold, t_hot, t_ref = check_loads(
        strain,
        t_cold,
        t_hot,
        t_ref,
        n_particles=n_particles,
        radius=radius,
        material=material,
        wall=readings.wall,
    )
    chain = Chain.uniform(n_particles, radius, material)
    x = chain.initial_positions
    area = chain.cross_section
    if model == "pma":
        r = solve_pma(
            chain,
            strain,
            t_cold,
            t_hot,
            t_ref=t_ref,
            wall=readings.wall,
            conductance_law=readings.conductance,
            rtol=rtol,
            normal_law=normal_law,
        )
        return ModelResult(
            model,
            r.force_N,
            r.heat_W,
            r.stress_Pa,
            r.heat_flux_W_m2,
            r.temperatures_K,
            r.displacements_m,
            x,
            validity=pma_validity(r, chain, t_cold, t_hot, wall=readings.wall)
            if validity
            else None,
        )
    build = cma_column if model == "cma" else icma_column
    col = build(strain, t_cold, t_hot, t_ref, material, chain.initial_length, readings)
    sigma, q = float(col.stress()), float(col.heat_flux())
    alpha_tilde = None
    if model == "icma":
        alpha_tilde = float(
            ALPHA_TILDE[readings.alpha_tilde](
                sigma,
                0.5 * (t_cold + t_hot),
                t_ref,
                material.expansion,
                material.normal_stiffness,
                packing_fraction(strain, readings.packing_fraction),
                readings.coordination,
                readings.strain_ratio,
            )
        )
    return ModelResult(
        model,
        sigma * area,
        q * area,
        sigma,
        q,
        np.asarray(col.temperature(x), dtype=float),
        np.asarray(col.displacement(x), dtype=float),
        x,
        alpha_tilde,
    )


@dataclass(frozen=True)
class Setup:
    """The column shared by every model and DEM case (SI units).

    Attributes:
        material: particle material.
        n_particles: particles per column N (≥ 1).
        radius: reference radius R_ref [m] (> 0).
        t_cold: T1 [K], the fixed cold wall at x = 0 (> 0).
        t_ref: T_ref [K] at which radii equal R_ref (> 0).
        readings: the paper readings used by the models.
    """

    material: Material
    n_particles: int
    radius: float
    t_cold: float
    t_ref: float
    readings: Readings = DEFAULT_READINGS

    def __post_init__(self) -> None:
        check_material(self.material)
        n, radius = check_column(self.n_particles, self.radius, "n_particles")
        object.__setattr__(self, "n_particles", n)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "t_cold", temperature("t_cold", self.t_cold))
        object.__setattr__(self, "t_ref", temperature("t_ref", self.t_ref))

    @classmethod
    def from_config(cls, config: Mapping[str, object]) -> Setup:
        """Build from the workflow config (keys of ``workflow/schemas/config.schema.yaml``)."""
        readings = config.get("readings", {})
        if not isinstance(readings, Mapping):
            raise ParameterError("readings must be a mapping of reading names to choices")
        return cls(
            material=get_material(str(config["material"])),
            n_particles=config["n_particles"],  # type: ignore[arg-type]
            radius=config["radius"],  # type: ignore[arg-type]
            t_cold=config["t_cold"],  # type: ignore[arg-type]
            t_ref=config["t_ref"],  # type: ignore[arg-type]
            readings=Readings(**readings),
        )

    @property
    def chain(self) -> Chain:
        """The PMA chain of N identical spheres."""
        return Chain.uniform(self.n_particles, self.radius, self.material)

    @property
    def initial_length(self) -> float:
        """L_i = 2 N R_ref [m] (the chain's)."""
        return self.chain.initial_length

    @property
    def cross_section(self) -> float:
        """Column cross-section 4 R_ref² [m²] (F = σ 4 R_ref², Sec 2.2; the chain's)."""
        return self.chain.cross_section

    def with_readings(self, readings: Readings) -> Setup:
        """The same column under other readings."""
        return Setup(
            self.material, self.n_particles, self.radius, self.t_cold, self.t_ref, readings
        )

    def solve(
        self, model: str, strain: float, delta_t: float, *, validity: bool = False
    ) -> ModelResult:
        """``solve_model`` at strain ε and thermal load ΔT (T2 = T1 + ΔT); with ``validity``
        the PMA's result carries its validity block."""
        return solve_model(
            model,
            strain,
            self.t_cold,
            self.t_cold + delta_t,
            n_particles=self.n_particles,
            radius=self.radius,
            material=self.material,
            t_ref=self.t_ref,
            readings=self.readings,
            validity=validity,
        )
