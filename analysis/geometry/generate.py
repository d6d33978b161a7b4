"""Seeded random consolidated packings between two flat walls, periodic in y and z.

The bed: n spheres (reference radii R_ref at T_ref, one material) in an orthogonal box,
walls normal to x at ``box_lo[0] = 0`` (cold) and ``box_hi[0] = L`` (hot), periodic y and z
of width W. Contacts are frictionless Hertz (Eq 3), F = (4/3) E* (R*)^{1/2} γ^{3/2}, with
E* = [2(1 − ν²)/E]^{-1} for two particles and for a particle on a ``same`` wall (a flat
body of the particle material, R* = R), R* = R_m R_n/(R_m + R_n) between spheres. The
elastic energy of a contact is U = (8/15) E* (R*)^{1/2} γ^{5/2}.

Protocol (every step is deterministic for a given seed):

1. radii: R̄ (1 + p u), u uniform in [−1, 1] (monodisperse for p = 0); with a size ratio
   r, half the spheres (a seeded choice) are large, R_l = r R_s, R̄ = (R_s + R_l)/2 their
   number mean, each species spread by ±p the same way;
2. centres uniform in a box of φ = 0.45 (lateral width W from φ = 0.7 and the aspect
   a = L/W); the overlaps are removed by L-BFGS on harmonic contacts in that fixed box, then
   x is scaled affinely by +0.01 in φ per step, each step relaxed to no overlap, until a
   step needs more than 200 iterations (the bed is near jamming: no gas phase is left);
3. consolidation: the enthalpy H = U + σ A L (the hot wall a variable, A = W² fixed) at
   σ_c = 10⁻⁵ E* with Hertz contacts, by L-BFGS in the affine variables (x/L, y, z, L: a
   change of L moves every sphere with the wall) to residual 10⁻², then Newton;
4. unload (under a stress target, a copy of the loaded bed) to σ_J = 10⁻⁷ E* in
   ``UNLOAD_STEPS`` continuation step (where a step finds no force balance, again from the
   loaded bed with twice the steps, ≤ ``UNLOAD_RETRIES`` times); the gap there, L_J,
   defines the strain of the bed, ε = 1 − L/L_J (for a simple-cubic bed L_J = 2 N R and
   this is the lattice's strain).
   With ``jamming="skip"`` (stress targets only) there is no L_J and no ε;
5. loading: geometric stress steps (ratio ≤ 1.6) to the target σ, or strain steps (each
   scaling x affinely to the new gap, U minimised at that fixed gap) to the target ε; a
   strain step that leaves the bed without load (a rearrangement at the fixed gap opened
   it) sends the bed back to 3 and 4 from that arrangement, ≤ ``REJAMS`` times.

Each step of 3–5 starts from the tangent prediction of the previous converged state
(stress steps) and is damped Newton on the sparse Hessian of H (exact stiffness, SuperLU
with a minimum-degree ordering, or above ``CG_UNKNOWNS`` unknowns inexact steps by
Jacobi-preconditioned CG, Levenberg shift, Armijo backtracking on H); where Newton
fails or stalls, L-BFGS (numpy two-loop recursion on the flat arrays, Verlet list from
``scipy.spatial.cKDTree``, periodic in y, z) relaxes to residual 10⁻³ (then 10⁻⁶) and
Newton finishes. Intermediate steps stop at residual 10⁻⁵; the result is in force balance
to ``force_tol`` × ⟨f⟩ and, under a stress target, the wall stress equals σ to
``force_tol`` relative.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from analysis.contact import reduced_modulus
from analysis.geometry.io import write_data
from analysis.geometry.packing import Packing
from analysis.linalg import pcg
from analysis.materials import STAINLESS_304, Material
from analysis.validation import ParameterError, finite, integer_at_least, positive

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Fewest spheres accepted.
MIN_SPHERES = 20
#: σ_J/E*: the wall stress at which the bed is jammed and L_J measured.
JAMMING_STRESS_RATIO = 1e-7
#: σ/E* of the consolidation of the compressed start (then unloaded to σ_J).
CONSOLIDATION_STRESS_RATIO = 1e-5
#: Bounds of the target wall stress, as multiples of E*.
STRESS_RANGE = (1e-7, 1e-2)
#: Bounds of the target strain ε = 1 − L/L_J.
STRAIN_RANGE = (1e-5, 0.1)
#: A contact bears load when its force exceeds this fraction of the mean contact force.
LOAD_BEARING = 1e-6
#: Fewer load-bearing contacts than this (walls included) make a particle a rattler (d + 1).
RATTLER_CONTACTS = 4
#: How the jamming gap is found (``PackingSpec.jamming``; the first is the default).
JAMMING_METHODS = ("unload", "skip")
#: Edges of the P(f/⟨f⟩) histogram (the last bin also counts everything above it).
FORCE_BINS = np.linspace(0.0, 4.0, 17)

#: φ of the box that sets the lateral width W from the aspect ratio (the estimate of L/W).
_PHI_INIT = 0.7


def _in_range(name: str, value: float, low: float, high: float, unit: str = "") -> float:
    x = finite(name, value)
    if not low <= x <= high:
        u = f" {unit}" if unit else ""
        raise ParameterError(f"{name} must lie in [{low:g}, {high:g}]{u}, got {x!r}")
    return x


@dataclass(frozen=True)
class PackingSpec:
    """What to generate (SI units); exactly one of ``stress`` and ``strain`` is given.

    Attributes:
        n: number of spheres, in [20, 100000] (below 10² only for tests: the lateral width
            must exceed 2(2 R_max + 0.2 R̄), checked when generating).
        seed: seed of ``numpy.random.default_rng``, an integer ≥ 0.
        radius: number-mean reference radius R̄ [m], > 0.
        polydispersity: p, radii uniform in R̄ (1 ± p) (per species), in [0, 0.5); 0 is
            monodisperse.
        size_ratio: r = R_l/R_s of a 50:50 (by number) bidisperse bed, in (1, 3], or None.
        stress: target wall stress σ [Pa], in [1e-7, 1e-2] × E*.
        strain: target strain ε = 1 − L/L_J, in [1e-5, 0.1].
        aspect: L/W, gap over lateral width (estimated at jamming), in [0.25, 8].
        material: particle (and ``same`` wall) material.
        force_tol: force-balance tolerance, max_i |F_i|/⟨f⟩, in [1e-12, 1e-3].
        jamming: how the jamming gap L_J is found, one of ``JAMMING_METHODS``: ``"unload"``
            (a copy of the bed unloaded to σ_J; defines ε) or ``"skip"`` (no L_J: the
            jamming gap and ε are NaN; stress targets only). The unloading creeps through
            rearrangements and dominates large beds (n = 3000: 249 s of 409 s).
    """

    n: int
    seed: int
    radius: float = 1e-3
    polydispersity: float = 0.1
    size_ratio: float | None = None
    stress: float | None = None
    strain: float | None = None
    aspect: float = 1.0
    material: Material = STAINLESS_304
    force_tol: float = 1e-9
    jamming: str = JAMMING_METHODS[0]

    def __post_init__(self) -> None:
        n = integer_at_least("n", self.n, MIN_SPHERES)
        if n > 100000:
            raise ParameterError(f"n must lie in [{MIN_SPHERES}, 100000], got {n}")
        integer_at_least("seed", self.seed, 0)
        positive("radius", self.radius, "m")
        p = _in_range("polydispersity", self.polydispersity, 0.0, 0.5)
        if p == 0.5:
            raise ParameterError("polydispersity must lie in [0, 0.5), got 0.5")
        if self.size_ratio is not None:
            r = finite("size_ratio", self.size_ratio)
            if not 1.0 < r <= 3.0:
                raise ParameterError(f"size_ratio must lie in (1, 3] or be None, got {r!r}")
        if (self.stress is None) == (self.strain is None):
            raise ParameterError("give exactly one of stress (Pa) and strain (-)")
        e_red = self.contact_modulus
        if self.stress is not None:
            low, high = (f * e_red for f in STRESS_RANGE)
            _in_range("stress", self.stress, low, high, "Pa (1e-7 to 1e-2 E*)")
        if self.strain is not None:
            _in_range("strain", self.strain, *STRAIN_RANGE)
        _in_range("aspect", self.aspect, 0.25, 8.0)
        _in_range("force_tol", self.force_tol, 1e-12, 1e-3)
        if self.jamming not in JAMMING_METHODS:
            raise ParameterError(f"jamming must be one of {JAMMING_METHODS}, got {self.jamming!r}")
        if self.jamming == "skip" and self.strain is not None:
            raise ParameterError("a strain target needs the jamming gap: jamming='unload'")

    @property
    def contact_modulus(self) -> float:
        """E* [Pa]: Eq 5 for two bodies of the material (sphere–sphere and ``same`` wall)."""
        m = self.material
        e, nu = m.youngs_modulus, m.poisson_ratio
        return float(reduced_modulus(e, nu, e, nu))


@dataclass(frozen=True)
class PackingStats:
    """Structure and forces of a packing (SI units).

    Attributes:
        n: number of spheres.
        packing_fraction: φ = Σ (4/3)π R³/(L A) (no correction for overlap lenses).
        coordination: Z = (2 N_pp + N_pw)/N_nr over the non-rattlers: load-bearing
            sphere–sphere contacts N_pp and wall contacts N_pw between non-rattlers.
        coordination_all: the same over all spheres and all load-bearing contacts.
        rattler_fraction: rattlers/n; a rattler has fewer than 4 load-bearing contacts
            (walls count), removed iteratively with its contacts until none is left.
        n_contacts: load-bearing sphere–sphere contacts (all spheres).
        n_wall_contacts: load-bearing wall contacts (cold, hot).
        force_mean: ⟨f⟩ [N] over the load-bearing sphere–sphere contacts.
        force_std: their standard deviation [N].
        force_bins: edges of the f/⟨f⟩ histogram.
        force_pdf: P(f/⟨f⟩), a probability density on ``force_bins`` (the last bin holds
            everything ≥ its lower edge).
        overlap_mean: ⟨γ/R*⟩ over the load-bearing sphere–sphere contacts.
        wall_stress: (F_cold + F_hot)/(2A) [Pa], F the x force on each wall.
        wall_stress_cold: F_cold/A [Pa].
        wall_stress_hot: F_hot/A [Pa].
        lateral_stress: (σ_yy + σ_zz)/2 [Pa] from the contact virial σ_ab = Σ f r n_a n_b/V.
        gap: L [m].
        width: W (lateral box size, y and z) [m].
        force_residual: max_i |F_i|/⟨f⟩, the force balance of the worst sphere.
    """

    n: int
    packing_fraction: float
    coordination: float
    coordination_all: float
    rattler_fraction: float
    n_contacts: int
    n_wall_contacts: tuple[int, int]
    force_mean: float
    force_std: float
    force_bins: tuple[float, ...]
    force_pdf: tuple[float, ...]
    overlap_mean: float
    wall_stress: float
    wall_stress_cold: float
    wall_stress_hot: float
    lateral_stress: float
    gap: float
    width: float
    force_residual: float

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values (tuples become lists)."""
        d = asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


@dataclass(frozen=True, eq=False)
class GeneratedPacking:
    """A generated packing, its statistics and how it was made.

    Attributes:
        packing: the isothermal state at T_ref (positions in force balance, radii R_ref).
        stats: its ``PackingStats``.
        spec: the request.
        jamming_gap: L_J [m], the gap at σ_J = 10⁻⁷ E* (NaN if ``spec.jamming`` is "skip").
        steps: L-BFGS iterations and Newton steps used (compression, consolidation,
            loading and the unloading to σ_J that succeeded; the Newton steps of the runs
            that converged: a Newton run that gave up, a failed unloading and a strain
            pass that unjammed are not counted).
        unload_steps: the stress steps of that unloading (``UNLOAD_STEPS``, doubled after
            each unloading that found no force balance; 0 with ``jamming="skip"``).
        rejams: times the bed of a strain target unjammed at a fixed gap and was
            consolidated at σ_c and unloaded again (its L_J is the final arrangement's).
    """

    packing: Packing
    stats: PackingStats
    spec: PackingSpec
    jamming_gap: float
    steps: tuple[int, int] = field(default=(0, 0))
    unload_steps: int = 0
    rejams: int = 0

    @property
    def strain(self) -> float:
        """ε = 1 − L/L_J (NaN without L_J)."""
        return 1.0 - self.packing.gap / self.jamming_gap

    def to_dict(self) -> dict[str, Any]:
        """Statistics plus the request, the jamming gap and the strain."""
        s = self.spec
        return {
            **self.stats.to_dict(),
            "seed": s.seed,
            "radius_m": s.radius,
            "polydispersity": s.polydispersity,
            "size_ratio": s.size_ratio,
            "target_stress_Pa": s.stress,
            "target_strain": s.strain,
            "material": s.material.name,
            "jamming": s.jamming,
            "jamming_gap_m": self.jamming_gap,
            "strain": self.strain,
            "lbfgs_steps": self.steps[0],
            "newton_steps": self.steps[1],
            "unload_steps": self.unload_steps,
            "rejams": self.rejams,
        }


# --------------------------------------------------------------------------- mechanics


@dataclass(frozen=True, eq=False)
class _Bed:
    """Radii, contact modulus and force law: everything but the centres and the box.

    The law f = (4/3) E* √R* γ^p γ₀^{3/2 − p} is Hertz for p = 3/2 (the default; γ₀ then
    drops out); p < 3/2 are the softer laws of the start (p = 1 harmonic).
    """

    radii: FloatArray
    e_red: float
    exponent: float = 1.5
    overlap_scale: float = 1.0

    def pairs(self, x: FloatArray, gap: float, width: float, reach: float) -> IntArray:
        """Sphere pairs (i < j, sorted) with centre distance < R_i + R_j + reach."""
        r_max = float(self.radii.max())
        cut = 2.0 * r_max + reach
        span = gap + 2.0 * (r_max + cut)
        pts = np.empty_like(x)
        pts[:, 0] = np.clip(x[:, 0] + r_max + cut, 0.0, span)
        pts[:, 1:] = _wrap(x, width)[:, 1:]
        tree = cKDTree(pts, boxsize=[2.0 * span + cut, width, width])
        ij = tree.query_pairs(cut, output_type="ndarray").astype(np.int64).reshape(-1, 2)
        ij = np.sort(ij, axis=1)
        ij = ij[np.lexsort((ij[:, 1], ij[:, 0]))]
        d = _separation(x, ij, width)
        near = np.linalg.norm(d, axis=1) < self.radii[ij[:, 0]] + self.radii[ij[:, 1]] + reach
        return ij[near]

    def contacts(self, x: FloatArray, gap: float, width: float, ij: IntArray) -> _Contacts:
        """Overlapping pairs of ``ij`` and the wall contacts at x = 0 and x = ``gap``."""
        d = _separation(x, ij, width)
        r = np.linalg.norm(d, axis=1)
        gamma = self.radii[ij[:, 0]] + self.radii[ij[:, 1]] - r
        on = gamma > 0.0
        ij, d, r, gamma = ij[on], d[on], r[on], gamma[on]
        ri, rj = self.radii[ij[:, 0]], self.radii[ij[:, 1]]
        g_lo = self.radii - x[:, 0]
        g_hi = self.radii + x[:, 0] - gap
        lo, hi = np.flatnonzero(g_lo > 0.0), np.flatnonzero(g_hi > 0.0)
        return _Contacts(
            self.e_red,
            x,
            gap,
            ij,
            d,
            r,
            gamma,
            ri * rj / (ri + rj),
            lo,
            hi,
            g_lo[lo],
            g_hi[hi],
            self.radii[lo],
            self.radii[hi],
            self.exponent,
            self.overlap_scale,
        )


def _separation(x: FloatArray, ij: IntArray, width: float) -> FloatArray:
    """Minimum-image x_j − x_i (periodic in y and z)."""
    d = x[ij[:, 1]] - x[ij[:, 0]]
    d[:, 1:] -= width * np.rint(d[:, 1:] / width)
    return d


def _wrap(x: FloatArray, width: float) -> FloatArray:
    """y and z wrapped into [0, W)."""
    out = x.copy()
    out[:, 1:] = np.mod(out[:, 1:], width)
    out[:, 1:][out[:, 1:] >= width] = 0.0
    return out


def _law(
    e_red: float, r_red: FloatArray, gamma: FloatArray, p: float, g0: float
) -> tuple[FloatArray, FloatArray]:
    """f = (4/3) E* √R* γ^p γ₀^{3/2 − p} and k = df/dγ = p f/γ (γ > 0).

    For p = 3/2 (Hertz, Eq 3): f = (4/3) E* √R* γ^{3/2}, k = 2 E* √R* γ^{1/2}.
    """
    if p == 1.5:
        sq = e_red * np.sqrt(r_red * gamma)
        return 4.0 / 3.0 * sq * gamma, 2.0 * sq
    f = 4.0 / 3.0 * e_red * np.sqrt(r_red) * gamma**p * g0 ** (1.5 - p)
    return f, p * f / gamma


@dataclass(frozen=True, eq=False)
class _Contacts:
    """The contacts of one configuration, with Hertz forces f and stiffnesses k."""

    e_red: float
    x: FloatArray
    gap: float
    ij: IntArray
    d: FloatArray
    r: FloatArray
    gamma: FloatArray
    r_red: FloatArray
    lo: IntArray
    hi: IntArray
    g_lo: FloatArray
    g_hi: FloatArray
    r_lo: FloatArray
    r_hi: FloatArray
    exponent: float = 1.5
    overlap_scale: float = 1.0

    @cached_property
    def normals(self) -> FloatArray:
        """n = (x_j − x_i)/r."""
        return self.d / self.r[:, None]

    @cached_property
    def pair(self) -> tuple[FloatArray, FloatArray]:
        """(f, k) of the sphere pairs."""
        return _law(self.e_red, self.r_red, self.gamma, self.exponent, self.overlap_scale)

    @cached_property
    def cold(self) -> tuple[FloatArray, FloatArray]:
        """(f, k) of the cold-wall contacts."""
        return _law(self.e_red, self.r_lo, self.g_lo, self.exponent, self.overlap_scale)

    @cached_property
    def hot(self) -> tuple[FloatArray, FloatArray]:
        """(f, k) of the hot-wall contacts."""
        return _law(self.e_red, self.r_hi, self.g_hi, self.exponent, self.overlap_scale)

    def energy(self) -> float:
        """U = Σ f γ/(p + 1) over sphere pairs and wall contacts ((8/15) E* √R* γ^{5/2})."""
        u = sum(
            float(f[0] @ g)
            for f, g in ((self.pair, self.gamma), (self.cold, self.g_lo), (self.hot, self.g_hi))
        )
        return u / (self.exponent + 1.0)

    def mean_force(self) -> float:
        """⟨f⟩ over all contacts, walls included (0 if none)."""
        f = np.concatenate([self.pair[0], self.cold[0], self.hot[0]])
        return float(f.mean()) if f.size else 0.0

    def forces(self, n: int) -> FloatArray:
        """Net contact force on every sphere, shape (n, 3)."""
        fv = self.pair[0][:, None] * self.normals
        out = np.zeros((n, 3))
        for a in range(3):
            out[:, a] = np.bincount(self.ij[:, 1], fv[:, a], n) - np.bincount(
                self.ij[:, 0], fv[:, a], n
            )
        out[:, 0] += np.bincount(self.lo, self.cold[0], n) - np.bincount(self.hi, self.hot[0], n)
        return out

    def virial(self) -> FloatArray:
        """V σ_aa (a = x, y, z) = Σ_pairs f d_a²/r + (walls, x only) Σ f × lever arm.

        The lever arm is x_i at the cold wall and L − x_i at the hot wall, so that
        ℓ_a ∂U/∂ℓ_a = −V σ_aa for an affine stretch of the box length ℓ_a.
        """
        f = self.pair[0]
        s = np.sum((f / self.r)[:, None] * self.d**2, axis=0)
        s[0] += np.sum(self.cold[0] * self.x[self.lo, 0])
        s[0] += np.sum(self.hot[0] * (self.gap - self.x[self.hi, 0]))
        return s

    def hessian(self, n: int, wall_dof: bool) -> sp.csr_matrix:
        """Sparse Hessian of U in the centres (and the hot-wall position, last, if ``wall_dof``).

        Pair block K = k n nᵀ − (f/r)(I − n nᵀ) at (i, i), (j, j), −K at (i, j), (j, i);
        a wall adds k at (x_i, x_i); the hot wall X adds −k at (x_i, X), (X, x_i) and k at (X, X).
        """
        f, k = self.pair
        nv = self.normals
        nn = nv[:, :, None] * nv[:, None, :]
        K = k[:, None, None] * nn - (f / self.r)[:, None, None] * (np.eye(3)[None] - nn)
        i3 = 3 * self.ij[:, 0, None] + np.arange(3)[None]
        j3 = 3 * self.ij[:, 1, None] + np.arange(3)[None]
        rows, cols, vals = [], [], []
        for a, b, sign in ((i3, i3, 1.0), (j3, j3, 1.0), (i3, j3, -1.0), (j3, i3, -1.0)):
            rows.append(np.repeat(a, 3, axis=1).ravel())
            cols.append(np.tile(b, (1, 3)).ravel())
            vals.append(sign * K.ravel())
        k_hi = self.hot[1]
        rows += [3 * self.lo, 3 * self.hi]
        cols += [3 * self.lo, 3 * self.hi]
        vals += [self.cold[1], k_hi]
        size = 3 * n + int(wall_dof)
        if wall_dof:
            w = np.full(self.hi.size, 3 * n)
            rows += [3 * self.hi, w, np.array([3 * n])]
            cols += [w, 3 * self.hi, np.array([3 * n])]
            vals += [-k_hi, -k_hi, np.array([k_hi.sum()])]
        return sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), (size, size)
        )


@dataclass
class _State:
    """Centres and box (gap L, width W), the variables of a minimisation."""

    x: FloatArray
    gap: float
    width: float


class _Minimiser:
    """L-BFGS, then Newton, on U at a fixed box or on H = U + σ A L with the hot wall free.

    ``mode``: ``"fixed"`` (U at fixed L and W) or ``"wall"`` (H = U + σ A L, σ = ``stress``,
    the hot-wall position L a variable, W fixed).
    """

    def __init__(self, bed: _Bed, mode: str, stress: float, r_mean: float) -> None:
        self.bed, self.mode, self.stress, self.n = bed, mode, stress, bed.radii.size
        self.r_mean = r_mean
        self.skin = 0.2 * r_mean
        self.factor: spla.SuperLU | sp.csr_matrix | None = None

    def predict(self, s: _State, stress: float) -> None:
        """Tangent step of a converged wall state to ``stress``: δ = (K + μI)⁻¹ (−A Δσ e_L).

        Uses the last K + μI of ``newton`` (K at the state before its last step): its
        factorisation, or above ``CG_UNKNOWNS`` CG on it to ``PREDICT_RTOL``.
        """
        if self.factor is None or self.mode != "wall":
            return
        e = np.zeros(3 * self.n + 1)
        e[-1] = -(stress - self.stress) * s.width**2
        if isinstance(self.factor, spla.SuperLU):
            d = self.factor.solve(e)
        elif (d := pcg(self.factor, e, PREDICT_RTOL)[0]) is None:
            return
        big = float(np.abs(d).max()) / (LBFGS_MAX_MOVE * self.r_mean)
        if not np.isfinite(big):
            return
        d /= max(big, 1.0)
        s.x = _wrap(s.x + d[:-1].reshape(self.n, 3), s.width)
        s.gap += float(d[-1])

    def _contacts(self, s: _State, ij: IntArray | None = None) -> _Contacts:
        if ij is None:
            ij = self.bed.pairs(s.x, s.gap, s.width, self.skin)
        return self.bed.contacts(s.x, s.gap, s.width, ij)

    def _residual(self, s: _State, c: _Contacts) -> float:
        """max(max_i |F_i|/⟨f⟩, |F_hot/A − σ|/σ under a stress target)."""
        f_mean = c.mean_force()
        if f_mean <= 0.0:
            return math.inf
        res = float(np.abs(c.forces(self.n)).max()) / f_mean
        if self.mode == "wall":
            res = max(res, abs(float(c.hot[0].sum()) / s.width**2 - self.stress) / self.stress)
        return res

    def lbfgs(
        self, s: _State, f_scale: float, max_steps: int, tol: float, floor: float = -math.inf
    ) -> int:
        """Minimise U (or H) by L-BFGS until the residual is below ``tol`` (or U, H in units
        of f_scale R̄, is below ``floor``); returns iterations.

        Variables in units of R̄, H in units of f_scale R̄; with the hot wall free the
        variables are affine, (x L₀/L, y, z, L) with L₀ the gap at the start, so that ∂H/∂L
        at fixed scaled x is σA − F_hot − Σ F_x,i x_i/L and a change of L compresses the
        whole bed (not only the spheres at the wall). Each iteration evaluates H and
        its gradient once on the flat arrays (``_FlatEnergy``): the force on sphere j of a
        pair is f n (n from i to j), f = (4/3) E* √R* γ^{3/2}, U = (2/5) f γ per contact;
        the hot wall X adds σA − F_hot to the gradient (∂H/∂X). The search direction is the
        two-loop recursion of Nocedal (Numerical Optimization, Alg. 7.4) over the last
        ``LBFGS_MEMORY`` pairs, with H₀ = sᵀy/yᵀy; the step is capped at
        ``LBFGS_MAX_MOVE`` R̄ per coordinate and backtracked (halving) until the Armijo
        condition H(z + αp) ≤ H(z) + 10⁻⁴ α gᵀp holds — or, where H no longer resolves the
        decrease (|ΔH| ≤ 10⁻¹³ |H|), until the gradient norm falls. The neighbour list
        (reach R_i + R_j + 0.2 R̄) is rebuilt when a centre has moved by 0.1 R̄.
        """
        flat = _FlatEnergy(self, s, f_scale, affine=True)
        z = flat.pack(s)
        h, g, res = flat(z)
        mem_s: list[FloatArray] = []
        mem_y: list[FloatArray] = []
        steps = 0
        while res > tol and h > floor and steps < max_steps:
            steps += 1
            p = -_two_loop(g, mem_s, mem_y)
            slope = float(g @ p)
            if not slope < 0.0:
                mem_s.clear(), mem_y.clear()
                p, slope = -g, -float(g @ g)
            alpha = min(1.0, LBFGS_MAX_MOVE / float(np.abs(p).max()))
            gnorm = float(g @ g)
            for _ in range(40):
                z_new = z + alpha * p
                h_new, g_new, res_new = flat(z_new)
                if h_new <= h + 1e-4 * alpha * slope or (
                    abs(h_new - h) <= 1e-13 * abs(h) and float(g_new @ g_new) < gnorm
                ):
                    break
                alpha *= 0.5
            else:
                flat.store(z, s)  # the last iterate (an unjamming strain step goes on from it)
                raise RuntimeError(f"L-BFGS line search failed at residual {res:.3g}")
            sk, yk = z_new - z, g_new - g
            if float(sk @ yk) > 1e-12 * float(np.sqrt((sk @ sk) * (yk @ yk))):
                mem_s.append(sk), mem_y.append(yk)
                if len(mem_s) > LBFGS_MEMORY:
                    mem_s.pop(0), mem_y.pop(0)
            z, h, g, res = z_new, h_new, g_new, res_new
        flat.store(z, s)
        return steps

    def newton(self, s: _State, tol: float, max_steps: int) -> int:
        """Damped Newton on the sparse Hessian until the residual is below ``tol``.

        The step solves (K + μI) δ = F (F the forces and, with the hot wall free, F_hot − σA;
        K the Hessian of H, μ from 10⁻¹⁰ × mean diagonal up by 100× until δ is a descent
        direction, Fᵀδ > 0, at most ``LEVENBERG_TRIES`` shifts; sparse LU by ``_factor``, or
        above ``CG_UNKNOWNS`` unknowns Jacobi-preconditioned CG to |r| ≤ η|F| with
        η = min(``CG_FORCING``, residual), an inexact Newton step whose forcing falls with
        the residual, the shift also raised where CG meets non-positive curvature or its
        iteration limit), then is halved until H falls by the Armijo amount 10⁻⁴ α Fᵀδ — or,
        where H no longer resolves the change, until the residual falls. Returns the steps
        taken, or −1 if no step is accepted, if ``max_steps`` pass, or if ``NEWTON_STALL``
        steps pass without halving the best residual (the bed is rearranging: L-BFGS takes
        over).
        """
        n, wall, r0 = self.n, self.mode == "wall", self.r_mean
        area = s.width**2
        flat = _FlatEnergy(self, s, 1.0)
        z = s.x.ravel() / r0
        if wall:
            z = np.append(z, s.gap / r0)
        h, _, res = flat(z)
        best, stalled = res, 0
        for step in range(max_steps):
            if res < tol:
                s.x = _wrap(z[: 3 * n].reshape(n, 3) * r0, s.width)
                if wall:
                    s.gap = float(z[-1]) * r0
                return step
            t = _State(z[: 3 * n].reshape(n, 3) * r0, float(z[-1]) * r0 if wall else s.gap, s.width)
            c = self._contacts(t)
            H = c.hessian(n, wall)
            rhs = c.forces(n).ravel()
            if wall:
                rhs = np.append(rhs, float(c.hot[0].sum()) - self.stress * area)
            diag = H.diagonal()
            mu = 1e-10 * float(diag[diag > 0].mean())
            eye = sp.identity(H.shape[0], format="csr")
            by_cg = H.shape[0] > CG_UNKNOWNS
            for _ in range(LEVENBERG_TRIES):
                a = H + mu * eye
                if by_cg:
                    solver: spla.SuperLU | sp.csr_matrix | None = a.tocsr()
                    dx = pcg(solver, rhs, min(CG_FORCING, res))[0]
                else:
                    solver = _factor(a.tocsc())
                    dx = solver.solve(rhs) if solver is not None else None
                if dx is not None and float(rhs @ dx) > 0.0:
                    break
                mu *= 100.0
            else:
                return -1
            self.factor = solver
            decrease = 1e-4 * float(rhs @ dx) / r0
            alpha = 1.0
            for _ in range(30):
                z_new = z + alpha * dx / r0
                h_new, _, res_new = flat(z_new)
                if h_new <= h - alpha * decrease or (
                    abs(h_new - h) <= 1e-13 * abs(h) and res_new < res
                ):
                    break
                alpha *= 0.5
            else:
                return -1
            z, h, res = z_new, h_new, res_new
            best, stalled = (res, 0) if res < 0.5 * best else (best, stalled + 1)
            if stalled >= NEWTON_STALL:
                return -1
        return -1


#: Packing fraction of the random start, its compression step and the limits of the
#: compression: iterations per step and φ (the bed is jammed or near jamming).
PHI_START, COMPRESS_STEP, COMPRESS_ITERATIONS, PHI_MAX = 0.45, 0.01, 200, 0.7
#: U/(σ_c (2R̄)² R̄) below which the compression counts the overlaps as removed.
OVERLAP_FLOOR = 1e-20
#: L-BFGS history length and largest step per coordinate (units of R̄).
LBFGS_MEMORY, LBFGS_MAX_MOVE = 10, 0.05
#: Where Newton fails, L-BFGS relaxes to these residuals (max_i |F_i|/⟨f⟩) in turn, each
#: followed by Newton.
NEWTON_HANDOVER = (1e-3, 1e-6)
#: The consolidation at σ_c hands over from L-BFGS to Newton at this residual.
SOFT_HANDOVER = 1e-2
#: Residual of the intermediate continuation steps (the last step meets ``force_tol``).
STEP_TOL = 1e-5
#: Unknowns above which Newton's steps are solved by CG (SuperLU's fill grows as the
#: bed's 3D separators: 0.42 s at 9001 unknowns, 8.1 s at 30 001), its forcing cap, and
#: the tolerance of the tangent prediction's CG solve.
CG_UNKNOWNS, CG_FORCING, PREDICT_RTOL = 10_000, 1e-2, 1e-6
#: Levenberg shifts tried per Newton step (×100 each); Newton gives up after this many
#: steps without halving its best residual.
LEVENBERG_TRIES, NEWTON_STALL = 12, 10
#: Unloading steps (geometric) to σ_J, and how often an unloading that finds no force
#: balance starts again from the loaded bed with twice the steps; stress (or strain^{3/2})
#: ratio per continuation step; Newton steps per attempt; L-BFGS iteration limit.
UNLOAD_STEPS, UNLOAD_RETRIES = 1, 3
#: Times a strain target's bed that unjams at a fixed gap is consolidated and unloaded again.
REJAMS = 3
CONTINUATION_FACTOR = 1.6
NEWTON_STEPS = 40
MAX_LBFGS = 100_000
#: Further L-BFGS + Newton rounds of the consolidation where its L-BFGS stops at
#: ``MAX_LBFGS`` (n = 10⁴, seed 4 creeps past 100 000 iterations at σ_c, then Newton fails);
#: only the consolidation, whose failure has no fallback: a bed that settles without them
#: is the same bit for bit.
CONSOLIDATION_ROUNDS = 3


def _factor(a: sp.csc_matrix) -> spla.SuperLU | None:
    """Sparse LU of a symmetric matrix (SuperLU, minimum degree on Aᵀ + A, diagonal pivots
    preferred), or None if it is singular."""
    try:
        return spla.splu(
            a, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1, options={"SymmetricMode": True}
        )
    except RuntimeError:
        return None


def _two_loop(g: FloatArray, mem_s: list[FloatArray], mem_y: list[FloatArray]) -> FloatArray:
    """H g by the L-BFGS two-loop recursion (Nocedal & Wright Alg. 7.4), H₀ = sᵀy/yᵀy."""
    q = g.copy()
    rho = [1.0 / float(y @ s) for s, y in zip(mem_s, mem_y, strict=True)]
    a = []
    for s, y, r in zip(reversed(mem_s), reversed(mem_y), reversed(rho), strict=True):
        ai = r * float(s @ q)
        q -= ai * y
        a.append(ai)
    if mem_s:
        q *= float(mem_s[-1] @ mem_y[-1]) / float(mem_y[-1] @ mem_y[-1])
    for s, y, r, ai in zip(mem_s, mem_y, rho, reversed(a), strict=True):
        q += (ai - r * float(y @ q)) * s
    return q


class _FlatEnergy:
    """H (or U) and its gradient on the flat scaled variables z, with a Verlet list.

    Per list (rebuilt when a centre has moved 0.5 × skin): pairs (i, j), their fixed
    periodic image shifts, c = (4/3) E* √R* and the incidence matrix B (−1 at i, +1 at j),
    so that the contact forces on the spheres are Bᵀ (f n) in one sparse product.
    """

    def __init__(
        self, minimiser: _Minimiser, s: _State, f_scale: float, affine: bool = False
    ) -> None:
        self.m, self.width, self.gap0 = minimiser, s.width, s.gap
        self.f_scale = f_scale
        self.wall = minimiser.mode == "wall"
        self.affine = affine and self.wall
        bed = minimiser.bed
        self.c_wall = 4.0 / 3.0 * bed.e_red * np.sqrt(bed.radii)
        self._rebuild(s.x, s.gap)

    def _rebuild(self, x: FloatArray, gap: float) -> None:
        m, n = self.m, self.m.n
        radii = m.bed.radii
        ij = m.bed.pairs(x, gap, self.width, m.skin)
        i, j = ij[:, 0], ij[:, 1]
        d = x[j] - x[i]
        self.shift = np.zeros_like(d)
        self.shift[:, 1:] = -self.width * np.rint(d[:, 1:] / self.width)
        self.i, self.j, self.ref = i, j, x.copy()
        self.sum_r = radii[i] + radii[j]
        self.c_pair = 4.0 / 3.0 * m.bed.e_red * np.sqrt(radii[i] * radii[j] / self.sum_r)
        k = i.size
        self.incidence = sp.csr_matrix(
            (np.repeat([-1.0, 1.0], k), (np.tile(np.arange(k), 2), np.concatenate([i, j]))),
            (k, n),
        ).T.tocsr()

    def _power(self, gamma: FloatArray) -> FloatArray:
        """γ^p γ₀^{3/2 − p} (γ^{3/2} for Hertz)."""
        p = self.m.bed.exponent
        if p == 1.5:
            return gamma * np.sqrt(gamma)
        return gamma**p * self.m.bed.overlap_scale ** (1.5 - p)

    def __call__(self, z: FloatArray) -> tuple[float, FloatArray, float]:
        """(H/(f_scale R̄), ∂/∂z of it, residual)."""
        m, r0 = self.m, self.m.r_mean
        wall = self.wall
        x, gap = self.unpack(z)
        if float(np.abs(x - self.ref).max()) > 0.5 * m.skin:
            self._rebuild(x, gap)
        d = x[self.j] - x[self.i] + self.shift
        r = np.sqrt(np.einsum("ij,ij->i", d, d))
        gamma = np.maximum(self.sum_r - r, 0.0)
        f = self.c_pair * self._power(gamma)
        force = self.incidence @ ((f / r)[:, None] * d)
        radii = m.bed.radii
        g_lo = np.maximum(radii - x[:, 0], 0.0)
        g_hi = np.maximum(radii + x[:, 0] - gap, 0.0)
        f_lo, f_hi = self.c_wall * self._power(g_lo), self.c_wall * self._power(g_hi)
        u = 1.0 / (m.bed.exponent + 1.0)
        force[:, 0] += f_lo - f_hi
        h = u * (float(f @ gamma) + float(f_lo @ g_lo) + float(f_hi @ g_hi))
        n_on = np.count_nonzero(f) + np.count_nonzero(f_lo) + np.count_nonzero(f_hi)
        f_sum = float(f.sum() + f_lo.sum() + f_hi.sum())
        res = float(np.abs(force).max()) * n_on / f_sum if f_sum > 0.0 else 0.0
        grad = -force
        if wall:
            area = self.width**2
            f_wall = float(f_hi.sum())
            h += m.stress * area * gap
            dh_dgap = m.stress * area - f_wall
            if self.affine:
                dh_dgap -= float(force[:, 0] @ x[:, 0]) / gap
                grad[:, 0] *= gap / self.gap0
            grad = np.append(grad.ravel(), dh_dgap)
            res = max(res, abs(f_wall / area - m.stress) / m.stress)
        return h / (self.f_scale * r0), grad.ravel() / self.f_scale, res

    def pack(self, s: _State) -> FloatArray:
        """The flat variables z of a state (units of R̄; x/(L/L₀) in the affine variables)."""
        r0 = self.m.r_mean
        z = s.x.ravel() / r0
        if self.wall:
            if self.affine:
                z = (s.x * [self.gap0 / s.gap, 1.0, 1.0]).ravel() / r0
            z = np.append(z, s.gap / r0)
        return z

    def unpack(self, z: FloatArray) -> tuple[FloatArray, float]:
        """Centres and gap of the flat variables."""
        n, r0 = self.m.n, self.m.r_mean
        x = z[: 3 * n].reshape(n, 3) * r0
        if not self.wall:
            return x, self.gap0
        gap = float(z[-1]) * r0
        if self.affine:
            x[:, 0] *= gap / self.gap0
        return x, gap

    def store(self, z: FloatArray, s: _State) -> None:
        """Write the variables z into the state (y, z wrapped into [0, W))."""
        x, gap = self.unpack(z)
        s.x, s.gap = _wrap(x, s.width), gap


def _draw_radii(spec: PackingSpec, rng: np.random.Generator) -> FloatArray:
    """R̄ (1 + p u) or the bidisperse species R_s, R_l = r R_s, each spread by ±p."""
    base = np.full(spec.n, spec.radius)
    if spec.size_ratio is not None:
        r_small = 2.0 * spec.radius / (1.0 + spec.size_ratio)
        large = rng.permutation(spec.n) < spec.n // 2
        base = np.where(large, spec.size_ratio * r_small, r_small)
    return base * (1.0 + spec.polydispersity * rng.uniform(-1.0, 1.0, spec.n))


def _per_contact(stress: float, r_mean: float) -> float:
    """Force scale of one contact under ``stress``: σ (2R̄)²."""
    return stress * 4.0 * r_mean**2


def _settle(
    m: _Minimiser, state: _State, tol: float, stress: float | None = None, rounds: int = 0
) -> tuple[int, int]:
    """Force balance from a nearby state: Newton, else L-BFGS to the hand-over, then Newton.

    Returns (L-BFGS iterations, Newton steps); raises ``RuntimeError`` if neither converges.
    The L-BFGS force scale is σ (2R̄)² with σ = ``stress`` or the minimiser's wall stress.
    Where the last L-BFGS stopped at its iteration limit (the bed still creeping) and Newton
    failed after it, up to ``rounds`` more rounds of both are run before the error.
    """
    k = m.newton(state, tol, NEWTON_STEPS)
    sigma = m.stress if stress is None else stress
    iterations = done = 0
    for i, handover in enumerate((*NEWTON_HANDOVER, *(NEWTON_HANDOVER[-1],) * rounds)):
        if k >= 0:
            return iterations, k
        if i >= len(NEWTON_HANDOVER) and done < MAX_LBFGS:  # a further round, not creeping
            break
        done = m.lbfgs(state, _per_contact(sigma, m.r_mean), MAX_LBFGS, handover)
        iterations += done
        k = m.newton(state, tol, NEWTON_STEPS)
    if k < 0:
        raise RuntimeError(f"no force balance at {sigma:.3g} Pa ({m.mode} wall)")
    return iterations, k


def _continue(
    m: _Minimiser, state: _State, stresses: FloatArray, tol: float, last_tol: float
) -> tuple[_Minimiser, int, int]:
    """Wall-stress continuation from the converged state of ``m`` through ``stresses``.

    Each step starts from the tangent prediction (``_Minimiser.predict``) and is settled to
    ``tol`` (the last to ``last_tol``). Returns the last minimiser, L-BFGS iterations and
    Newton steps.
    """
    iterations = newton_steps = 0
    for i, sigma in enumerate(stresses):
        m.predict(state, float(sigma))
        m = _Minimiser(m.bed, "wall", float(sigma), m.r_mean)
        k, j = _settle(m, state, last_tol if i == len(stresses) - 1 else tol)
        iterations, newton_steps = iterations + k, newton_steps + j
    return m, iterations, newton_steps


def _consolidate(
    bed: _Bed, state: _State, sigma_c: float, r_mean: float
) -> tuple[_Minimiser, int, int]:
    """The consolidation at σ_c: L-BFGS on H in the affine variables to ``SOFT_HANDOVER``,
    then ``_settle`` to ``STEP_TOL`` with ``CONSOLIDATION_ROUNDS`` more rounds for a bed
    still creeping. Returns its minimiser, L-BFGS iterations and Newton steps."""
    m = _Minimiser(bed, "wall", sigma_c, r_mean)
    k = m.lbfgs(state, _per_contact(sigma_c, r_mean), MAX_LBFGS, SOFT_HANDOVER)
    i, j = _settle(m, state, STEP_TOL, rounds=CONSOLIDATION_ROUNDS)
    return m, k + i, j


def _unload(
    m: _Minimiser, state: _State, sigma_j: float, stress_target: bool
) -> tuple[_State, int, int, int]:
    """A copy of the converged wall state of ``m`` unloaded to σ_J (its gap is L_J).

    ``UNLOAD_STEPS`` geometric stress steps (``_continue``, each from the tangent
    prediction); where a step finds no force balance (near jamming L-BFGS can reach its
    iteration limit), the unloading starts again from the loaded state with twice the steps,
    at most ``UNLOAD_RETRIES`` times. Returns the unloaded copy, its number of steps and the
    L-BFGS iterations and Newton steps of the unloading that succeeded; raises
    ``RuntimeError`` naming the step counts tried if none does (and, for a
    ``stress_target`` bed, that ``jamming="skip"`` gives it without L_J).
    """
    tried = []
    for attempt in range(UNLOAD_RETRIES + 1):
        count = UNLOAD_STEPS * 2**attempt
        copy = _State(state.x.copy(), state.gap, state.width)
        try:
            _, k, j = _continue(
                m, copy, np.geomspace(m.stress, sigma_j, count + 1)[1:], STEP_TOL, STEP_TOL
            )
        except RuntimeError:
            tried.append(str(count))
            continue
        return copy, count, k, j
    hint = " (jamming='skip' gives the bed without it)" if stress_target else ""
    raise RuntimeError(
        f"no jamming gap: unloading to {sigma_j:.3g} Pa found no force balance in "
        f"{', '.join(tried)} steps{hint}"
    )


class _UnjammedStepError(Exception):
    """A fixed-gap strain step left the bed without load (a rearrangement opened it): the
    state holds the unjammed arrangement."""

    def __init__(self, strain: float) -> None:
        super().__init__(f"unjammed at strain {strain:.3g}")
        self.strain = strain


def _strain_steps(
    bed: _Bed, state: _State, strain: float, force_tol: float, r_mean: float
) -> tuple[int, int]:
    """From the jammed ``state`` (its gap is L_J) to ε = ``strain`` at fixed gaps.

    Geometric steps (ε ratio ≤ 1.6^{2/3}) from min(ε, 10⁻⁴) to ε, each scaling x affinely
    to L_J(1 − ε_k) and settling U at that gap (to ``STEP_TOL``, the last to
    ``force_tol``). Returns L-BFGS iterations and Newton steps; raises
    ``_UnjammedStepError`` (the state its last iterate) when a step leaves the bed's mean
    contact force below ``LOAD_BEARING`` × E* ε^{3/2} (2R̄)² (a rearrangement at the fixed
    gap opened the bed).
    """
    jamming_gap = state.gap
    low = min(strain, 1e-4)
    count = 1 + math.ceil(1.5 * math.log(strain / low) / math.log(CONTINUATION_FACTOR))
    fixed = _Minimiser(bed, "fixed", 0.0, r_mean)
    iterations = newton_steps = 0
    for eps in np.geomspace(low, strain, max(count, 1)):
        target = jamming_gap * (1.0 - float(eps))
        state.x[:, 0] *= target / state.gap
        state.gap = target
        sigma = bed.e_red * float(eps) ** 1.5
        floor = LOAD_BEARING * _per_contact(sigma, r_mean)
        try:
            k, j = _settle(fixed, state, force_tol if eps == strain else STEP_TOL, sigma)
        except RuntimeError:
            if fixed._contacts(state).mean_force() > floor:
                raise
            raise _UnjammedStepError(float(eps)) from None
        if fixed._contacts(state).mean_force() <= floor:
            raise _UnjammedStepError(float(eps))
        iterations, newton_steps = iterations + k, newton_steps + j
    return iterations, newton_steps


def _compress(bed: _Bed, state: _State, volume: float, f_scale: float, r_mean: float) -> int:
    """Overlap removal and affine compression of the random start in the fixed box.

    From φ = ``PHI_START``, U of harmonic contacts is minimised at the fixed gap (L-BFGS to
    no overlap), then x is scaled by φ/(φ + ``COMPRESS_STEP``) and the gap with it, until a
    step leaves overlaps or needs more than ``COMPRESS_ITERATIONS`` iterations (the bed is
    near jamming). Returns the L-BFGS iterations.
    """
    harmonic = dataclasses.replace(bed, exponent=1.0, overlap_scale=r_mean * 1e-3)
    fixed = _Minimiser(harmonic, "fixed", 0.0, r_mean)
    steps = 0
    while True:
        k = fixed.lbfgs(state, f_scale, COMPRESS_ITERATIONS, 0.0, OVERLAP_FLOOR)
        steps += k
        phi = volume / (state.gap * state.width**2)
        if k >= COMPRESS_ITERATIONS or phi > PHI_MAX:
            return steps
        gap = volume / ((phi + COMPRESS_STEP) * state.width**2)
        state.x[:, 0] *= gap / state.gap
        state.gap = gap


def generate_packing(spec: PackingSpec) -> GeneratedPacking:
    """A jammed random packing between the walls at the target stress or strain.

    The packing returned is in force balance (max_i |F_i| ≤ ``force_tol`` ⟨f⟩, checked on
    the returned positions); a stress target is met to ``force_tol`` relative. Raises
    ``RuntimeError`` if the minimisation does not converge.
    """
    rng = np.random.default_rng(spec.seed)
    radii = _draw_radii(spec, rng)
    volume = float(np.sum(4.0 / 3.0 * np.pi * radii**3))
    width = (volume / (spec.aspect * _PHI_INIT)) ** (1.0 / 3.0)
    if width <= 2.0 * (2.0 * radii.max() + 0.2 * spec.radius):
        raise ParameterError(
            f"n = {spec.n} gives a lateral width {width:.3g} m below 2(2 R_max + 0.2 R); "
            "use a larger n or a smaller aspect"
        )
    gap = volume / (PHI_START * width**2)
    x = rng.uniform(0.0, 1.0, (spec.n, 3)) * np.array([gap, width, width])
    bed = _Bed(radii, spec.contact_modulus)
    state = _State(_wrap(x, width), gap, width)
    r_mean = spec.radius
    sigma_c = CONSOLIDATION_STRESS_RATIO * bed.e_red
    steps = _compress(bed, state, volume, _per_contact(sigma_c, r_mean), r_mean)
    consolidate, k, newton_steps = _consolidate(bed, state, sigma_c, r_mean)
    steps += k
    sigma_j = JAMMING_STRESS_RATIO * bed.e_red
    result = state
    if spec.stress is not None:
        # from σ_c to the target stress (the jamming gap: a copy unloaded to σ_J, below)
        count = math.ceil(abs(math.log(spec.stress / sigma_c)) / math.log(CONTINUATION_FACTOR))
        loads = np.geomspace(sigma_c, spec.stress, max(count, 1) + 1)[1:]
        m, k, j = _continue(consolidate, state, loads, STEP_TOL, spec.force_tol)
        steps, newton_steps = steps + k, newton_steps + j
    else:
        m = consolidate
    jamming_gap, unload_steps, rejams = math.nan, 0, 0
    if spec.stress is not None and spec.jamming == "unload":
        # the loaded state is the result: a copy is unloaded
        unloaded, unload_steps, k, j = _unload(m, state, sigma_j, True)
        steps, newton_steps = steps + k, newton_steps + j
        jamming_gap = unloaded.gap
    while spec.stress is None:  # a strain target: unload, then the fixed-gap steps
        result, unload_steps, k, j = _unload(m, state, sigma_j, False)
        steps, newton_steps = steps + k, newton_steps + j
        jamming_gap = result.gap
        try:
            k, j = _strain_steps(bed, result, spec.strain, spec.force_tol, r_mean)
            steps, newton_steps = steps + k, newton_steps + j
            break
        except _UnjammedStepError as unjammed:
            if rejams == REJAMS:
                raise RuntimeError(
                    f"the bed unjams at a fixed gap (strain {unjammed.strain:.3g}) after "
                    f"{REJAMS} re-consolidations: its jamming gap does not hold it (a stress "
                    "target does not need the gap)"
                ) from None
        # the unjammed arrangement is consolidated at σ_c again, and unloaded for its L_J
        rejams += 1
        state = result
        m, k, j = _consolidate(bed, state, sigma_c, r_mean)
        steps, newton_steps = steps + k, newton_steps + j
    packing = Packing(
        positions=result.x,
        radii_ref=radii,
        types=np.ones(spec.n, dtype=np.int64),
        box_lo=(0.0, 0.0, 0.0),
        box_hi=(result.gap, result.width, result.width),
    )
    stats = packing_statistics(packing, spec.material)
    if not stats.force_residual <= spec.force_tol:
        raise RuntimeError(
            f"force residual {stats.force_residual:.3g} above force_tol {spec.force_tol:g}"
        )
    return GeneratedPacking(
        packing, stats, spec, jamming_gap, (steps, newton_steps), unload_steps, rejams
    )


def _rattlers(n: int, ij: IntArray, walls: IntArray) -> NDArray[np.bool_]:
    """Iteratively: a sphere with < 4 load-bearing contacts (walls count) is a rattler."""
    rattler = np.zeros(n, dtype=bool)
    while True:
        keep = ~(rattler[ij[:, 0]] | rattler[ij[:, 1]])
        z = np.bincount(ij[keep].ravel(), minlength=n) + np.bincount(walls, minlength=n)
        new = (z < RATTLER_CONTACTS) & ~rattler
        if not new.any():
            return rattler
        rattler |= new


def packing_statistics(packing: Packing, material: Material = STAINLESS_304) -> PackingStats:
    """``PackingStats`` of any packing with frictionless Hertz contacts of ``material``.

    Uses ``same`` walls at the x bounds and periodic y, z (as ``Packing.periodic``).
    """
    if packing.periodic != (False, True, True) or packing.lengths[1] != packing.lengths[2]:
        raise ParameterError("packing_statistics needs periodic y, z of equal width")
    e, nu = material.youngs_modulus, material.poisson_ratio
    width = float(packing.lengths[1])
    x = packing.positions - np.asarray(packing.box_lo)
    bed = _Bed(packing.radii_ref, float(reduced_modulus(e, nu, e, nu)))
    c = bed.contacts(x, packing.gap, width, bed.pairs(x, packing.gap, width, 0.0))
    n = packing.n
    f_pair, f_cold, f_hot = c.pair[0], c.cold[0], c.hot[0]
    f_all_mean = c.mean_force()
    residual = float(np.abs(c.forces(n)).max()) / f_all_mean
    threshold = LOAD_BEARING * f_all_mean
    bear = f_pair > threshold
    ij = c.ij[bear]
    lo, hi = c.lo[f_cold > threshold], c.hi[f_hot > threshold]
    walls = np.concatenate([lo, hi])
    rattler = _rattlers(n, ij, walls)
    keep = ~(rattler[ij[:, 0]] | rattler[ij[:, 1]])
    n_nr = int(np.count_nonzero(~rattler))
    z_nr = (2.0 * np.count_nonzero(keep) + np.count_nonzero(~rattler[walls])) / max(n_nr, 1)
    f = f_pair[bear]
    f_mean = float(f.mean())
    counts, _ = np.histogram(np.minimum(f / f_mean, FORCE_BINS[-1] - 1e-12), FORCE_BINS)
    pdf = counts / (f.size * np.diff(FORCE_BINS))
    area = packing.cross_section
    volume = area * packing.gap
    virial = c.virial()
    force_cold, force_hot = float(f_cold.sum()), float(f_hot.sum())
    return PackingStats(
        n=n,
        packing_fraction=float(np.sum(4.0 / 3.0 * np.pi * packing.radii_ref**3)) / volume,
        coordination=float(z_nr),
        coordination_all=(2.0 * ij.shape[0] + walls.size) / n,
        rattler_fraction=float(np.count_nonzero(rattler)) / n,
        n_contacts=int(ij.shape[0]),
        n_wall_contacts=(int(lo.size), int(hi.size)),
        force_mean=f_mean,
        force_std=float(f.std()),
        force_bins=tuple(float(b) for b in FORCE_BINS),
        force_pdf=tuple(float(p) for p in pdf),
        overlap_mean=float(np.mean(c.gamma[bear] / c.r_red[bear])),
        wall_stress=0.5 * (force_cold + force_hot) / area,
        wall_stress_cold=force_cold / area,
        wall_stress_hot=force_hot / area,
        lateral_stress=0.5 * float(virial[1] + virial[2]) / volume,
        gap=packing.gap,
        width=width,
        force_residual=residual,
    )


def write_packing(generated: GeneratedPacking, path: Path) -> Path:
    """Write the packing as a LAMMPS ``atom_style sphere`` data file (``write_data``)."""
    s = generated.spec
    title = (
        f"alphatilde random packing n={s.n} seed={s.seed} p={s.polydispersity!r} "
        f"size_ratio={s.size_ratio!r} stress={s.stress!r} strain={s.strain!r}"
    )
    return write_data(generated.packing, path, densities={1: s.material.density}, title=title)
