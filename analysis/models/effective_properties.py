"""Effective thermo-mechanical properties of a bed from network steady states.

Pure functions over ``NetworkResult`` values (``analysis.models.network``), plus one driver,
``state_at_stress``, that finds the wall gap carrying a given wall stress at a uniform
temperature. Signs: compressive stress and strain positive; ε = −ΔL/L.

Definitions (docs/random-packings.md, docs/assumptions.md "Effective properties"):

- β(σ, T) = [L(σ, T) − L(σ, T_ref)] / [L(σ, T_ref) (T − T_ref)], the secant thermal strain per
  kelvin of the bed at constant wall stress σ and uniform temperature T (a loaded dilatometer).
- α̃(σ, T) by the paper's construction (Eqs 17–22): the contact strain of Eq 21,
  ε_c = γ/(R_m + R_n) (= γ/(2R_ref) for equal spheres), falls on heating at constant σ; the
  continuum law σ = (λ̃ + 2μ̃) ε + α̃ (3λ̃ + 2μ̃)(T − T_ref) with the Eq 13–14 moduli
  ((λ̃ + 2μ̃)/(3λ̃ + 2μ̃) = 3/5) matched to it gives
  α̃ = (3/5) α + σ [1 − ε_c(T)/ε_c(T_ref)] / [(3λ̃ + 2μ̃)(T − T_ref)],
  which for the simple-cubic chain, where ε_c(T)/ε_c(T_ref) = (1 + α(T − T_ref))^{-1/3}
  (Eq 17 at constant σ) and σ/(3λ̃ + 2μ̃) = 4πB (Eq 14), is Eq 22. For a random bed the
  moduli are Eq 14 with the bed's own φ_s and Z and ε_c is the Hertz-force-weighted mean
  over its contacts (``contact_strain``; the plain mean is the alternative).
- (∂σ/∂T)_L, the thermal stress coefficient of the confined bed: Δσ/ΔT at a fixed gap.
- (∂σ/∂ε)_T, the oedometric stiffness: −Δσ/(ΔL/L̄) at fixed temperature, L̄ the mean gap.
- k_eff = q L/ΔT, q = Q/A the mean wall heat per cross-section.

Every state comes from a ``StateSolver`` (packing, T1, T2, T_ref) → ``SteadyState``: the
network solver by default (``network_solver``), or a DEM engine run to its steady state
(``analysis.dem.effective.EngineSolver``), so one measurement serves both and their rows
are the same procedure on the same packings.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from analysis.contact import YIELD_ONSET_FACTOR
from analysis.geometry.generate import packing_statistics
from analysis.geometry.packing import Packing
from analysis.materials import Material, thermal_radius
from analysis.models.effective_medium import thermal_modulus
from analysis.models.network import NetworkResult, UnjammedError, solve_network
from analysis.validation import ParameterError, choice, finite, positive

#: (λ̃ + 2μ̃)/(3λ̃ + 2μ̃) of Eqs 13–14, the 3/5 of Eq 22.
STRAIN_RATIO = 0.6
#: Largest temperature step [K] of the constant-σ heating path (``state_at_stress``).
HEATING_STEP = 50.0
#: How ``state_at_stress`` reaches T: ``quasi-static`` (the default: the constant-σ heating
#: path from T_ref) or ``direct`` (one search at T from the packing as given).
STRESS_PATHS = ("quasi-static", "direct")
#: How ``state_at_stress`` holds σ: ``search`` (the default: every state at a fixed gap, the
#: gap found by a secant search, as a servo-controlled wall; any ``StateSolver``, DEM
#: engines too) or ``dead-load`` (the network solver with the hot wall as an unknown under
#: the load σA, each state one descent of the enthalpy U + σA h: a dead-loaded wall;
#: ``dead_load_solver``; docs/assumptions.md RB8).
STRESS_HOLDS = ("search", "dead-load")
#: How ``contact_strain`` averages ε_c over the closed pair contacts: ``force`` (the
#: default: weighted by each contact's Hertz force, so a contact closing or opening at zero
#: force does not move it) or ``number`` (the plain mean over the contacts).
CONTACT_MEANS = ("force", "number")
#: Which constant-σ state the tangents (∂σ/∂T)_L, (∂σ/∂ε)_T and k_eff of ``measure`` are
#: taken at: ``reference`` (the default: the state at T_ref, whatever T) or ``state`` (the
#: heated state at T itself; three more solves per state; docs/assumptions.md RB12).
TANGENT_STATES = ("reference", "state")
#: Largest |α_box| [1/K] of the lateral box's thermal expansion (``state_at_stress``): ten
#: times a metal's α, far beyond any container's.
MAX_BOX_EXPANSION = 1e-4


class SteadyState(Protocol):
    """What the effective properties read from a steady state (``NetworkResult`` is one):
    the mean wall force [N] and heat [W], the wall temperatures [K], the final positions
    (n, 3) [m] and the closed pair contacts (m, 2) with their overlaps γ [m]."""

    @property
    def force_N(self) -> float: ...

    @property
    def heat_W(self) -> float: ...

    @property
    def t_cold_K(self) -> float: ...

    @property
    def t_hot_K(self) -> float: ...

    @property
    def positions_m(self) -> np.ndarray: ...

    @property
    def pairs(self) -> np.ndarray: ...

    @property
    def overlaps_m(self) -> np.ndarray: ...


#: (packing, T1, T2, T_ref) → the packing's steady state between walls at T1 and T2, radii
#: R_ref(1 + α(T − T_ref)); the packing's positions are the start.
StateSolver = Callable[[Packing, float, float, float], SteadyState]
#: (packing, T) → the bed at uniform T under the wall stress the solver holds: the packing
#: at the state's walls and positions, radii R(T) as given, and its steady state.
StressSolver = Callable[[Packing, float], tuple[Packing, SteadyState]]


def _sudden(
    materials: Material | Mapping[int, Material], **options: Any
) -> Callable[[Packing, float, float, float], NetworkResult]:
    """(packing, T1, T2, T_ref) → ``solve_network``'s state on the ``sudden`` path (each
    state from the given positions) with ``options``."""

    def solve(packing: Packing, t_cold: float, t_hot: float, t_ref: float) -> NetworkResult:
        return solve_network(
            packing, materials, t_cold, t_hot, t_ref=t_ref, path="sudden", **options
        )

    return solve


def network_solver(
    materials: Material | Mapping[int, Material],
    *,
    lateral: str = "free",
    rtol: float = 1e-10,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
    conductance_law: str = "batchelor-obrien",
) -> StateSolver:
    """The network solver (``solve_network``, ``sudden`` path: each state from the given
    positions) as a ``StateSolver``."""
    return _sudden(
        materials,
        lateral=lateral,
        rtol=rtol,
        normal_law=normal_law,
        yield_pressure_factor=yield_pressure_factor,
        conductance_law=conductance_law,
    )


def dead_load_solver(
    materials: Material | Mapping[int, Material],
    stress: float,
    *,
    area: float | None = None,
    lateral: str = "free",
    rtol: float = 1e-10,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
) -> StressSolver:
    """The network solver with its hot wall under the dead load σA (``solve_network``'s
    ``wall_stress``; A = ``area`` or each packing's cross-section) as a ``StressSolver``:
    each state one isothermal solve at T (T_ref = T: the packing's radii are R(T)) from
    the positions and gap given, the wall settling where F_hot = σA."""
    solve = _sudden(
        materials,
        lateral=lateral,
        rtol=rtol,
        normal_law=normal_law,
        yield_pressure_factor=yield_pressure_factor,
        wall_stress=positive("stress", stress, "Pa"),
        area=area,
    )

    def held(packing: Packing, t: float) -> tuple[Packing, SteadyState]:
        r = solve(packing, t, t, t)
        hi = (r.walls_m[1], packing.box_hi[1], packing.box_hi[2])
        return dataclasses.replace(packing, positions=packing.wrap(r.positions_m), box_hi=hi), r

    return held


def wall_stress(result: SteadyState, area: float) -> float:
    """σ = (F_cold + F_hot)/(2A) [Pa]."""
    return result.force_N / positive("area", area, "m^2")


def contact_strain(result: SteadyState, radii_ref: np.ndarray, mean: str = "force") -> float:
    """The mean Eq 21 contact strain ε_c = γ/(R_ref,m + R_ref,n) over the closed pair contacts.

    ``mean`` ``force`` (the default): ε_c = Σ F_c ε_c / Σ F_c with the Hertz weights
    F_c ∝ √R*_c γ_c^{3/2}, R* = R_m R_n/(R_m + R_n) (Eq 2 for one material; R_ref, whose
    uniform thermal growth cancels in the ratio), so a marginal contact (γ → 0) adds
    nothing; ``number``: the plain mean (1/m) Σ ε_c, which moves by ≈ ε̄/m whenever one
    contact closes or opens. On a chain at uniform T every contact is the same and the two
    are equal.
    """
    choice("mean", mean, CONTACT_MEANS)
    pairs = np.asarray(result.pairs)
    if pairs.shape[0] == 0:
        raise ParameterError("no closed pair contacts")
    r = np.asarray(radii_ref, dtype=float)
    r_m, r_n = r[pairs[:, 0]], r[pairs[:, 1]]
    gamma = np.asarray(result.overlaps_m, dtype=float)
    strain = gamma / (r_m + r_n)
    if mean == "number":
        return float(np.mean(strain))
    weight = np.sqrt(r_m * r_n / (r_m + r_n)) * np.clip(gamma, 0.0, None) ** 1.5
    return float(np.sum(weight * strain) / np.sum(weight))


def secant_expansion(gap_ref: float, gap: float, t_ref: float, temperature: float) -> float:
    """β = (L − L_ref)/(L_ref (T − T_ref)) [1/K] at constant wall stress."""
    dt = temperature - t_ref
    if dt == 0.0:
        raise ParameterError("temperature must differ from t_ref")
    return (gap - gap_ref) / (gap_ref * dt)


def thermal_stress_coefficient(stress_a: float, stress_b: float, t_a: float, t_b: float) -> float:
    """(∂σ/∂T)_L ≈ (σ_b − σ_a)/(T_b − T_a) [Pa/K] at a fixed gap."""
    if t_b == t_a:
        raise ParameterError("the two temperatures must differ")
    return (stress_b - stress_a) / (t_b - t_a)


def oedometric_stiffness(stress_a: float, stress_b: float, gap_a: float, gap_b: float) -> float:
    """(∂σ/∂ε)_T ≈ −(σ_b − σ_a)/((L_b − L_a)/L̄), L̄ = (L_a + L_b)/2 [Pa]."""
    if gap_b == gap_a:
        raise ParameterError("the two gaps must differ")
    return -(stress_b - stress_a) * 0.5 * (gap_a + gap_b) / (gap_b - gap_a)


def conductivity(result: SteadyState, area: float, gap: float) -> float:
    """k_eff = (Q/A) L/(T2 − T1) [W/(m K)], Q the mean wall heat."""
    dt = result.t_hot_K - result.t_cold_K
    if dt == 0.0:
        raise ParameterError("k_eff needs T2 ≠ T1")
    return result.heat_W / positive("area", area, "m^2") * gap / dt


def alpha_tilde_matched(
    stress: float,
    temperature: float,
    t_ref: float,
    expansion: float,
    strain_ratio_contacts: float,
    c_n: float,
    phi_s: float,
    coordination: float,
) -> float:
    """α̃ = (3/5)α + σ [1 − ε_c(T)/ε_c(T_ref)]/[(3λ̃ + 2μ̃)(T − T_ref)] (Eqs 14, 17–22).

    ``strain_ratio_contacts`` is ε_c(T)/ε_c(T_ref) at constant σ; 3λ̃ + 2μ̃ is Eq 14 at
    (σ, C_n, φ_s, Z). Equals Eq 22 when the ratio is (1 + α(T − T_ref))^{-1/3}.
    """
    dt = temperature - t_ref
    if dt == 0.0:
        raise ParameterError("temperature must differ from t_ref")
    modulus = float(thermal_modulus(stress, c_n, phi_s, coordination))
    return STRAIN_RATIO * expansion + stress * (1.0 - strain_ratio_contacts) / (modulus * dt)


def _expansion(packing: Packing, materials: Material | Mapping[int, Material]) -> np.ndarray:
    """α of every particle (constant-property value)."""
    if isinstance(materials, Material):
        return np.full(packing.n, materials.expansion)
    return np.array([materials[int(t)].expansion for t in packing.types])


def with_gap(packing: Packing, gap: float) -> Packing:
    """The packing with its hot wall at box_lo[0] + ``gap`` and x scaled affinely."""
    lo = packing.box_lo[0]
    scale = gap / packing.gap
    pos = np.array(packing.positions)
    pos[:, 0] = lo + (pos[:, 0] - lo) * scale
    hi = (lo + gap, packing.box_hi[1], packing.box_hi[2])
    return dataclasses.replace(packing, positions=pos, box_hi=hi)


def at_temperature(
    packing: Packing, materials: Material | Mapping[int, Material], temperature: float, t_ref: float
) -> Packing:
    """The packing with radii R(T) = R_ref[1 + α(T − T_ref)] as its reference radii (to be
    solved with T_ref = T: the isothermal state at T, no heating path)."""
    alpha = _expansion(packing, materials)
    return dataclasses.replace(
        packing, radii_ref=thermal_radius(packing.radii_ref, alpha, temperature, t_ref)
    )


def relaxed(packing: Packing, state: SteadyState) -> Packing:
    """``packing`` at the state's final positions, the periodic coordinates wrapped into
    the box (the start of the next state on a path)."""
    return packing.with_positions(packing.wrap(state.positions_m))


#: Snaps (branch ends) one heating step may pass through (``state_at_stress``).
MAX_SNAPS = 5
#: Largest relative gap change of one secant iterate before the root is bracketed.
MAX_GAP_STEP = 0.01
#: Bracket width, relative to the gap, at which σ(L) is taken to jump (a branch end).
BRANCH_END_WIDTH = 1e-10


class _BranchEndError(Exception):
    """σ(L) jumps across σ inside a collapsed bracket: the state past the jump (the
    low-stress side) is where a bed held at σ goes; ``unjammed`` when that side carries
    nothing (a collapse)."""

    def __init__(self, packing: Packing, unjammed: bool = False) -> None:
        super().__init__("branch end")
        self.packing = packing
        self.unjammed = unjammed


def _gap_search(
    base: Packing,
    solver: StateSolver,
    stress: float,
    temperature: float,
    area: float | None,
    rtol: float,
    max_iter: int,
    gap: float,
    stiffness: float | None,
) -> tuple[Packing, SteadyState]:
    """Secant search on f(L) = σ(L)^{2/3} − σ^{2/3} from ``gap``, every iterate started from
    ``base`` rescaled affinely in x (so each iterate's state depends on its gap only, not on
    the solver's earlier iterates). The second iterate is a Newton step with the slope
    (∂σ/∂L) = −M/L of ``stiffness`` M when given, else a 10⁻⁶ probe. Once gaps on both
    sides of the root are known, a secant step outside that bracket is replaced by
    bisection (σ(L) is not smooth where contacts open or close). A gap at which the bed
    unjams (``UnjammedError``: no load path) has σ(L) = 0, the far side of a bracket
    (docs/assumptions.md RB8), its relaxed state the solver's unjammed positions (a branch
    end into it: the bed collapses, and the search goes on from there at smaller gaps);
    without them such a branch end raises ``UnjammedError``. ``area`` None: σ = F/A with
    A the cross-section of ``base`` (its lateral box)."""
    area = base.cross_section if area is None else area

    def solve(g: float) -> tuple[Packing | None, SteadyState | None, float, float]:
        p = with_gap(base, g)
        try:
            r = solver(p, temperature, temperature, temperature)
        except UnjammedError as exc:  # no load path at this gap: the bed carries σ(L) = 0
            loose = None if exc.positions is None else p.with_positions(p.wrap(exc.positions))
            return loose, None, -(stress ** (2 / 3)), 0.0
        sigma = wall_stress(r, area)
        return relaxed(p, r), r, sigma ** (2 / 3) - stress ** (2 / 3), sigma

    p1, r1, f1, s1 = solve(gap)
    if abs(s1 - stress) <= rtol * stress:
        return p1, r1
    if stiffness is None or s1 <= 0.0:
        gap0, gap1 = gap, gap * (1.0 + 1e-6 * math.copysign(1.0, f1))
    else:
        slope = -(2.0 / 3.0) * s1 ** (-1.0 / 3.0) * stiffness / gap
        gap0, gap1 = gap, gap - f1 / slope
    f0 = f1
    # the bracket [L with f > 0, L with f < 0] once both signs are seen: σ(L) falls with L
    low, high = (gap0, None) if f0 > 0.0 else (None, gap0)
    past = None if f0 > 0.0 else p1  # the relaxed state at ``high``
    past_unjammed = f0 <= 0.0 and s1 <= 0.0  # unjammed: the solver raised, or no force
    p1, r1, f1, s1 = solve(gap1)
    for _ in range(max_iter):
        if abs(s1 - stress) <= rtol * stress:
            return p1, r1
        if f1 > 0.0:
            low = gap1 if low is None else max(low, gap1)
        elif high is None or gap1 < high:
            high, past, past_unjammed = gap1, p1, s1 <= 0.0
        if low is not None and high is not None and high - low <= BRANCH_END_WIDTH * gap:
            if past is None:
                raise UnjammedError(
                    f"no gap carrying {stress:.6g} Pa at {temperature} K: past a branch end "
                    f"at L = {low:.9g} m the bed unjams (no load path between the walls)"
                )
            raise _BranchEndError(past, past_unjammed)
        step = gap1 - f1 * (gap1 - gap0) / (f1 - f0) if f1 != f0 else math.nan
        if low is not None and high is not None and not low < step < high:
            step = 0.5 * (low + high)  # the secant left the bracket: bisect
        elif not abs(step - gap1) <= MAX_GAP_STEP * gap1:  # no bracket yet (or NaN)
            step = gap1 * (1.0 + MAX_GAP_STEP * math.copysign(1.0, f1))
        gap0, f0, gap1 = gap1, f1, step
        p1, r1, f1, s1 = solve(gap1)
    raise RuntimeError(f"no gap carrying {stress:.6g} Pa at {temperature} K")


#: Times a heating step whose search fails is done as two halves before the path gives up.
STEP_SPLITS = 3


@dataclass(frozen=True)
class _Path:
    """What every heating step of one ``state_at_stress`` path shares."""

    packing: Packing
    materials: Material | Mapping[int, Material]
    t_ref: float
    box_expansion: float
    solver: StateSolver
    search: dict[str, Any]
    held: StressSolver | None = None  # every state one dead-load solve (``hold``)


def _searched(
    start: Packing, t: float, guess: float, path: _Path, passed: list[tuple[float, str]]
) -> tuple[Packing, SteadyState]:
    """The gap search of one heating step from ``start`` and its first gap ``guess``; at a
    branch end the bed snaps and the search goes on from the state past the jump (at most
    ``MAX_SNAPS``, each appended to ``passed``)."""
    for _ in range(MAX_SNAPS + 1):
        try:
            return _gap_search(start, path.solver, temperature=t, gap=guess, **path.search)
        except _BranchEndError as end:  # the bed snaps: go on from the state past the jump
            start, guess = end.packing, end.packing.gap
            passed.append((t, "collapse" if end.unjammed else "snap"))
    raise RuntimeError(
        f"no gap carrying {path.search['stress']:.6g} Pa at {t} K: the bed passed "
        f"{MAX_SNAPS} branch ends in one heating step"
    )


def _heating_step(
    p: Packing,
    t_prev: float,
    t: float,
    growth: float,
    path: _Path,
    events: list[tuple[float, str]] | None,
    depth: int = 0,
) -> tuple[Packing, SteadyState, float]:
    """The state at ``t`` from ``p`` at ``t_prev``, and the step's secant expansion: a gap
    search from p's relaxed positions with the radii (and box) of t, its first gap grown by
    ``growth`` [1/K] (``_searched``), or under a dead load (``path.held``) one descent from
    that first gap. A step whose search or descent fails (more snaps, a solve that does not
    converge or unjams, no gap found) is done as two halves, each from its own start, at
    most ``STEP_SPLITS`` times over; the failure of the last halving is raised. ``events``
    receives each halving (``split``, at the step's end T) and the branch ends of the
    steps that succeed."""
    start = _radii_at(p, path.packing, path.materials, t, path.t_ref, path.box_expansion)
    guess = p.gap * (1.0 + growth * (t - t_prev))
    passed: list[tuple[float, str]] = []
    try:
        if path.held is None:
            p_next, r = _searched(start, t, guess, path, passed)
        else:  # a dead load: one descent from where the search's first iterate starts
            p_next, r = path.held(with_gap(start, guess), t)
    except RuntimeError:  # includes the network solver's convergence and unjamming errors
        if depth >= STEP_SPLITS:
            raise
        mid = 0.5 * (t_prev + t)
        if events is not None:
            events.append((t, "split"))
        half, _, growth = _heating_step(p, t_prev, mid, growth, path, events, depth + 1)
        return _heating_step(half, mid, t, growth, path, events, depth + 1)
    if events is not None:
        events.extend(passed)
    return p_next, r, secant_expansion(p.gap, p_next.gap, t_prev, t)


def _box_expansion(value: float) -> float:
    """α_box [1/K], finite with |α_box| ≤ ``MAX_BOX_EXPANSION``."""
    x = finite("box_expansion", value)
    if abs(x) > MAX_BOX_EXPANSION:
        raise ParameterError(
            f"box_expansion must lie in [{-MAX_BOX_EXPANSION:g}, {MAX_BOX_EXPANSION:g}] 1/K, "
            f"got {x!r}"
        )
    return x


def with_width(packing: Packing, lengths: tuple[float, float]) -> Packing:
    """The packing with its lateral box edges (L_y, L_z) = ``lengths`` and y, z scaled
    affinely about ``box_lo`` (x, the gap, unchanged)."""
    lo = np.asarray(packing.box_lo)
    scale = np.asarray(lengths, dtype=float) / packing.lengths[1:]
    pos = np.array(packing.positions)
    pos[:, 1:] = lo[1:] + (pos[:, 1:] - lo[1:]) * scale
    hi = (packing.box_hi[0], float(lo[1] + lengths[0]), float(lo[2] + lengths[1]))
    return dataclasses.replace(packing, positions=pos, box_hi=hi)


def _radii_at(
    state: Packing,
    packing: Packing,
    materials: Material | Mapping[int, Material],
    temperature: float,
    t_ref: float,
    box_expansion: float,
) -> Packing:
    """``state`` (its positions and gap) with the radii R_ref[1 + α(T − T_ref)] of
    ``packing``'s R_ref at ``temperature`` (``at_temperature``) and, for a nonzero
    ``box_expansion`` α_box, the lateral box of ``packing`` grown to
    W_ref[1 + α_box(T − T_ref)] (``with_width``; docs/assumptions.md RB13)."""
    radii = at_temperature(packing, materials, temperature, t_ref).radii_ref
    heated = dataclasses.replace(state, radii_ref=radii)
    if box_expansion == 0.0:
        return heated
    grown = packing.lengths[1:] * (1.0 + box_expansion * (temperature - t_ref))
    return with_width(heated, (float(grown[0]), float(grown[1])))


def state_at_stress(
    packing: Packing,
    materials: Material | Mapping[int, Material],
    stress: float,
    temperature: float,
    t_ref: float,
    *,
    area: float | None = None,
    lateral: str = "free",
    rtol: float = 1e-10,
    solver_rtol: float = 1e-10,
    max_iter: int = 60,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
    solver: StateSolver | None = None,
    heating_step: float = HEATING_STEP,
    path: str = "quasi-static",
    start: tuple[Packing, SteadyState] | None = None,
    expansion: float | None = None,
    stiffness: float | None = None,
    box_expansion: float = 0.0,
    events: list[tuple[float, str]] | None = None,
    held: StressSolver | None = None,
) -> tuple[Packing, SteadyState]:
    """The bed at uniform T carrying wall stress σ, on the constant-σ heating path.

    The path (docs/assumptions.md RB8): the state at T_ref first, by a secant search on the
    gap from the packing as given; then T rises from T_ref at constant σ in equal steps of
    at most ``heating_step`` K, each step's search starting from the previous state (its
    relaxed positions with the radii of the new T; the first gap guessed from the last
    step's secant expansion, ``expansion`` or α on the first step). Every state has radii
    R(T) = R_ref[1 + α(T − T_ref)] (``at_temperature``) and is solved isothermally at T.
    The secant search is on f(L) = σ(L)^{2/3} − σ^{2/3} (linear in L for Hertz contacts at
    a fixed contact set), every iterate from the step's start rescaled affinely in x, its
    second iterate a Newton step with the oedometric ``stiffness`` when given; it stops
    when |σ(L) − σ| ≤ rtol σ. Where σ(L) jumps across σ (a branch end: the bracket
    shrinks below ``BRANCH_END_WIDTH`` L with contacts opening), the bed held at σ snaps:
    the search goes on from the relaxed state past the jump (at most ``MAX_SNAPS`` per
    step; none allowed at T_ref). A step whose search fails (more snaps, a solve that does
    not converge or unjams, no gap found) is done as two halves, at most ``STEP_SPLITS``
    times over (``_heating_step``): a step that succeeds is never split.
    ``solver`` computes each state (default the network solver,
    ``network_solver(materials, lateral=…, rtol=solver_rtol, normal_law=…,
    yield_pressure_factor=…)``; keep rtol ≥ its precision).
    ``area`` is the A of σ = F/A (default each state's box cross-section; 4R² for a chain,
    Eq 17).
    ``box_expansion``: α_box [1/K] of the lateral (periodic) box: each state at T has the
    width W_ref[1 + α_box(T − T_ref)] of ``packing``'s, y and z scaled affinely (default 0:
    the box of ``packing`` at every T, a laterally rigid container that does not expand;
    α_box = α: one that grows with the grains; docs/assumptions.md RB13).
    ``normal_law``, ``yield_pressure_factor``: the network solver's contact law (for
    ``thornton`` each state is the loading curve at its T: a heated plastic contact's
    unloading is not modelled).
    ``path`` ``direct`` (the alternative, ``STRESS_PATHS``): one search at T from the
    packing as given with radii R(T), no heating path (``start``, ``expansion`` are then
    unused): for beds that do not rearrange, such as the chain, the same state.
    ``start``: this path's state at T_ref (an earlier return value at T = T_ref), to go on
    from it instead of searching it again.
    ``events``: a list to which each branch end the path passes is appended as (T, kind),
    kind ``snap`` (the state past the jump carries load) or ``collapse`` (it is unjammed:
    the search goes on from the solver's unjammed positions), and each halved step as
    (its end T, ``split``).
    ``held``: a ``StressSolver`` that holds σ itself (``dead_load_solver``: the hot wall
    under a dead load, ``STRESS_HOLDS``): every state, at T_ref and at the end of each
    heating step, is one ``held`` solve from where the search would start (the step's
    start at its first gap), so snaps and collapses are passed inside the descent and
    never counted; ``solver``, ``rtol``, ``max_iter`` and ``stiffness`` are then unused.
    Returns the relaxed packing (its gap is L, its radii R(T), its positions the state's)
    and the steady state.
    """
    if solver is None:
        solver = network_solver(
            materials,
            lateral=lateral,
            rtol=solver_rtol,
            normal_law=normal_law,
            yield_pressure_factor=yield_pressure_factor,
        )
    positive("heating_step", heating_step, "K")
    choice("path", path, STRESS_PATHS)
    box_expansion = _box_expansion(box_expansion)
    search = {
        "stress": stress,
        "area": area,
        "rtol": rtol,
        "max_iter": max_iter,
        "stiffness": stiffness,
    }
    if path == "direct":
        heated = _radii_at(packing, packing, materials, temperature, t_ref, box_expansion)
        if held is not None:
            return held(heated, temperature)
        try:
            return _gap_search(heated, solver, temperature=temperature, gap=packing.gap, **search)
        except _BranchEndError:
            raise RuntimeError(
                f"no gap carrying {stress:.6g} Pa at {temperature} K: sigma(L) jumps across it"
            ) from None
    if start is None and held is not None:
        p, r = held(packing, t_ref)
    elif start is None:
        try:
            p, r = _gap_search(packing, solver, temperature=t_ref, gap=packing.gap, **search)
        except _BranchEndError:
            raise RuntimeError(
                f"no gap carrying {stress:.6g} Pa at {t_ref} K: sigma(L) jumps across it"
            ) from None
    else:
        p, r = start
    path_of = _Path(packing, materials, t_ref, box_expansion, solver, search, held)
    steps = math.ceil(abs(temperature - t_ref) / heating_step)
    growth = float(np.mean(_expansion(packing, materials))) if expansion is None else expansion
    t_prev = t_ref
    for k in range(1, steps + 1):
        t = t_ref + (temperature - t_ref) * k / steps
        p, r, growth = _heating_step(p, t_prev, t, growth, path_of, events)
        t_prev = t
    return p, r


@dataclass(frozen=True)
class EffectiveProperties:
    """The effective properties of one bed at one state (σ, T) (SI units).

    Attributes:
        stress: σ [Pa]; temperature: T [K]; t_ref: T_ref [K].
        beta: β(σ, T) [1/K], secant at constant σ from T_ref to T.
        alpha_tilde: α̃(σ, T) [1/K] by ``alpha_tilde_matched`` with the bed's φ_s, Z.
        contact_strain_ratio: ε_c(T)/ε_c(T_ref) at constant σ.
        thermal_stress_coefficient: (∂σ/∂T)_L [Pa/K] at ``tangent_temperature``, fixed gap,
            +``dt_tangent``.
        stiffness: (∂σ/∂ε)_T [Pa] at ``tangent_temperature``, gap reduced by
            ``strain_tangent``.
        conductivity: k_eff [W/(m K)] at ``tangent_temperature`` with T2 − T1 = ``dt_tangent``.
        tangent_temperature: the T [K] of the constant-σ state the three tangents are taken
            at: T_ref (``tangents="reference"``) or T (``"state"``).
        contact_changes: pair contacts opened + closed by the reported tangents' increments
            (the heated, squeezed and gradient states against the constant-σ state at
            ``tangent_temperature``, ``pair_changes``; 0: no rearrangement) plus the two
            constant-σ states' difference in closed-pair count.
        constant_stress_changes: closed pair contacts in one of the two constant-σ states
            (T_ref and T) but not the other, by particle pair (``pair_changes``): how far
            the heated state's contact network is from the reference one.
        pair_contacts: closed pair contacts of the constant-σ state at T_ref.
        lateral_stress_ratio_ref, lateral_stress_ratio: K = σ_lat/σ_wall of the constant-σ
            states at T_ref and at T, σ_lat = (σ_yy + σ_zz)/2 from the contact virial and
            σ_wall the walls' mean force over the cross-section, both of the state's own
            positions and radii (``lateral_ratio``); NaN for a bed not periodic in y, z
            (the chain).
        snaps, collapses: the branch ends the constant-σ heating path from T_ref to T
            passed (``state_at_stress``'s ``events``): past a snap the bed carries σ on
            another branch, past a collapse it had unjammed and settled.
        splits: the heating steps of that path done as two halves (their search failed).
    """

    stress: float
    temperature: float
    t_ref: float
    beta: float
    alpha_tilde: float
    contact_strain_ratio: float
    thermal_stress_coefficient: float
    stiffness: float
    conductivity: float
    tangent_temperature: float
    contact_changes: int
    constant_stress_changes: int
    pair_contacts: int
    lateral_stress_ratio_ref: float
    lateral_stress_ratio: float
    snaps: int
    collapses: int
    splits: int


def lateral_ratio(state: Packing, material: Material) -> float:
    """K = σ_lat/σ_wall of a relaxed state (its positions, radii R(T) and box): σ_lat =
    (σ_yy + σ_zz)/2 = Σ f r n_y n_y + f r n_z n_z over the pair contacts/(2V), σ_wall the
    walls' mean Hertz force over L_y L_z (``packing_statistics``, frictionless Hertz
    contacts of ``material``); NaN unless y and z are periodic of equal width."""
    if state.periodic != (False, True, True) or state.lengths[1] != state.lengths[2]:
        return math.nan
    stats = packing_statistics(state, material)
    return stats.lateral_stress / stats.wall_stress if stats.wall_stress > 0.0 else math.nan


@dataclass(frozen=True)
class _Tangents:
    """(∂σ/∂T)_L [Pa/K], (∂σ/∂ε)_T [Pa], k_eff [W/(m K)] of one constant-σ state and the
    pair contacts its three increments changed."""

    thermal_stress_coefficient: float
    stiffness: float
    conductivity: float
    changes: int


def _tangents(
    solver: StateSolver,
    state: tuple[Packing, SteadyState],
    packing: Packing,
    material: Material,
    temperature: float,
    t_ref: float,
    dt: float,
    strain: float,
    area: float | None,
    box_expansion: float,
) -> _Tangents:
    """The tangents at the constant-σ ``state`` (its packing isothermal at ``temperature``,
    radii R(T)): a fixed-gap uniform heating to T + dt (radii R_ref[1 + α(T + dt − T_ref)]
    from ``packing``'s R_ref, the lateral box grown by ``box_expansion``), a fixed-T squeeze
    of the gap by ``strain`` and a wall difference T → T + dt. σ = F/``area``, or F over
    each state's cross-section when None."""
    p, r = state
    t_up = temperature + dt
    hot = _radii_at(p, packing, material, t_up, t_ref, box_expansion)
    heated = solver(hot, t_up, t_up, t_up)
    squeezed_p = with_gap(p, p.gap * (1.0 - strain))
    squeezed = solver(squeezed_p, temperature, temperature, temperature)
    gradient = solver(p, temperature, t_up, temperature)
    a, a_hot = (p.cross_section, hot.cross_section) if area is None else (area, area)
    sigma = wall_stress(r, a)
    return _Tangents(
        thermal_stress_coefficient(sigma, wall_stress(heated, a_hot), temperature, t_up),
        oedometric_stiffness(sigma, wall_stress(squeezed, a), p.gap, squeezed_p.gap),
        conductivity(gradient, a, p.gap),
        sum(pair_changes(r, x) for x in (heated, squeezed, gradient)),
    )


def pair_changes(a: SteadyState, b: SteadyState) -> int:
    """Closed pair contacts of ``a`` not in ``b`` plus those of ``b`` not in ``a``, a
    contact named by its particle pair (periodic images of one pair count once)."""
    first = {tuple(p) for p in np.sort(np.asarray(a.pairs).reshape(-1, 2), axis=1).tolist()}
    second = {tuple(p) for p in np.sort(np.asarray(b.pairs).reshape(-1, 2), axis=1).tolist()}
    return len(first ^ second)


def measure(
    packing: Packing,
    material: Material,
    stress: float,
    temperature: float,
    t_ref: float,
    *,
    packing_fraction: float,
    coordination: float,
    area: float | None = None,
    lateral: str = "free",
    dt_tangent: float = 1.0,
    strain_tangent: float = 1e-6,
    solver_rtol: float = 1e-10,
    stress_rtol: float | None = None,
    normal_law: str = "hertz",
    solver: StateSolver | None = None,
    heating_step: float = HEATING_STEP,
    contact_mean: str = "force",
    tangents: str = TANGENT_STATES[0],
    box_expansion: float = 0.0,
    hold: str = STRESS_HOLDS[0],
) -> EffectiveProperties:
    """All ``EffectiveProperties`` of ``packing`` (isothermal at ``t_ref``) at (σ, T).

    Two constant-σ states (T_ref and T on one heating path of steps ≤ ``heating_step`` K,
    ``state_at_stress``) give β, ε_c(T)/ε_c(T_ref) and α̃
    (C_n = 2E/(1 − ν²), Eq 12; φ_s, Z the bed's); from a constant-σ state's positions
    (``tangents``), a fixed-gap uniform heating by ``dt_tangent`` (radii R(T' + dt),
    ``at_temperature``), a fixed-T' squeeze by ``strain_tangent`` and a wall difference
    ``dt_tangent`` give (∂σ/∂T)_L, (∂σ/∂ε)_T and k_eff at that state's T' (``_tangents``).
    ``solver`` computes every state (default ``network_solver(material, lateral=…,
    rtol=solver_rtol, normal_law=…)``; a DEM engine through
    ``analysis.dem.effective.EngineSolver``). The wall stress is matched to
    ``stress_rtol`` (default max(10⁻¹⁰, 10 × solver_rtol)).
    ``normal_law``: the network solver's contact law throughout (``state_at_stress``; α̃
    keeps the Eq 14 Hertz moduli of the construction, so under ``thornton`` it measures the
    paper's α̃ with the bed's own contact strains).
    ``contact_mean``: how ε_c averages over the contacts (``contact_strain``'s ``mean``,
    ``CONTACT_MEANS``; docs/assumptions.md RB10).
    ``tangents``: the constant-σ state (σ, T_ref) or (σ, T) the three tangents are taken at
    (``TANGENT_STATES``; docs/assumptions.md RB12); β's guess always uses those at T_ref.
    ``box_expansion``: α_box of the lateral box on the heating path and in the fixed-gap
    heating tangent (``state_at_stress``; docs/assumptions.md RB13). ``area`` None: each
    state's σ is F over its own box cross-section.
    ``hold``: how the two constant-σ states hold σ (``STRESS_HOLDS``): ``search`` (the
    default, every solver) or ``dead-load`` (``dead_load_solver``, the network solver
    only: a given ``solver`` is refused); the tangents are fixed-gap solves either way.
    """
    choice("contact_mean", contact_mean, CONTACT_MEANS)
    choice("tangents", tangents, TANGENT_STATES)
    choice("hold", hold, STRESS_HOLDS)
    held = None
    if hold == "dead-load":
        if solver is not None:
            raise ParameterError(
                "hold 'dead-load' is the network solver's own (a wall under a dead load): "
                "give no solver, or hold 'search'"
            )
        held = dead_load_solver(
            material, stress, area=area, lateral=lateral, rtol=solver_rtol, normal_law=normal_law
        )
    if solver is None:
        solver = network_solver(material, lateral=lateral, rtol=solver_rtol, normal_law=normal_law)
    rtol = max(1e-10, 10.0 * solver_rtol) if stress_rtol is None else stress_rtol
    kw = {
        "area": area,
        "rtol": rtol,
        "solver": solver,
        "heating_step": heating_step,
        "box_expansion": box_expansion,
        "held": held,
    }
    p_ref, r_ref = state_at_stress(packing, material, stress, t_ref, t_ref, **kw)
    increments = (t_ref, dt_tangent, strain_tangent, area, box_expansion)
    at_ref = _tangents(solver, (p_ref, r_ref), packing, material, t_ref, *increments)
    # the tangent β = (∂σ/∂T)_L/(∂σ/∂ε)_T guesses the heated gap; the search's Newton slope is M
    events: list[tuple[float, str]] = []
    p_t, r_t = state_at_stress(
        packing,
        material,
        stress,
        temperature,
        t_ref,
        start=(p_ref, r_ref),
        expansion=at_ref.thermal_stress_coefficient / at_ref.stiffness,
        stiffness=at_ref.stiffness,
        events=events,
        **kw,
    )
    kinds = [kind for _, kind in events]
    tangent_t = temperature if tangents == "state" else t_ref
    taken = at_ref
    if tangent_t != t_ref:
        taken = _tangents(solver, (p_t, r_t), packing, material, temperature, *increments)
    ratio = contact_strain(r_t, packing.radii_ref, contact_mean) / contact_strain(
        r_ref, packing.radii_ref, contact_mean
    )
    c_n = 2.0 * material.youngs_modulus / (1.0 - material.poisson_ratio**2)
    alpha_t = alpha_tilde_matched(
        stress, temperature, t_ref, material.expansion, ratio, c_n, packing_fraction, coordination
    )
    changes = taken.changes + abs(int(r_t.pairs.shape[0]) - int(r_ref.pairs.shape[0]))
    return EffectiveProperties(
        stress=stress,
        temperature=temperature,
        t_ref=t_ref,
        beta=secant_expansion(p_ref.gap, p_t.gap, t_ref, temperature),
        alpha_tilde=alpha_t,
        contact_strain_ratio=ratio,
        thermal_stress_coefficient=taken.thermal_stress_coefficient,
        stiffness=taken.stiffness,
        conductivity=taken.conductivity,
        tangent_temperature=tangent_t,
        contact_changes=changes,
        constant_stress_changes=pair_changes(r_ref, r_t),
        pair_contacts=int(r_ref.pairs.shape[0]),
        lateral_stress_ratio_ref=lateral_ratio(p_ref, material),
        lateral_stress_ratio=lateral_ratio(p_t, material),
        snaps=kinds.count("snap"),
        collapses=kinds.count("collapse"),
        splits=kinds.count("split"),
    )
