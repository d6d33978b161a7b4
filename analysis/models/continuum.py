"""Steady 1D thermo-elastic column with effective-medium properties (Secs 2.2 and 3).

Both continuum models share one solution. With B = [σ/(C_n φ_s Z (6π)^{1/2})]^{2/3} the
local law of Eqs 11/18, divided by 3λ̃ + 2μ̃ = σ/(4πB) (Eq 14), reads

    4πB = r ε(x) + c_T α_eff(σ, T) (T(x) − T_ref),     r = M_ε/(3λ̃ + 2μ̃),

with r = 3/5 for M_ε = λ̃ + 2μ̃ (Eq 13) or 2/5 for λ̃ + μ̃, and c_T = 1 (or ½ for the
printed Eq 18, Improved-CMA only). The thermal term is α_eff t = a₀ α t + 4πB φ(t): the conventional CMA has
a₀ = 1, φ = 0 (bulk α); the Improved-CMA has a₀ = r and φ from Eq 22,
φ = 1 − (1 + αt)^{-1/3}, or Eq 23, φ = (αt/3)(1 − 2αt/3). Since σ is uniform (div σ = 0)
and k̃ depends on σ only, T is linear (Eq 24), and the imposed compaction
(1/L_i)∫ε dx = ε fixes B in closed form:

    4πB (1 − c_T⟨φ⟩) = [r ε + c_T a₀ α (T̄ − T_ref)]_+,   T̄ = (T1 + T2)/2,

which is Eq 16 for the CMA and Eq 26 for the Improved-CMA. The displacement is
u(X) = −∫₀^X ε dx (compression negative, fixed wall at X = 0; Eq 25).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.materials import Material
from analysis.models.effective_medium import effective_conductivity, packing_fraction, stress_from_b
from analysis.readings import Readings
from analysis.validation import ParameterError, choice, positive

FloatArray = NDArray[np.float64]

#: Thermal expansion used in the column: bulk α (CMA) or α̃ by Eq 22 or Eq 23 (ICMA).
EXPANSIONS: tuple[str, ...] = ("bulk", "eq22", "eq23")

_SMALL = 1e-6


def mean_cbrt_inverse(y: ArrayLike) -> FloatArray:
    """g(y) = [(1 + y)^{2/3} − 1]/((2/3) y), continuous at y = 0 where it equals 1.

    The mean of (1 + αt)^{-1/3} over a linear profile from t₁ to t₁ + s is
    (1 + αt₁)^{-1/3} g(αs/(1 + αt₁)).
    """
    y = np.asarray(y, dtype=float)
    small = np.abs(y) < _SMALL
    safe = np.where(small, 1.0, y)
    exact = np.expm1(2.0 / 3.0 * np.log1p(safe)) / (2.0 / 3.0 * safe)
    return np.where(small, 1.0 - y / 6.0 + 2.0 / 27.0 * y**2, exact)


@dataclass(frozen=True)
class Column:
    """Loads and properties of a continuum column; arrays broadcast for sweeps."""

    strain: FloatArray
    t1: FloatArray
    t2: FloatArray
    t_ref: FloatArray
    material: Material
    readings: Readings
    expansion: str
    initial_length: float

    def __post_init__(self) -> None:
        choice("expansion", self.expansion, EXPANSIONS)
        if not isinstance(self.material, Material) or not isinstance(self.readings, Readings):
            raise ParameterError("material must be a Material and readings a Readings")
        checks = (
            ("strain", self.strain, lambda v: (v > 0) & (v < 1), "in (0, 1)"),
            ("t1", self.t1, lambda v: v > 0, "> 0 K"),
            ("t2", self.t2, lambda v: v > 0, "> 0 K"),
            ("t_ref", self.t_ref, lambda v: v > 0, "> 0 K"),
        )
        for name, value, ok, allowed in checks:
            if not np.all(np.isfinite(value)) or not np.all(ok(value)):
                raise ParameterError(f"{name} must be finite and {allowed}, got {value!r}")
        for name, t in (("t1", self.t1), ("t2", self.t2)):
            if not np.all(1.0 + self.alpha * (t - self.t_ref) > 0.0):
                raise ParameterError(f"{name}: alpha*(T - T_ref) must be > -1")
        positive("initial_length", self.initial_length, "m")

    @property
    def alpha(self) -> float:
        """Bulk thermal expansion coefficient α [1/K]."""
        return self.material.expansion

    @property
    def c_n(self) -> float:
        """C_n = 2E/(1 − ν²) [Pa] (Eq 12)."""
        return self.material.normal_stiffness

    @property
    def phi_s(self) -> FloatArray:
        """Packing fraction φ_s under the chosen reading."""
        return packing_fraction(self.strain, self.readings.packing_fraction)

    @property
    def a0(self) -> float:
        """Coefficient of α t in α_eff t: 1 for bulk α, r (Eq 22's 3/5) for α̃."""
        return 1.0 if self.expansion == "bulk" else self.readings.strain_ratio

    @property
    def c_t(self) -> float:
        """c_T: the Eq 18 reading applies to the Improved-CMA; Eq 16 (CMA) has c_T = 1."""
        return 1.0 if self.expansion == "bulk" else self.readings.eq18_factor

    def phi_integral(self, x: ArrayLike) -> FloatArray:
        """Φ(X) = ∫₀^X φ(t(x)) dx for the column's α̃ form (zero for bulk α)."""
        x = np.asarray(x, dtype=float)
        a, t1 = self.alpha, self.t1 - self.t_ref
        dt = (self.t2 - self.t1) * x / self.initial_length
        if self.expansion == "bulk":
            return np.zeros(np.broadcast(x, t1).shape)
        if self.expansion == "eq22":
            base = 1.0 + a * t1
            return x * (1.0 - base ** (-1.0 / 3.0) * mean_cbrt_inverse(a * dt / base))
        tx = t1 + dt
        p1 = x * (t1 + 0.5 * dt)
        p2 = x * (t1**2 + t1 * tx + tx**2) / 3.0
        return a / 3.0 * (p1 - 2.0 / 3.0 * a * p2)

    def four_pi_b(self) -> FloatArray:
        """4πB from the compaction constraint (Eq 16 / Eq 26 in the general form)."""
        r, c = self.readings.strain_ratio, self.c_t
        t_mean = 0.5 * (self.t1 + self.t2) - self.t_ref
        mean_phi = self.phi_integral(self.initial_length) / self.initial_length
        drive = np.maximum(r * self.strain + c * self.a0 * self.alpha * t_mean, 0.0)
        return drive / (1.0 - c * mean_phi)

    def stress(self) -> FloatArray:
        """Uniform compressive stress σ [Pa]."""
        b = self.four_pi_b() / (4.0 * np.pi)
        return stress_from_b(b, self.c_n, self.phi_s, self.readings.coordination)

    def temperature(self, x: ArrayLike) -> FloatArray:
        """T(x) = T1 + ΔT x / L_i (Eq 24)."""
        return self.t1 + (self.t2 - self.t1) * np.asarray(x, dtype=float) / self.initial_length

    def strain_field(self, x: ArrayLike) -> FloatArray:
        """ε(x) = [4πB (1 − c_T φ(t)) − c_T a₀ α t]/r, compression positive."""
        r, c = self.readings.strain_ratio, self.c_t
        t = self.temperature(x) - self.t_ref
        a = self.alpha
        if self.expansion == "bulk":
            phi = np.zeros_like(t)
        elif self.expansion == "eq22":
            phi = -np.expm1(-np.log1p(a * t) / 3.0)
        else:
            phi = a * t / 3.0 * (1.0 - 2.0 / 3.0 * a * t)
        return (self.four_pi_b() * (1.0 - c * phi) - c * self.a0 * a * t) / r

    def displacement(self, x: ArrayLike) -> FloatArray:
        """u(X) = −∫₀^X ε dx [m], compression negative (Eq 25 for the Improved-CMA)."""
        r, c = self.readings.strain_ratio, self.c_t
        x = np.asarray(x, dtype=float)
        t1 = self.t1 - self.t_ref
        p1 = x * (t1 + 0.5 * (self.t2 - self.t1) * x / self.initial_length)
        return (
            -(self.four_pi_b() * (x - c * self.phi_integral(x)) - c * self.a0 * self.alpha * p1) / r
        )

    def heat_flux(self) -> FloatArray:
        """q = k̃ (T2 − T1)/ℓ with k̃ from Eq 15; ℓ = L_i (Eq 24) or L_i (1 − ε)."""
        k_eff = effective_conductivity(self.material.conductivity, self.stress(), self.c_n)
        length = self.initial_length * (
            1.0 if self.readings.continuum_length == "initial" else 1.0 - self.strain
        )
        return k_eff * (self.t2 - self.t1) / length


def column(
    strain: ArrayLike,
    t1: ArrayLike,
    t2: ArrayLike,
    t_ref: ArrayLike,
    material: Material,
    readings: Readings,
    expansion: str,
    initial_length: float,
) -> Column:
    """Build a ``Column`` from array-like loads (validation is the caller's job)."""
    return Column(
        np.asarray(strain, dtype=float),
        np.asarray(t1, dtype=float),
        np.asarray(t2, dtype=float),
        np.asarray(t_ref, dtype=float),
        material,
        readings,
        expansion,
        float(initial_length),
    )
