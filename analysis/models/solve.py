"""One entry point for the three models (PMA, CMA, Improved-CMA) on the same loads."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from analysis.materials import STAINLESS_304, Material, get_material
from analysis.models.alpha_tilde import ALPHA_TILDE
from analysis.models.cma import cma_column
from analysis.models.effective_medium import packing_fraction
from analysis.models.icma import icma_column
from analysis.models.pma import Chain, solve_pma, validate_loads
from analysis.readings import DEFAULT_READINGS, Readings
from analysis.validation import ParameterError, choice, integer_at_least, positive, temperature

FloatArray = NDArray[np.float64]

MODELS: tuple[str, ...] = ("pma", "cma", "icma")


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

    def to_dict(self) -> dict[str, object]:
        """JSON-serialisable view (SI units in the key names)."""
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
) -> ModelResult:
    """Solve ``model`` ∈ {pma, cma, icma} for a column of N spheres of radius R_ref.

    The continuum models use L_i = 2 N R_ref and report T(X_m), u(X_m) at the PMA's
    reference sites X_m = (2m − 1) R_ref. For ``icma`` the reported α̃ is Eq 22 (or 23,
    per ``readings.alpha_tilde``) at the mean wall temperature and the model's stress.
    ``rtol`` is the PMA's required relative residual of Eqs 1, 2 and 6 (``solve_pma``);
    the closed-form continuum models ignore it.
    """
    choice("model", model, MODELS)
    if not isinstance(readings, Readings):
        raise ParameterError(f"readings must be a Readings instance, got {readings!r}")
    if not isinstance(material, Material):
        raise ParameterError(f"material must be a Material instance, got {material!r}")
    chain = Chain.uniform(n_particles, radius, material)
    strain, t_cold, t_hot, t_ref = validate_loads(chain, strain, t_cold, t_hot, t_ref)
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
        if not isinstance(self.material, Material):
            raise ParameterError("material must be a Material")
        object.__setattr__(
            self, "n_particles", integer_at_least("n_particles", self.n_particles, 1)
        )
        object.__setattr__(self, "radius", positive("radius", self.radius, "m"))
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

    def solve(self, model: str, strain: float, delta_t: float) -> ModelResult:
        """``solve_model`` at strain ε and thermal load ΔT (T2 = T1 + ΔT)."""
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
        )
