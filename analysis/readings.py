"""Named readings of the paper's ambiguous or misprinted equations.

Every reading has a documented default and named alternatives; ``docs/assumptions.md``
records why each default was chosen and how much each alternative moves the results.
"""

from __future__ import annotations

from dataclasses import dataclass

from analysis.contact import CONDUCTANCE_LAWS, READING_LAWS
from analysis.models.pma import WALL_MODELS
from analysis.validation import choice, positive

#: φ_s readings: "π/6(1 − ε)" read as (π/6)(1 − ε) (default, the paper's Sec 3 text),
#: as π/(6(1 − ε)) (the packing fraction of a uniformly compacted cubic bed), or as π/6.
PACKING_FRACTIONS: tuple[str, ...] = ("printed", "compacted", "undeformed")
#: Modulus multiplying ε in the 1D law: (λ + 2μ), which Eq 16's 3/5 implies (default),
#: or the (λ + μ) printed in the 1D law and Eq 18.
MODULI: tuple[str, ...] = ("lambda+2mu", "lambda+mu")
#: Temperature term of Eq 18: α̃ (T − T_ref) (default; reproduces Eqs 22 and 26) or the
#: printed α̃ ((T + T_ref)/2 − T_ref) = α̃ (T − T_ref)/2.
EQ18_TEMPERATURES: tuple[str, ...] = ("T-Tref", "printed")
#: Form of α̃ used by the Improved-CMA: Eq 22 (default; Eqs 25–26 follow from it exactly)
#: or its first-order form Eq 23 (which the text says was implemented).
ALPHA_TILDE_FORMS: tuple[str, ...] = ("eq22", "eq23")
#: Length over which the continuum temperature drop is taken for the heat flux: the
#: initial length L_i of Eq 24 (default) or the compressed gap L = L_i (1 − ε).
CONTINUUM_LENGTHS: tuple[str, ...] = ("initial", "current")


@dataclass(frozen=True)
class Readings:
    """One choice for each ambiguous point of the paper (defaults in bold in the docs)."""

    conductance: str = "batchelor-obrien"
    wall: str = "same"
    packing_fraction: str = "printed"
    modulus: str = "lambda+2mu"
    eq18_temperature: str = "T-Tref"
    alpha_tilde: str = "eq22"
    continuum_length: str = "initial"
    coordination: float = 6.0

    def __post_init__(self) -> None:
        choice("conductance", self.conductance, CONDUCTANCE_LAWS)
        choice("wall", self.wall, WALL_MODELS)
        choice("packing_fraction", self.packing_fraction, PACKING_FRACTIONS)
        choice("modulus", self.modulus, MODULI)
        choice("eq18_temperature", self.eq18_temperature, EQ18_TEMPERATURES)
        choice("alpha_tilde", self.alpha_tilde, ALPHA_TILDE_FORMS)
        choice("continuum_length", self.continuum_length, CONTINUUM_LENGTHS)
        object.__setattr__(self, "coordination", positive("coordination", self.coordination))

    @property
    def strain_ratio(self) -> float:
        """r = M_ε/(3λ̃ + 2μ̃): 3/5 for (λ + 2μ), 2/5 for (λ + μ), from Eqs 13–14."""
        return 0.6 if self.modulus == "lambda+2mu" else 0.4

    @property
    def eq18_factor(self) -> float:
        """c_T in the Eq 18 temperature term c_T α̃ (T − T_ref): 1 or ½ (printed)."""
        return 1.0 if self.eq18_temperature == "T-Tref" else 0.5

    def with_(self, **changes: object) -> Readings:
        """A copy with some readings changed (validated)."""
        values = {f: getattr(self, f) for f in self.__dataclass_fields__}
        values.update(changes)
        return Readings(**values)  # type: ignore[arg-type]


DEFAULT_READINGS = Readings()

#: Every alternative reading, for sensitivity studies: (field, value) pairs.
ALTERNATIVES: tuple[tuple[str, object], ...] = (
    *(("conductance", v) for v in READING_LAWS if v != "batchelor-obrien"),
    ("wall", "rigid"),
    ("packing_fraction", "compacted"),
    ("packing_fraction", "undeformed"),
    ("modulus", "lambda+mu"),
    ("eq18_temperature", "printed"),
    ("alpha_tilde", "eq23"),
    ("continuum_length", "current"),
)
