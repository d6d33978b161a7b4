"""Temperature-dependent material properties: tabulated laws and 304 stainless steel data.

A ``PropertyTable`` is a property sampled at strictly increasing temperatures and
interpolated monotonically between them: ``pchip`` (scipy's shape-preserving piecewise
cubic Hermite interpolant, monotone wherever the data are) or ``linear``. Thermal strain
is always piecewise linear, so that the engines can evaluate exactly the same law with
``(T>T_k)`` terms (``thermal_strain_expression``). Outside its temperature range a table
refuses to extrapolate.

304 stainless steel (grade 1.4301): the shapes of k(T), the thermal strain, E(T) and
σ_y(T) follow Eurocode 3, EN 1993-1-2:2005 *Design of steel structures — Part 1-2:
Structural fire design*, Annex C (stainless steels), valid 20–1200 °C:

- thermal conductivity  λ(θ) = 14.6 + 1.27·10⁻² θ  [W/(m K)]                       (C.3)
- thermal elongation   Δl/l(θ) = (16 + 4.79·10⁻³ θ − 1.243·10⁻⁶ θ²)(θ − 20)·10⁻⁶    (C.1)
- Young's modulus      E(θ) = k_E,θ E₂₀ and 0.2 % proof strength f_0.2p,θ = k_0.2p,θ f_y,
  reduction factors of Table C.1 for grade 1.4301,

θ in °C. Each is scaled so that at 300 K it equals the paper's room-temperature value
(Sec 2.3: k = 15 W/(m K), α = 17.3·10⁻⁶ 1/K, E = 193 GPa) and σ_y = 215 MPa (ASM Handbook
typical 0.2 % offset yield of annealed 304), so that a temperature-dependent run differs
from the paper's constant-property run only through the temperature dependence. Poisson's
ratio is held at the paper's 0.29: the published elevated-temperature values of 304 scatter
between 0.25 and 0.32 without a trend. Above 800 °C the code's k_E,θ is the slope of a
fire-design stress–strain curve that includes short-time creep; it bounds the elastic
modulus from below there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import PchipInterpolator

from analysis.validation import ParameterError, choice

FloatArray = NDArray[np.float64]

#: Interpolations a ``PropertyTable`` accepts; both are monotone between monotone data.
INTERPOLATIONS: tuple[str, ...] = ("pchip", "linear")


@dataclass(frozen=True)
class PropertyTable:
    """A property tabulated against temperature, interpolated monotonically.

    Attributes:
        name: what is tabulated, with its unit (used in messages).
        temperatures_K: nodes T_k [K], strictly increasing, > 0, at least two.
        values: the property at each node, finite.
        interpolation: ``pchip`` (default) or ``linear``.
        source: the public reference the numbers come from.
    """

    name: str
    temperatures_K: tuple[float, ...]
    values: tuple[float, ...]
    interpolation: str = "pchip"
    source: str = ""
    _pchip: PchipInterpolator | None = field(
        init=False, default=None, repr=False, compare=False, hash=False
    )

    def __post_init__(self) -> None:
        t = np.asarray(self.temperatures_K, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.size < 2 or v.shape != t.shape:
            raise ParameterError(
                f"{self.name}: temperatures_K and values must be 1-D of equal length >= 2, "
                f"got shapes {t.shape} and {v.shape}"
            )
        if not np.all(np.isfinite(t)) or not t[0] > 0.0 or not np.all(np.diff(t) > 0.0):
            raise ParameterError(
                f"{self.name}: temperatures_K must be finite, > 0 K and strictly increasing"
            )
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"{self.name}: values must be finite")
        choice("interpolation", self.interpolation, INTERPOLATIONS)
        object.__setattr__(self, "temperatures_K", tuple(float(x) for x in t))
        object.__setattr__(self, "values", tuple(float(x) for x in v))
        if self.interpolation == "pchip":
            # Built once: constructing the interpolant costs ~1 ms, evaluating it ~0.1 ms.
            object.__setattr__(self, "_pchip", PchipInterpolator(t, v, extrapolate=False))

    @property
    def range_K(self) -> tuple[float, float]:
        """(T_min, T_max) [K] of the table."""
        return self.temperatures_K[0], self.temperatures_K[-1]

    def check_range(self, t: ArrayLike, what: str = "temperature") -> None:
        """Raise ``ParameterError`` if any of ``t`` lies outside the table's range."""
        t = np.asarray(t, dtype=float)
        lo, hi = self.range_K
        if t.size and not (lo <= t.min() and t.max() <= hi):
            raise ParameterError(
                f"{what} must lie in [{lo:g}, {hi:g}] K, the range of the {self.name} table; "
                f"got {float(np.min(t)):g} to {float(np.max(t)):g} K"
            )

    def __call__(self, t: ArrayLike) -> FloatArray:
        """The property at temperatures ``t`` [K] (any shape; inside ``range_K``)."""
        t = np.asarray(t, dtype=float)
        self.check_range(t)
        if self._pchip is None:
            return np.interp(t, self.temperatures_K, self.values)
        return np.asarray(self._pchip(t), dtype=float)

    def slopes(self) -> FloatArray:
        """Slope of each linear segment (T_k, T_{k+1}), shape (n − 1,)."""
        return np.diff(self.values) / np.diff(self.temperatures_K)


def _number(x: float) -> str:
    """Shortest round-trip decimal of a finite float, e.g. ``1.7e-05``."""
    return repr(float(x))


def thermal_strain_expression(table: PropertyTable, temperature: str) -> str:
    """A piecewise-linear thermal strain ε_th(T) as engine-variable text.

    ε_th(T) = ε_0 + s_0 (T − T_0) + Σ_{k≥1} (s_k − s_{k−1}) (T − T_k)(T > T_k), with s_k the
    slope of segment k: exactly ``np.interp`` on [T_0, T_n] (and linear continuation with
    the end slopes outside it, where the solvers refuse to go). Relational terms
    ``(T>T_k)`` evaluate to 1 or 0 in LAMMPS and LIGGGHTS atom-style variables alike.
    ``temperature`` is an engine variable name built in code, e.g. ``c_temp``.
    """
    if table.interpolation != "linear":
        raise ParameterError(
            f"{table.name}: only a linear table can be written as an engine expression"
        )
    t, s = table.temperatures_K, table.slopes()
    terms = [_number(table.values[0])]
    terms.append(f"{_number(s[0])}*({temperature}-{_number(t[0])})")
    for k in range(1, len(s)):
        ds = s[k] - s[k - 1]
        if ds != 0.0:
            node = _number(t[k])
            terms.append(f"{_number(ds)}*({temperature}-{node})*({temperature}>{node})")
    return "(" + "+".join(terms).replace("+-", "-") + ")"


# --- 304 stainless steel (EN 1993-1-2:2005 Annex C, grade 1.4301), scaled at 300 K ---

EN1993_1_2 = (
    "EN 1993-1-2:2005 (Eurocode 3, Part 1-2), Annex C, grade 1.4301; scaled to the paper's "
    "values at 300 K (Kucuk, Gonzalez and Cuitino, Sec 2.3)"
)
T_ROOM = 300.0
_KELVIN = 273.15
#: Table C.1 nodes [°C] and the grade 1.4301 reduction factors k_E,θ and k_0.2p,θ.
_TABLE_C1_C = (20.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0, 900.0, 1000.0,
               1100.0, 1200.0)  # fmt: skip
_K_E = (1.00, 0.96, 0.92, 0.88, 0.84, 0.80, 0.76, 0.71, 0.63, 0.45, 0.20, 0.10, 0.0)
_K_02P = (1.00, 0.82, 0.68, 0.64, 0.60, 0.54, 0.49, 0.40, 0.27, 0.14, 0.06, 0.03, 0.0)
#: Thermal-strain nodes every 50 °C (Eq C.1 is a cubic; linear between nodes 50 K apart
#: is within 3·10⁻⁶ of it, 0.02 % of the strain at 1000 °C).
_STRAIN_C = np.concatenate(([20.0], np.arange(50.0, 1201.0, 50.0)))


def _en_elongation(theta: FloatArray) -> FloatArray:
    """Eq C.1: Δl/l = (16 + 4.79e-3 θ − 1.243e-6 θ²)(θ − 20)·10⁻⁶, θ in °C."""
    return (16.0 + 4.79e-3 * theta - 1.243e-6 * theta**2) * (theta - 20.0) * 1e-6


def _en_expansion(theta: FloatArray) -> FloatArray:
    """Instantaneous coefficient d(Δl/l)/dθ of Eq C.1 [1/K]."""
    return (
        16.0 + 4.79e-3 * theta - 1.243e-6 * theta**2 + (theta - 20.0) * (4.79e-3 - 2.486e-6 * theta)
    ) * 1e-6


def _en_conductivity(theta: FloatArray) -> FloatArray:
    """Eq C.3: λ = 14.6 + 1.27e-2 θ [W/(m K)], θ in °C."""
    return 14.6 + 1.27e-2 * theta


def stainless_304_tables(
    conductivity: float = 15.0,
    expansion: float = 17.3e-6,
    youngs_modulus: float = 193e9,
    yield_strength: float = 215e6,
) -> dict[str, PropertyTable]:
    """k(T), ε_th(T), E(T), σ_y(T) of 304 SS, each equal to the given value at 300 K.

    Shapes from EN 1993-1-2:2005 Annex C (see the module docstring); ε_th(T) is scaled so
    that its instantaneous slope at 300 K is ``expansion`` and it is zero at 20 °C.
    """
    room = np.array([T_ROOM - _KELVIN])
    t_c1 = np.asarray(_TABLE_C1_C) + _KELVIN
    k_e = PchipInterpolator(t_c1[:-1], _K_E[:-1])(T_ROOM)
    k_y = PchipInterpolator(t_c1[:-1], _K_02P[:-1])(T_ROOM)
    scale_alpha = expansion / float(_en_expansion(room)[0])
    scale_k = conductivity / float(_en_conductivity(room)[0])
    return {
        "conductivity": PropertyTable(
            "conductivity [W/(m K)]",
            tuple(t_c1),
            tuple(scale_k * _en_conductivity(np.asarray(_TABLE_C1_C))),
            "pchip",
            EN1993_1_2,
        ),
        "thermal_strain": PropertyTable(
            "thermal strain [-]",
            tuple(_STRAIN_C + _KELVIN),
            tuple(scale_alpha * _en_elongation(_STRAIN_C)),
            "linear",
            EN1993_1_2,
        ),
        "youngs_modulus": PropertyTable(
            "youngs_modulus [Pa]",
            tuple(t_c1[:-1]),  # k_E = 0 at 1200 °C is no elastic solid
            tuple(youngs_modulus / float(k_e) * np.asarray(_K_E[:-1])),
            "pchip",
            EN1993_1_2,
        ),
        "yield_strength": PropertyTable(
            "yield_strength [Pa]",
            tuple(t_c1[:-1]),
            tuple(yield_strength / float(k_y) * np.asarray(_K_02P[:-1])),
            "pchip",
            EN1993_1_2,
        ),
    }
