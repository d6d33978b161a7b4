"""Contact-network steady state of any packing between two walls (paper Eqs 1–9 in 3D).

Unknowns: particle centres x_m and temperatures T_m. Radii follow their own temperatures,
R_m = R_ref,m [1 + α_m (T_m − T_ref)] (Section 2.1, ``thermal_radius``). For every pair
contact (m, n, s) of the ``ContactNetwork`` (n possibly a periodic image, shift s):

    γ^{mn} = R_m + R_n − |x_n + s − x_m|                                   (Eq 6)
    F^{mn} = (4/3) E^{mn} (R^{mn})^{1/2} (γ^{mn})^{3/2},  γ > 0, else 0     (Eqs 3–5)
    Q^{mn} = H^{mn} (T_n − T_m),  H from a named conductance law             (Eqs 7–9)

and for a wall contact γ = R_m − d (d the centre-to-wall distance; the wall is a sphere of
infinite radius). The steady state satisfies, for every particle that is not a rattler,

    Σ_n F^{mn} n^{nm} + Σ_walls F^{mw} e^{mw} = 0                            (Eq 1)
    Σ_n H^{mn} (T_n − T_m) + Σ_walls H^{mw} (T_w − T_m) = 0                  (Eq 2)

with the walls as Dirichlet nodes at T1 (``box_lo[0]``) and T2 (``box_hi[0]``); the walls
are fixed, or the hot wall carries a dead load P = σA (``wall_stress``): its x h is one more
unknown and the mechanics minimises the enthalpy U + P h (F_hot = P at the state). Eq 2 is a
sparse graph Laplacian L T = b. Eq 1 is the stationarity of the Hertz energy
U = Σ (8/15) E^{mn} (R^{mn})^{1/2} γ^{5/2} at fixed radii; its Hessian (the stiffness on the
contact network) per contact is k_n n nᵀ − (F/d)(I − n nᵀ), k_n = dF/dγ.

Algorithm (see docs/network.md): mechanics/heat alternation. At fixed temperatures the
positions are found by minimising U: Newton steps with Armijo backtracking where the
stiffness is positive definite, trust-region steps where it is not, both judged on an
energy change formed without cancellation; at fixed geometry the temperatures by one
sparse solve of Eq 2 over the load-bearing particles; the two alternate (Anderson-mixed)
until both residuals are ≤ ``rtol`` (the plain alternation contracts by ≈ α ΔT/3 per
pass, as in the chain PMA). The heating path (quasi-static continuation or a sudden
start) is followed from the relaxed isothermal state at T_ref.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg import cho_factor, cho_solve
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import LinearOperator, SuperLU, eigsh, lobpcg, splu

from analysis.contact import (
    CONDUCTANCE_LAWS,
    NORMAL_LAWS,
    YIELD_ONSET_FACTOR,
    conductance,
    hertz_force,
    reduced_modulus,
    reduced_radius,
    thornton_energy,
    thornton_force,
    thornton_stiffness,
)
from analysis.geometry.io import read_data
from analysis.geometry.network import ContactNetwork
from analysis.geometry.packing import Packing
from analysis.linalg import dot, pcg
from analysis.materials import Material, thermal_radius
from analysis.models.pma import RIGID_WALL, WALL_MODELS, OverlapTooLargeError, Wall
from analysis.validation import (
    ParameterError,
    choice,
    expansion_factor,
    integer_at_least,
    positive,
    temperature,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

PATHS: tuple[str, ...] = ("quasi-static", "sudden")
LATERAL: tuple[str, ...] = ("free", "locked")

#: Default largest wall-temperature increment of the quasi-static path [K].
MAX_STEP_K = 25.0
#: Linear systems up to this size are solved directly (sparse LU, the stiffness with its
#: inertia at every Newton step); larger ones by conjugate gradients.
DIRECT_DOFS = 2000
#: Above this size an indefinite stiffness's Levenberg step (K + μI)⁻¹f is solved by
#: conjugate gradients (its shift judged by them) instead of the shifted sparse LUs, which
#: cost 0.5–0.8 s each at 9000 (docs/network.md "Large beds").
LEVENBERG_CG_DOFS = 6000
#: Quadruplings of the Levenberg shift μ tried before a step gives up (4⁴⁰ ≈ 10²⁴: from
#: 10⁻¹⁰ of K's mean diagonal to far past any eigenvalue of K).
SHIFT_TRIES = 40
#: Relative residual of each conjugate-gradient heat correction (Eq 2).
HEAT_RTOL = 1e-12
#: Bounds of the inexact-Newton forcing term: the linear solve of a Newton step reaches
#: |K δ − f| ≤ η |f| with η = min(NEWTON_ETA, force residual), floored at NEWTON_ETA_MIN.
NEWTON_ETA, NEWTON_ETA_MIN = 1e-3, 1e-13
#: Mechanics tolerance of an alternation pass relative to the previous pass's residual.
INNER_FACTOR = 1e-3


class WallOverlapError(ParameterError):
    """A particle overlaps a wall by its radius or more (its centre is on or past the wall)."""


class UnjammedError(RuntimeError):
    """No load path joins the walls: the packing carries no force between them.

    ``positions``: the centres [m] (n, 3) at which that was found (a relaxation's last
    iterate, or the packing as given), or None.
    """

    def __init__(self, message: str, positions: FloatArray | None = None) -> None:
        super().__init__(message)
        self.positions = None if positions is None else np.array(positions, dtype=float)


class NetworkConvergenceError(RuntimeError):
    """The network solver did not reach the requested residual (the message names it)."""


def hertz_stiffness(e_red: FloatArray, r_red: FloatArray, overlap: FloatArray) -> FloatArray:
    """k_n = dF/dγ = 2 E^{mn} (R^{mn})^{1/2} γ^{1/2} (derivative of Eq 3), zero for γ ≤ 0."""
    return 2.0 * e_red * np.sqrt(r_red) * np.sqrt(np.maximum(overlap, 0.0))


def hertz_energy(e_red: FloatArray, r_red: FloatArray, overlap: FloatArray) -> FloatArray:
    """U = (8/15) E^{mn} (R^{mn})^{1/2} γ^{5/2} (integral of Eq 3), zero for γ ≤ 0."""
    return 8.0 / 15.0 * e_red * np.sqrt(r_red) * np.maximum(overlap, 0.0) ** 2.5


@dataclass(frozen=True)
class Rearrangement:
    """An event on the heating path: the branch ended (``rearrangements``' rule).

    ``t_cold_K``/``t_hot_K`` are the wall temperatures of the increment in which it
    happened; ``negative_modes`` is the number of negative stiffness eigenvalues met on
    the way from the natural start; ``displacement_m`` the largest displacement of a
    load-bearing particle over the increment and ``typical_m`` the median of that over
    the neighbouring increments (the smooth branch's motion). The path continues from the
    relaxed state.
    """

    t_cold_K: float
    t_hot_K: float
    negative_modes: int
    displacement_m: float
    typical_m: float


@dataclass(frozen=True)
class ContactChange:
    """Contacts that opened or closed in one increment of the path (no instability implied)."""

    t_cold_K: float
    t_hot_K: float
    opened: int
    closed: int


@dataclass(frozen=True, eq=False)
class NetworkResult:
    """Steady state of a packing between two walls (SI units, particle order of the packing).

    Contacts listed are the closed ones (γ > 0). Wall forces are the magnitudes of the x
    force on each wall; wall heats are positive from the hot to the cold wall.
    """

    ids: IntArray
    positions_m: FloatArray
    radii_m: FloatArray
    temperatures_K: FloatArray
    pairs: IntArray
    shifts_m: FloatArray
    overlaps_m: FloatArray
    forces_N: FloatArray
    conductances_W_K: FloatArray
    wall_particles: IntArray
    wall_sides: IntArray
    wall_overlaps_m: FloatArray
    wall_forces_N: FloatArray
    wall_conductances_W_K: FloatArray
    force_cold_N: float
    force_hot_N: float
    heat_cold_W: float
    heat_hot_W: float
    stress_Pa: FloatArray
    residuals: dict[str, float]
    rattlers: IntArray
    rearrangements: tuple[Rearrangement, ...]
    contact_changes: tuple[ContactChange, ...]
    relaxed_at_t_ref: bool
    relaxation_m: float
    min_eigenvalue_N_m: float
    path: str
    lateral: str
    t_cold_K: float
    t_hot_K: float
    t_ref_K: float
    increments: int
    iterations: int
    walls_m: tuple[float, float]  # x of the cold and the hot wall (moved under a wall_stress)

    @property
    def force_N(self) -> float:
        """Mean of the two wall forces [N]."""
        return 0.5 * (self.force_cold_N + self.force_hot_N)

    @property
    def heat_W(self) -> float:
        """Mean of the two wall heats [W]."""
        return 0.5 * (self.heat_cold_W + self.heat_hot_W)

    def to_dict(self) -> dict[str, Any]:
        """The issue's JSON keys (plus the contact count details, stress and path record)."""
        return {
            "force_cold_N": self.force_cold_N,
            "force_hot_N": self.force_hot_N,
            "force_N": self.force_N,
            "heat_cold_W": self.heat_cold_W,
            "heat_hot_W": self.heat_hot_W,
            "heat_W": self.heat_W,
            "temperatures_K": self.temperatures_K.tolist(),
            "positions_m": self.positions_m.tolist(),
            "radii_m": self.radii_m.tolist(),
            "ids": self.ids.tolist(),
            "n_contacts": int(self.pairs.shape[0]),
            "n_wall_contacts": int(self.wall_particles.size),
            "rattlers": self.rattlers.tolist(),
            "rearrangements": [
                {
                    "t_cold_K": e.t_cold_K,
                    "t_hot_K": e.t_hot_K,
                    "negative_modes": e.negative_modes,
                    "displacement_m": e.displacement_m,
                    "typical_m": e.typical_m,
                }
                for e in self.rearrangements
            ],
            "contact_changes": [
                {
                    "t_cold_K": c.t_cold_K,
                    "t_hot_K": c.t_hot_K,
                    "opened": c.opened,
                    "closed": c.closed,
                }
                for c in self.contact_changes
            ],
            "residuals": dict(self.residuals),
            "stress_Pa": self.stress_Pa.tolist(),
            "relaxed_at_t_ref": self.relaxed_at_t_ref,
            "relaxation_m": self.relaxation_m,
            "min_eigenvalue_N_m": self.min_eigenvalue_N_m,
            "path": self.path,
            "lateral": self.lateral,
            "increments": self.increments,
            "iterations": self.iterations,
            "walls_m": list(self.walls_m),
        }


@dataclass(frozen=True, eq=False)
class _Bed:
    """Per-particle material arrays and per-side wall properties of one solve."""

    packing: Packing
    e: FloatArray
    nu: FloatArray
    k: FloatArray
    alpha: FloatArray
    wall_e: FloatArray  # (2, n): modulus of the wall each particle would touch, per side
    wall_nu: FloatArray
    wall_k: FloatArray
    dims: IntArray  # mechanical degrees of freedom per particle: [0] or [0, 1, 2]
    law: str
    t_ref: float
    t_base: float  # temperatures are carried as offsets θ = T − t_base (T1)
    yield_pressure: FloatArray | None = None  # p_y per particle under ``thornton``, else None
    load: float | None = None  # the force P = σA [N] a dead-loaded hot wall carries, else None

    def radii(self, theta: FloatArray) -> FloatArray:
        """R = R_ref [1 + α (T − T_ref)] at T = t_base + θ (the one R(T) law)."""
        return thermal_radius(self.packing.radii_ref, self.alpha, theta, self.t_ref - self.t_base)


def type_materials(
    packing: Packing, materials: Material | Mapping[int, Material]
) -> list[Material]:
    """Material of each particle type present (``ParameterError`` for a missing type)."""
    if isinstance(materials, Material):
        return [materials] * (packing.n_types + 1)
    if not isinstance(materials, Mapping):
        raise ParameterError("materials must be a Material or a mapping type -> Material")
    missing = sorted(set(packing.types.tolist()) - set(materials))
    if missing:
        raise ParameterError(f"materials missing for particle types {missing}")
    if not all(isinstance(m, Material) for m in materials.values()):
        raise ParameterError("materials must map particle types to Material instances")
    return [materials.get(t, next(iter(materials.values()))) for t in range(packing.n_types + 1)]


def _bed(
    packing: Packing,
    materials: Material | Mapping[int, Material],
    wall: str | Wall,
    law: str,
    lateral: str,
    t_ref: float,
    t_base: float,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
) -> _Bed:
    by_type = type_materials(packing, materials)
    yield_pressure = None
    if normal_law == "thornton":  # the scalar σ_y, like every other property here
        sigma = np.array([m.yield_strength for m in by_type])[packing.types]
        yield_pressure = yield_pressure_factor * sigma
    prop = {
        name: np.array([getattr(m, name) for m in by_type])[packing.types]
        for name in ("youngs_modulus", "poisson_ratio", "conductivity", "expansion")
    }
    e, nu, k = prop["youngs_modulus"], prop["poisson_ratio"], prop["conductivity"]
    if isinstance(wall, Wall):
        w = np.array([[wall.youngs_modulus], [wall.poisson_ratio], [wall.conductivity]])
        wall_e, wall_nu, wall_k = (np.broadcast_to(v, (2, packing.n)) for v in w)
    elif isinstance(wall, str) and choice("wall", wall, WALL_MODELS) == "rigid":
        wall_e = np.full((2, packing.n), RIGID_WALL.youngs_modulus)
        wall_nu = np.full((2, packing.n), RIGID_WALL.poisson_ratio)
        wall_k = np.full((2, packing.n), RIGID_WALL.conductivity)
    elif isinstance(wall, str):  # "same": a wall of the adjacent particle's material
        wall_e, wall_nu, wall_k = (np.broadcast_to(v, (2, packing.n)) for v in (e, nu, k))
    else:
        raise ParameterError(f"wall must be one of {', '.join(WALL_MODELS)} or a Wall")
    return _Bed(
        packing,
        e,
        nu,
        k,
        prop["expansion"],
        wall_e,
        wall_nu,
        wall_k,
        np.array([0] if lateral == "locked" else [0, 1, 2]),
        law,
        t_ref,
        t_base,
        yield_pressure,
    )


@dataclass(frozen=True, eq=False)
class _Contacts:
    """Forces, stiffnesses and conductances of every network contact at one state."""

    gamma: FloatArray
    force: FloatArray
    kn: FloatArray
    normal: FloatArray
    dist: FloatArray
    e_red: FloatArray
    r_red: FloatArray
    w_gamma: FloatArray
    w_force: FloatArray
    w_kn: FloatArray
    w_e_red: FloatArray
    w_r: FloatArray
    p_y: FloatArray | None = None  # limiting pressures under ``thornton``
    w_p_y: FloatArray | None = None


def _normal(
    e_red: FloatArray, r_red: FloatArray, gamma: FloatArray, p_y: FloatArray | None
) -> tuple[FloatArray, FloatArray]:
    """(F, dF/dγ): Hertz (Eq 3) without limiting pressures, else ``thornton``."""
    if p_y is None:
        return hertz_force(e_red, r_red, gamma), hertz_stiffness(e_red, r_red, gamma)
    return thornton_force(e_red, r_red, gamma, p_y), thornton_stiffness(e_red, r_red, gamma, p_y)


def _contacts(bed: _Bed, net: ContactNetwork, x: FloatArray, r: FloatArray) -> _Contacts:
    """Eqs 3–6 on every pair and wall contact of ``net`` at centres x and radii r."""
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    b = net.branches(x)
    dist = np.sqrt(np.einsum("ij,ij->i", b, b))
    gamma = r[i] + r[j] - dist
    e_red = reduced_modulus(bed.e[i], bed.nu[i], bed.e[j], bed.nu[j])
    r_red = reduced_radius(r[i], r[j])
    wp, ws = net.wall_particles, net.wall_sides
    w_gamma = r[wp] - net.wall_distances(x)
    w_e_red = reduced_modulus(bed.e[wp], bed.nu[wp], bed.wall_e[ws, wp], bed.wall_nu[ws, wp])
    # a pair yields with the weaker body, a wall contact with its particle (as the PMA)
    p_y = w_p_y = None
    if bed.yield_pressure is not None:
        p_y = np.minimum(bed.yield_pressure[i], bed.yield_pressure[j])
        w_p_y = bed.yield_pressure[wp]
    force, kn = _normal(e_red, r_red, gamma, p_y)
    w_force, w_kn = _normal(w_e_red, r[wp], w_gamma, w_p_y)
    return _Contacts(
        gamma,
        force,
        kn,
        b / dist[:, None],
        dist,
        e_red,
        r_red,
        w_gamma,
        w_force,
        w_kn,
        w_e_red,
        r[wp],
        p_y,
        w_p_y,
    )


def _net_force(net: ContactNetwork, c: _Contacts) -> FloatArray:
    """Σ of contact forces on every particle (Eq 1), shape (n, 3) [N]."""
    f = np.zeros((net.n, 3))
    pair = c.force[:, None] * c.normal  # force on j; −pair on i
    wall = np.where(net.wall_sides == 0, 1.0, -1.0) * c.w_force  # cold pushes +x
    for a in range(3):
        f[:, a] = np.bincount(net.pairs[:, 1], pair[:, a], net.n) - np.bincount(
            net.pairs[:, 0], pair[:, a], net.n
        )
    f[:, 0] += np.bincount(net.wall_particles, wall, net.n)
    return f


def _pair_blocks(bed: _Bed, c: _Contacts) -> FloatArray:
    """K_c = k_n n nᵀ − (F/d)(I − n nᵀ) of every pair over the ``bed.dims`` coordinates."""
    d = bed.dims
    nn = c.normal[:, d, None] * c.normal[:, None, d]
    return c.kn[:, None, None] * nn - (c.force / c.dist)[:, None, None] * (np.eye(d.size) - nn)


def _stiffness_diagonal(bed: _Bed, net: ContactNetwork, c: _Contacts) -> FloatArray:
    """The diagonal of ``_stiffness`` without assembling it."""
    nd = bed.dims.size
    diag = np.einsum("caa->ca", _pair_blocks(bed, c))
    out = np.zeros((net.n, nd))
    for a in range(nd):
        out[:, a] = np.bincount(net.pairs[:, 0], diag[:, a], net.n) + np.bincount(
            net.pairs[:, 1], diag[:, a], net.n
        )
    out[:, 0] += np.bincount(net.wall_particles, c.w_kn, net.n)
    return out.ravel()


def _stiffness(
    bed: _Bed, net: ContactNetwork, c: _Contacts, dense: bool = False
) -> sp.csc_matrix | FloatArray:
    """Hessian of the Hertz energy over the ``bed.dims`` coordinates of every particle.

    Per pair, K_c = k_n n nᵀ − (F/d)(I − n nᵀ), entering +K_c at (i, i), (j, j) and −K_c at
    (i, j), (j, i); a flat wall adds k_n to the x–x entry of its particle. ``dense`` returns
    a dense array (summed by ``bincount``, no sparse conversion: for small systems).
    """
    nd = bed.dims.size
    block = _pair_blocks(bed, c)
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    ra = np.arange(nd)
    rows_i = (i[:, None, None] * nd + ra[None, :, None]) + 0 * ra[None, None, :]
    cols_i = (i[:, None, None] * nd + ra[None, None, :]) + 0 * ra[None, :, None]
    rows_j = rows_i + (j - i)[:, None, None] * nd
    cols_j = cols_i + (j - i)[:, None, None] * nd
    wall_dof = net.wall_particles * nd
    rows = np.concatenate([a.ravel() for a in (rows_i, rows_j, rows_i, rows_j)] + [wall_dof])
    cols = np.concatenate([a.ravel() for a in (cols_i, cols_j, cols_j, cols_i)] + [wall_dof])
    vals = np.concatenate([block.ravel(), block.ravel(), -block.ravel(), -block.ravel(), c.w_kn])
    size = net.n * nd
    if dense:
        return np.bincount(rows * size + cols, vals, size * size).reshape(size, size)
    return sp.csc_matrix((vals, (rows, cols)), shape=(size, size))


def _conductances(
    bed: _Bed, net: ContactNetwork, c: _Contacts, r: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """H of every pair and wall contact under ``bed.law`` (Eqs 7–9; walls have R = ∞)."""
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    wp, ws = net.wall_particles, net.wall_sides
    h = conductance(bed.law, bed.k[i], bed.k[j], r[i], r[j], np.maximum(c.gamma, 0.0))
    hw = conductance(
        bed.law, bed.wall_k[ws, wp], bed.k[wp], np.inf, r[wp], np.maximum(c.w_gamma, 0.0)
    )
    return np.where(c.gamma > 0.0, h, 0.0), np.where(c.w_gamma > 0.0, hw, 0.0)


def _connected(net: ContactNetwork, c: _Contacts) -> tuple[BoolArray, bool]:
    """(particles joined to a wall by closed contacts, whether one cluster joins both walls)."""
    return _wall_clusters(net, c.gamma > 0.0, c.w_gamma > 0.0)


def _load_bearing(
    net: ContactNetwork, c: _Contacts, joined: BoolArray, least: int
) -> tuple[BoolArray, bool]:
    """(the load-bearing particles, whether they join both walls).

    A frictionless sphere in equilibrium carries load only through at least d + 1 closed
    contacts (walls included; d the dimensions it moves in): with fewer, balance needs every
    one of its contact forces to vanish, so in the exact state its overlaps are zero and so
    are its conductances (Eqs 7–9). The load-bearing set is what remains of the particles
    joined to a wall after those with fewer than ``least`` closed contacts among the
    remaining ones are removed, repeatedly, and of those the clusters still joined to a wall.
    """
    closed, wall_closed = c.gamma > 0.0, c.w_gamma > 0.0
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    alive = joined.copy()
    while True:
        on = closed & alive[i] & alive[j]
        count = np.bincount(i[on], minlength=net.n) + np.bincount(j[on], minlength=net.n)
        count += np.bincount(net.wall_particles[wall_closed], minlength=net.n)
        drop = alive & (count < least)
        if not drop.any():
            break
        alive &= ~drop
    core, spans = _wall_clusters(
        net, closed & alive[i] & alive[j], wall_closed & alive[net.wall_particles]
    )
    return core & alive, spans


def _core_conductances(
    bed: _Bed, net: ContactNetwork, c: _Contacts, r: FloatArray, core: BoolArray
) -> tuple[FloatArray, FloatArray]:
    """``_conductances`` with every contact of a particle outside ``core`` (a rattler) open
    to heat: its exact overlaps are zero (``_load_bearing``)."""
    h, hw = _conductances(bed, net, c, r)
    pair_on = core[net.pairs[:, 0]] & core[net.pairs[:, 1]]
    return np.where(pair_on, h, 0.0), np.where(core[net.wall_particles], hw, 0.0)


def _wall_clusters(
    net: ContactNetwork, closed: BoolArray, wall_closed: BoolArray
) -> tuple[BoolArray, bool]:
    """Connected components of the closed contacts with the two walls as nodes n, n + 1."""
    n = net.n
    rows = np.concatenate((net.pairs[closed, 0], net.wall_particles[wall_closed]))
    cols = np.concatenate((net.pairs[closed, 1], n + net.wall_sides[wall_closed]))
    graph = sp.coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n + 2, n + 2))
    _, label = connected_components(graph, directed=False)
    wall_labels = label[n:]
    joined = np.isin(label[:n], wall_labels)
    return joined, bool(wall_labels[0] == wall_labels[1])


def load_path(packing: Packing) -> BoolArray:
    """Particles joined to a wall by closed contacts (γ > 0, Eq 6) in the packing as given
    (positions, R_ref): the isothermal state at T_ref the heating path starts from.

    Raises ``WallOverlapError`` for a centre on or past a wall and ``UnjammedError`` when no
    cluster of closed contacts joins the cold and the hot wall (no load path).
    """
    _check_wall_gap(packing, packing.positions)
    net = ContactNetwork.build(packing)
    pair, wall = net.overlaps(packing.positions, packing.radii_ref)
    joined, spans = _wall_clusters(net, pair > 0.0, wall > 0.0)
    if not spans:
        raise UnjammedError(
            f"no cluster of touching particles joins the cold and the hot wall "
            f"({int(np.count_nonzero(joined))} of {packing.n} particles touch a wall through "
            "closed contacts): the packing has no load path between the walls (unjammed); "
            "compress it or enlarge the particles",
            packing.positions,
        )
    return joined


def _check_wall_gap(packing: Packing, x: FloatArray) -> None:
    """``WallOverlapError`` when a centre lies on or past a wall (overlap ≥ its radius)."""
    cold, hot = packing.walls
    wall_gap = np.minimum(x[:, 0] - cold, hot - x[:, 0])
    if np.any(wall_gap <= 0.0):
        k = int(np.argmin(wall_gap))
        raise WallOverlapError(
            f"particle {int(packing.ids[k])} overlaps a wall by its radius or more (centre at "
            f"x = {x[k, 0]!r} m, walls at {cold!r} and {hot!r} m)"
        )


def _heat(
    bed: _Bed,
    net: ContactNetwork,
    c: _Contacts,
    r: FloatArray,
    theta: FloatArray,
    theta_walls: tuple[float, float],
    joined: BoolArray,
) -> FloatArray:
    """Offsets θ = T − t_base from Eq 2 on the load-bearing particles ``joined``; others
    (rattlers) keep θ and conduct nothing.

    Eq 2 is linear, L θ = b, so it is solved as a correction: L δ = q, q the net heat into
    each free particle at the current θ (Jacobi-preconditioned conjugate gradients on the
    symmetric positive-definite graph Laplacian of the free particles, whose every cluster
    touches a Dirichlet wall node).
    """
    h, hw = _core_conductances(bed, net, c, r, joined)
    n = net.n
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    out = theta.copy()
    # a perfectly conducting wall contact (H = ∞) holds its particle at the wall temperature
    ideal = np.isinf(hw)
    pinned = np.zeros(n, bool)
    pinned[net.wall_particles[ideal]] = True
    out[net.wall_particles[ideal]] = np.asarray(theta_walls)[net.wall_sides[ideal]]
    both = net.wall_particles[ideal & (net.wall_sides == 0)]
    if np.any(np.isin(both, net.wall_particles[ideal & (net.wall_sides == 1)])):
        raise ParameterError(
            "a particle touches both perfectly conducting walls: its temperature is undefined; "
            "use a wall of finite conductivity"
        )
    free = np.flatnonzero(joined & ~pinned)
    if free.size == 0:
        return out
    finite_h = np.where(ideal, 0.0, hw)
    diag = (
        np.bincount(i, h, n) + np.bincount(j, h, n) + np.bincount(net.wall_particles, finite_h, n)
    )
    lap = sp.csr_matrix(
        (np.concatenate((-h, -h)), (np.concatenate((i, j)), np.concatenate((j, i)))), shape=(n, n)
    ) + sp.diags(diag)
    lap_free = lap[free][:, free].tocsr()
    q = _heat_flows(net, h, hw, out, theta_walls)[0][free]
    delta = pcg(lap_free, q, HEAT_RTOL)[0] if free.size > DIRECT_DOFS else None
    if delta is None:  # small (or CG stalled): a direct solve
        delta = splu(lap_free.tocsc()).solve(q)
    out[free] += delta
    return out


@dataclass
class _State:
    x: FloatArray
    theta: FloatArray  # T − t_base
    net: ContactNetwork
    net_x: FloatArray
    net_r: FloatArray
    net_margin: float  # the network holds every contact with γ > −net_margin at net_x, net_r
    net_hot: float  # ... and the hot wall at net_hot (``net.walls`` holds where it is now)
    peak_force: float = 0.0  # the largest mean contact force met so far [N]


#: A state to return to: positions, temperature offsets and the hot wall's x.
_Snapshot = tuple[FloatArray, FloatArray, float]


def _snapshot(state: _State) -> _Snapshot:
    return state.x.copy(), state.theta.copy(), state.net.walls[1]


def _restore(state: _State, snap: _Snapshot) -> None:
    state.x, state.theta = snap[0].copy(), snap[1].copy()
    _move_wall(state, snap[2])


def _move_wall(state: _State, hot: float) -> None:
    """The hot wall to x = ``hot`` (the network's contacts are kept; ``_network`` rebuilds
    them once the wall has moved by the skin)."""
    if hot != state.net.walls[1]:
        state.net = replace(state.net, walls=(state.net.walls[0], hot))


def _moved(state: _State) -> float:
    """The largest motion of a particle or the hot wall since the network was built [m]."""
    moved = np.max(np.linalg.norm(state.x - state.net_x, axis=1), initial=0.0)
    return max(float(moved), abs(state.net.walls[1] - state.net_hot))


def _network(bed: _Bed, state: _State, r: FloatArray, skin: float) -> ContactNetwork:
    """The state's contact network, rebuilt when motion or growth may have used up the skin."""
    moved = _moved(state)
    grown = np.max(np.abs(r - state.net_r), initial=0.0)
    if 2.0 * moved + 2.0 * grown > state.net_margin:
        _rebuild(bed, state, r, skin)
    return state.net


def _rebuild(bed: _Bed, state: _State, r: FloatArray, margin: float) -> None:
    walls = state.net.walls
    state.net = ContactNetwork.build(bed.packing, state.x, r, margin=margin, walls=walls)
    state.net_x, state.net_r, state.net_margin = state.x.copy(), r.copy(), margin
    state.net_hot = walls[1]


def _mean_force(c: _Contacts) -> float:
    loaded = np.concatenate((c.force[c.force > 0.0], c.w_force[c.w_force > 0.0]))
    return float(loaded.mean()) if loaded.size else 0.0


def _inertia(k: sp.csc_matrix) -> tuple[Any, int]:
    """A symmetric LU of K and its number of negative eigenvalues (Sylvester's law).

    The count is −1 when SuperLU chose off-diagonal pivots (the inertia is unknown); an
    exactly singular K raises ``RuntimeError``.
    """
    lu = splu(k, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return lu, -1  # off-diagonal pivots: the inertia is unknown
    return lu, int(np.count_nonzero(lu.U.diagonal() < 0.0))


class _DenseModel:
    """The quadratic model f·s − ½ sᵀKs of the energy decrease on a small dense K.

    ``newton`` is the Newton step K⁻¹f when K has a Cholesky factor (positive definite),
    else None; then ``step(radius)`` is the trust-region step (the model's minimiser over
    |s| ≤ radius, Moré–Sorensen: s = (K + μI)⁻¹f with μ > −λ_min on the boundary, plus
    the lowest mode in the hard case), and ``negative`` the number of λ < 0.
    """

    def __init__(self, k: FloatArray, f: FloatArray) -> None:
        self.k, self.f = k, f
        self.newton: FloatArray | None = None
        self.negative = 0
        try:
            self.newton = cho_solve(cho_factor(k), f)
            return
        except np.linalg.LinAlgError:
            pass
        self.lam, self.vec = np.linalg.eigh(k)
        self.negative = int(np.count_nonzero(self.lam < 0.0))
        self.g = self.vec.T @ f

    def predicted(self, s: FloatArray) -> float:
        return dot(self.f, s) - 0.5 * dot(s, self.k @ s)

    def step(self, radius: float) -> FloatArray:
        lam, g = self.lam, self.g
        floor = max(0.0, -float(lam[0]))
        mu = floor + 1e-12 * max(float(np.abs(lam).max()), 1e-300)

        def length(m: float) -> float:
            return float(np.sqrt(np.sum((g / (lam + m)) ** 2)))

        n = length(mu)
        if n <= radius:  # the hard case: the boundary is reached along the lowest mode
            s = self.vec @ (g / (lam + mu))
            if lam[0] < 0.0:
                v = self.vec[:, 0] * (1.0 if g[0] >= 0.0 else -1.0)
                sv = dot(s, v)
                s = s + (-sv + math.sqrt(sv * sv + radius * radius - n * n)) * v
            return s
        for _ in range(60):  # Newton on 1/|s(μ)| − 1/radius: monotone from |s| > radius
            dn = -float(np.sum(g**2 / (lam + mu) ** 3)) / n  # d|s|/dμ < 0
            mu = max(mu + (1.0 / n - 1.0 / radius) * n * n / dn, 0.5 * (mu + floor))
            n = length(mu)
            if abs(n - radius) <= 1e-6 * radius:
                break
        return self.vec @ (g / (lam + mu))


class _SparseModel:
    """``_DenseModel`` for a large sparse K.

    ``newton`` when K is positive definite; otherwise a Levenberg step (K + μI)⁻¹f with the
    smallest quadrupling shift μ (from ``shift``, at most ``SHIFT_TRIES`` quadruplings)
    that makes K + μI positive definite, shortened to the trust radius by ``step``. Above
    ``DIRECT_DOFS`` (and wherever the Levenberg step is CG's) the Newton step is
    Jacobi-preconditioned CG's when it converges. The rest is solved by the symmetric LU,
    which also counts K's negative eigenvalues (``negative``), up to
    ``LEVENBERG_CG_DOFS``; above it by the same CG (no factorisation): a K on which CG
    does not converge takes the Levenberg step even when it is positive definite, a shift
    is taken as large enough when CG meets no direction of non-positive curvature and its
    step s has fᵀs > 0 and a positive model decrease (so every shortening of it has one),
    and ``negative`` is 1 when CG met such a direction in K, else 0 (a lower bound of the
    count either way). Raises ``NetworkConvergenceError`` when no shift tried is large
    enough (a non-finite K or f).
    """

    def __init__(self, k: sp.csr_matrix, f: FloatArray, eta: float, shift: float) -> None:
        self.k, self.f, self.eta = k, f, eta
        self.newton: FloatArray | None = None
        self.negative, self.shift = 0, 0.0
        by_cg = f.size > LEVENBERG_CG_DOFS
        indefinite = False
        if f.size > DIRECT_DOFS or by_cg:  # no LU of K below: CG tries the Newton step
            self.newton, indefinite = pcg(k, f, eta)
            if self.newton is not None:
                return
        if by_cg:
            self.negative = int(indefinite)
        else:
            try:
                lu, neg = _inertia(k.tocsc())
            except RuntimeError:  # exactly singular: a floppy mode
                lu, neg = None, 0
            if lu is not None and neg <= 0:
                step = lu.solve(f)
                if dot(f, step) > 0.0:  # a descent direction (the inertia may be unknown)
                    self.newton = step
                    return
            self.negative = max(neg, 0)
        self.shift = max(shift, 1e-10 * float(np.abs(k.diagonal()).mean()))
        eye = sp.identity(k.shape[0], format="csr")
        for _ in range(SHIFT_TRIES):
            if (step := self._shifted(k + self.shift * eye, by_cg)) is not None:
                self.levenberg = step
                return
            self.shift *= 4.0
        raise NetworkConvergenceError(
            f"no Levenberg shift up to {self.shift / 4.0:.3g} N/m makes the stiffness "
            "positive definite (a non-finite stiffness or force)"
        )

    def _shifted(self, a: sp.csr_matrix, by_cg: bool) -> FloatArray | None:
        """(K + μI)⁻¹f for a = K + μI when μ is large enough, else None: by CG, when it meets
        no non-positive curvature and its step has fᵀs > 0 and a positive model decrease
        (CG may miss a negative mode); by the LU, when a has no negative pivot."""
        if by_cg:
            step = pcg(a, self.f, self.eta)[0]
            lowers = step is not None and dot(self.f, step) > 0.0 and self.predicted(step) > 0.0
            return step if lowers else None
        try:
            lu, neg = _inertia(a.tocsc())
        except RuntimeError:  # exactly singular
            return None
        return lu.solve(self.f) if neg == 0 else None

    def predicted(self, s: FloatArray) -> float:
        return dot(self.f, s) - 0.5 * dot(s, self.k @ s)

    def step(self, radius: float) -> FloatArray:
        n = float(np.linalg.norm(self.levenberg))
        return self.levenberg * min(1.0, radius / n) if n > 0.0 else self.levenberg


def hertz_energy_change(
    e_red: FloatArray, r_red: FloatArray, overlap: FloatArray, change: FloatArray
) -> FloatArray:
    """U(γ + Δγ) − U(γ) of U = (8/15) E^{mn} (R^{mn})^{1/2} γ₊^{5/2} (Eq 3 integrated) without
    cancellation: for a = γ + Δγ > 0 and b = γ > 0,
    a^{5/2} − b^{5/2} = Δγ (a⁴ + a³b + a²b² + ab³ + b⁴)/(a^{5/2} + b^{5/2}),
    so the change keeps its relative precision however small Δγ is against γ."""
    a = np.maximum(overlap + change, 0.0)
    b = np.maximum(overlap, 0.0)
    both = (a > 0.0) & (b > 0.0)
    a2, b2 = a * a, b * b
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = (a2 * a2 + a2 * a * b + a2 * b2 + a * b2 * b + b2 * b2) / (a**2.5 + b**2.5)
    diff = np.where(both, change * ratio, a**2.5 - b**2.5)
    return 8.0 / 15.0 * e_red * np.sqrt(r_red) * diff


def _energy_change(
    net: ContactNetwork, c: _Contacts, x: FloatArray, s: FloatArray, hot: float = 0.0
) -> float:
    """Change of the contact energy (pairs and walls, fixed radii) when the centres x move by s
    and the hot wall by ``hot``.

    Every overlap change is formed from s itself, Δγ = −Δb·(2b + Δb)/(|b| + |b + Δb|) with
    Δb = s_j − s_i, and a wall's Δγ = ∓ s_x (− Δh at the hot wall), so the energy change is
    exact to rounding in s (not the difference of two large energies): it decides steps
    down to the residual floor.
    """
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    b = net.branches(x)
    db = s[j] - s[i]
    new = np.sqrt(np.einsum("ij,ij->i", b + db, b + db))
    dgamma = -np.einsum("ij,ij->i", db, 2.0 * b + db) / (c.dist + new)
    w_dgamma = np.where(net.wall_sides == 0, -1.0, 1.0) * s[net.wall_particles, 0]
    w_dgamma = w_dgamma - np.where(net.wall_sides == 1, hot, 0.0)
    return float(
        np.sum(_law_energy_change(c.e_red, c.r_red, c.gamma, dgamma, c.p_y))
        + np.sum(_law_energy_change(c.w_e_red, c.w_r, c.w_gamma, w_dgamma, c.w_p_y))
    )


def _law_energy_change(
    e_red: FloatArray,
    r_red: FloatArray,
    overlap: FloatArray,
    change: FloatArray,
    p_y: FloatArray | None,
) -> FloatArray:
    """U(γ + Δγ) − U(γ) under the bed's normal law: Hertz without cancellation
    (``hertz_energy_change``), or the work of the ``thornton`` loading curve under limiting
    pressures ``p_y`` (the difference of the two works)."""
    if p_y is None:
        return hertz_energy_change(e_red, r_red, overlap, change)
    return thornton_energy(e_red, r_red, overlap + change, p_y) - thornton_energy(
        e_red, r_red, overlap, p_y
    )


def _wall_residual(net: ContactNetwork, c: _Contacts, load: float) -> float:
    """F_hot − P: the force the particles press the hot wall with less the load it carries
    [N] (−∂H/∂h of the enthalpy H = U + P h, h the hot wall's x)."""
    return float(np.sum(c.w_force[net.wall_sides == 1])) - load


def _held_stiffness(
    bed: _Bed, net: ContactNetwork, c: _Contacts, dof: IntArray, dense: bool
) -> sp.csr_matrix | FloatArray:
    """The Hessian of the energy over the moving degrees of freedom ``dof`` and, when the hot
    wall carries a load (``bed.load``), its x h as one more, last: a hot-wall contact of
    particle m has γ = R_m − (h − x_m), so it adds Σ k_n to (h, h) and −k_n to (x_m, h)
    and (h, x_m) (the enthalpy's P h is linear: no stiffness)."""
    if dense:
        k = _stiffness(bed, net, c, dense=True)[np.ix_(dof, dof)]
    else:
        k = _stiffness(bed, net, c)[dof][:, dof].tocsr()
    if bed.load is None:
        return k
    hot = net.wall_sides == 1
    coupling = np.zeros(net.n * bed.dims.size)
    np.add.at(coupling, net.wall_particles[hot] * bed.dims.size, -c.w_kn[hot])
    column = coupling[dof][:, None]
    corner = np.array([[float(np.sum(c.w_kn[hot]))]])
    if dense:
        return np.block([[k, column], [column.T, corner]])
    return sp.bmat([[k, sp.csr_matrix(column)], [sp.csr_matrix(column.T), corner]]).tocsr()


def _moving_dofs(bed: _Bed, net: ContactNetwork, c: _Contacts) -> IntArray:
    """Degrees of freedom the relaxation moves: those with stiffness of the particles joined to
    a wall by closed contacts. Floating clusters (rattlers) keep their positions; with 3D
    motion, y and z of one particle per cluster of closed pair contacts are pinned (the
    frictionless walls leave every cluster free to slide laterally: exact zero modes)."""
    nd = bed.dims.size
    closed = c.gamma > 0.0
    graph = sp.csr_matrix(
        (np.ones(int(closed.sum())), (net.pairs[closed, 0], net.pairs[closed, 1])),
        shape=(net.n, net.n),
    )
    _, label = connected_components(graph, directed=False)
    joined = np.isin(label, label[net.wall_particles[c.w_gamma > 0.0]])
    active = (_stiffness_diagonal(bed, net, c) != 0.0) & np.repeat(joined, nd)
    if nd == 3:
        moving = np.flatnonzero(active.reshape(-1, 3)[:, 0])
        _, first = np.unique(label[moving], return_index=True)
        pinned = moving[first] * 3
        active[pinned + 1] = False
        active[pinned + 2] = False
    return np.flatnonzero(active)


#: Relaxation steps: Armijo constant, backtracking halvings, the trust radius at the start
#: of a relaxation (a fraction of the skin) and the largest network margin a step may need
#: (a multiple of the skin; a longer Newton step is cut to fit).
ARMIJO, HALVINGS, TRUST_START, MARGIN_LIMIT = 1e-4, 50, 0.5, 5.0
#: A relaxation whose mean contact force falls below this fraction of the largest it met
#: has unloaded: the overlaps vanish geometrically (Newton on γ^{3/2}) and the bed is unjammed.
UNLOADED = 1e-12
#: Newton steps (positive-definite K) in a row that set no new low of the residual: the
#: relaxation is at its rounding floor and stops.
FLAT_NEWTON = 5


def _relax(
    bed: _Bed, state: _State, r: FloatArray, skin: float, tol: float, max_iter: int
) -> tuple[int, int]:
    """Minimise the Hertz energy at radii r (Eq 1); returns (iterations, most λ < 0 met).

    Where the stiffness is positive definite, a Newton step with Armijo backtracking on the
    energy; where it is not (past the end of a branch, or a particle losing its last
    load-bearing contacts), a trust-region step on the same quadratic model, the radius
    adapted to the ratio of actual to predicted energy decrease. Energy changes are formed
    from the step itself (``_energy_change``), so the descent test holds to the residual
    floor. Stops at residual ≤ tol, after max_iter steps, or at the rounding floor: when no
    step lowers the energy, or after ``FLAT_NEWTON`` Newton steps in a row that did not
    lower the least residual of their run.
    """
    nd = bed.dims.size
    negative, shift = 0, 0.0
    low, flat = math.inf, 0  # the least residual of the present run of Newton steps
    radius = TRUST_START * skin
    limit = _margin_limit(bed, r, skin)
    for it in range(1, max_iter + 1):
        net = _network(bed, state, r, skin)
        c = _contacts(bed, net, state.x, r)
        f = _net_force(net, c)[:, bed.dims].ravel()
        scale = _mean_force(c)
        if scale == 0.0:
            raise UnjammedError(
                "no contact carries a force: the packing has no load path between the walls "
                "(unjammed); compress it or enlarge the particles",
                state.x,
            )
        state.peak_force = max(state.peak_force, scale)
        if scale <= UNLOADED * state.peak_force:
            raise UnjammedError(
                f"the bed unloaded as it relaxed: the mean contact force fell to {scale:.3g} N "
                f"from {state.peak_force:.3g} N (the energy descends to open contacts: no load "
                "path between the walls, unjammed)",
                state.x,
            )
        dof = _moving_dofs(bed, net, c)
        fd = f[dof]
        res = float(np.max(np.abs(fd), initial=0.0)) / scale
        if bed.load is not None and dof.size:
            fd = np.append(fd, _wall_residual(net, c, bed.load))
            res = max(res, abs(float(fd[-1])) / bed.load)
        if res <= tol or dof.size == 0:
            return it, negative
        if fd.size <= DENSE_EIGEN:
            model: _DenseModel | _SparseModel = _DenseModel(
                _held_stiffness(bed, net, c, dof, dense=True), fd
            )
        else:
            kk = _held_stiffness(bed, net, c, dof, dense=False)
            eta = min(NEWTON_ETA, max(res, NEWTON_ETA_MIN))
            model = _SparseModel(kk, fd, eta, shift / 16.0)
            shift = model.shift or shift
        negative = max(negative, model.negative)
        if model.newton is None:
            low, flat = math.inf, 0
        elif res < low:
            low, flat = res, 0
        else:
            flat += 1
            if flat >= FLAT_NEWTON:
                return it, negative
        accepted = False
        for _ in range(HALVINGS):
            s = model.step(radius) if model.newton is None else model.newton
            move = _scatter(s[: dof.size], dof, net.n, nd)
            hot = float(s[-1]) if fd.size > dof.size else 0.0
            reach = max(float(np.max(np.linalg.norm(move, axis=1))), abs(hot))
            if 2.0 * reach + skin > limit:  # longer than any network margin allows
                cut = 0.5 * (limit - skin) / reach
                s, move, hot = s * cut, move * cut, hot * cut
                if model.newton is not None:
                    model.newton = s
                radius = min(radius, float(np.linalg.norm(s)))
            du, c = _trial_energy(bed, state, r, move, hot, limit)
            net = state.net
            if model.newton is not None:
                accepted = du <= -ARMIJO * dot(fd, s)
                if not accepted:
                    model.newton = 0.5 * s
            else:
                rho = -du / model.predicted(s)
                length = float(np.linalg.norm(s))
                if rho < 0.25:
                    radius = 0.25 * length
                elif rho > 0.75 and length >= 0.99 * radius:
                    radius = min(2.0 * radius, 0.5 * (limit - skin))
                accepted = rho > 0.1
            if accepted:
                x = state.x.copy()
                x[:, bed.dims] += move
                state.x = x
                _move_wall(state, state.net.walls[1] + hot)
                break
        if not accepted:
            return it, negative
    return max_iter, negative


def _margin_limit(bed: _Bed, r: FloatArray, skin: float) -> float:
    """The largest network margin: ``MARGIN_LIMIT`` skins, below the narrowest periodic
    length less 2 max R (``ContactNetwork`` refuses more)."""
    p = bed.packing
    lengths = [p.box_hi[a] - p.box_lo[a] for a in range(3) if p.periodic[a]]
    room = 0.9 * (min(lengths) - 2.0 * float(r.max())) if lengths else math.inf
    return max(skin, min(MARGIN_LIMIT * skin, room))


def _trial_energy(
    bed: _Bed, state: _State, r: FloatArray, move: FloatArray, hot: float, limit: float
) -> tuple[float, _Contacts]:
    """Energy change of moving the centres by ``move`` (over ``bed.dims``) and the hot wall
    by ``hot`` (the enthalpy's P Δh with it, under a load), and the contacts at the current
    state, on a network that holds every contact the move can close (rebuilt with a larger
    margin when the move may reach past the present one)."""
    s = np.zeros_like(state.x)
    s[:, bed.dims] = move
    s = (state.x + s) - state.x  # the move as the floating-point positions will take it
    wall = state.net.walls[1]
    hot = (wall + hot) - wall
    moved = _moved(state)
    grown = np.max(np.abs(r - state.net_r), initial=0.0)
    reach = max(float(np.max(np.linalg.norm(s, axis=1), initial=0.0)), abs(hot))
    if 2.0 * (moved + reach) + 2.0 * grown > state.net_margin:
        _rebuild(bed, state, r, min(limit, max(state.net_margin, 2.0 * reach + 0.1 * limit)))
    c = _contacts(bed, state.net, state.x, r)
    work = 0.0 if bed.load is None else bed.load * hot
    return _energy_change(state.net, c, state.x, s, hot) + work, c


def _scatter(values: FloatArray, dof: IntArray, n: int, nd: int) -> FloatArray:
    out = np.zeros(n * nd)
    out[dof] = values
    return out.reshape(n, nd)


def _heat_flows(
    net: ContactNetwork,
    h: FloatArray,
    hw: FloatArray,
    t: FloatArray,
    t_walls: tuple[float, float],
) -> tuple[FloatArray, FloatArray]:
    """(net heat into each particle, heat into the bed through each wall contact) [W] (Eq 7).

    Through a perfectly conducting wall contact (H = ∞, T equal to the wall's) flows what
    the particle's other contacts carry away, so that it is in balance (Eq 2).
    """
    n = net.n
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    q_pair = h * (t[j] - t[i])  # into i
    ideal = np.isinf(hw)
    q_wall = np.where(ideal, 0.0, hw) * (
        np.asarray(t_walls)[net.wall_sides] - t[net.wall_particles]
    )
    q = np.bincount(i, q_pair, n) - np.bincount(j, q_pair, n)
    q += np.bincount(net.wall_particles, q_wall, n)
    q_wall[ideal] = -q[net.wall_particles[ideal]]
    return q + np.bincount(net.wall_particles, np.where(ideal, q_wall, 0.0), n), q_wall


def _residuals(
    bed: _Bed,
    net: ContactNetwork,
    x: FloatArray,
    t: FloatArray,
    t_walls: tuple[float, float],
    joined: BoolArray,
    core: BoolArray,
) -> dict[str, float]:
    """Force (Eq 1 on the particles ``joined`` to a wall, relative to the mean contact force;
    a loaded hot wall's |F_hot − P|/P) and heat (Eq 2 on the load-bearing ``core``,
    relative to Q)."""
    r = bed.radii(t)
    c = _contacts(bed, net, x, r)
    f = _net_force(net, c)[:, bed.dims]
    h, hw = _core_conductances(bed, net, c, r, core)
    q, q_wall = _heat_flows(net, h, hw, t, t_walls)
    heat = 0.5 * (np.sum(q_wall[net.wall_sides == 1]) - np.sum(q_wall[net.wall_sides == 0]))
    # relative to Q; with equal wall temperatures (Q = 0) to the mean conductance × 1 K
    loaded = np.concatenate((h[h > 0.0], hw[(hw > 0.0) & np.isfinite(hw)]))
    conductance_1k = float(loaded.mean()) if loaded.size else 1.0
    scale = abs(heat) if t_walls[0] != t_walls[1] and heat != 0.0 else conductance_1k
    mean_f = _mean_force(c)
    force = float(np.max(np.abs(f[joined]), initial=0.0)) / mean_f if mean_f else math.inf
    if bed.load is not None:  # the wall's to its load: its x resolves F_hot to N_w ulps
        force = max(force, abs(_wall_residual(net, c, bed.load)) / bed.load)
    return {
        "force": force,
        "heat": float(np.max(np.abs(q[core]), initial=0.0) / scale),
    }


def _closed_set(net: ContactNetwork, c: _Contacts) -> set[tuple[int, ...]]:
    """Closed contacts as hashable keys (pair with image, or wall)."""
    keys = np.column_stack((net.pairs, np.round(net.shifts * 1e9).astype(np.int64)))[c.gamma > 0]
    walls = np.column_stack((net.wall_particles, net.wall_sides))[c.w_gamma > 0]
    return set(map(tuple, keys.tolist())) | {(int(p), -1 - int(s)) for p, s in walls.tolist()}


#: Passes without a lower residual after which the alternation stops (and raises when
#: above rtol), and the number of earlier passes the temperature mixing uses.
STALLED_PASSES, ANDERSON_DEPTH, ANDERSON_DAMPING = 20, 5, 0.5


class _Anderson:
    """Anderson mixing of the mechanics/heat alternation, a fixed point θ = G(θ).

    A pass maps the temperatures θ_k it starts from to the heat solve's θ'_k = G(θ_k). Plain
    alternation takes θ_{k+1} = θ'_k; that converges only where the coupling contracts, and
    cycles where a contact touches at the edge of closing: its conductance grows as γ^{1/2}
    (Eqs 7–9), so the particle's temperature, through its radius, opens the contact that
    heats it and closes it again. Mixing takes θ_{k+1} = θ'_k − Σ_j c_j Δθ'_j with the c_j
    minimising |g_k − Σ_j c_j Δg_j| (g = θ' − θ, Δ over the last ``ANDERSON_DEPTH`` passes):
    a secant step on g(θ) = 0 that damps the cycle. Once a pass raises the residual, the
    step is damped, θ_{k+1} = (1 − β)(θ_k − Σ_j c_j Δθ_j) + β(θ'_k − Σ_j c_j Δθ'_j) with
    β = ``ANDERSON_DAMPING``. Mixed temperatures are kept within the range of the walls and
    of the pass's own temperatures (the maximum principle).
    """

    def __init__(self) -> None:
        self.inputs: list[FloatArray] = []
        self.damping = 1.0  # ``ANDERSON_DAMPING`` once the residual has risen
        self.outputs: list[FloatArray] = []

    def clear(self) -> None:
        self.inputs.clear()
        self.outputs.clear()

    def next(
        self, theta: FloatArray, heated: FloatArray, t_walls: tuple[float, float]
    ) -> FloatArray:
        self.inputs.append(theta)
        self.outputs.append(heated)
        del self.inputs[: -ANDERSON_DEPTH - 1], self.outputs[: -ANDERSON_DEPTH - 1]
        if len(self.inputs) < 2:
            return heated
        g = np.array(self.outputs) - np.array(self.inputs)
        dg = np.diff(g, axis=0).T
        dout = np.diff(np.array(self.outputs), axis=0).T
        coef = np.linalg.lstsq(dg, g[-1], rcond=None)[0]
        din = np.diff(np.array(self.inputs), axis=0).T
        mixed = (1.0 - self.damping) * (theta - din @ coef) + self.damping * (heated - dout @ coef)
        low = min(*t_walls, float(heated.min()))
        high = max(*t_walls, float(heated.max()))
        return np.clip(mixed, low, high)


def _solve_state(
    bed: _Bed,
    state: _State,
    t_walls: tuple[float, float],
    skin: float,
    rtol: float,
    max_iter: int,
) -> tuple[dict[str, float], int, int, BoolArray]:
    """Alternate mechanics and heat at fixed wall temperatures until both residuals ≤ rtol.

    ``t_walls`` are the wall temperatures as offsets from ``bed.t_base``. Each pass solves
    the mechanics to ``INNER_FACTOR`` × the previous pass's worst residual (at least to
    0.1 rtol): no tighter than the heat half of the alternation can use. The temperatures
    the next pass starts from are Anderson-mixed (``_Anderson``) from the passes so far.
    """
    shown = tuple(bed.t_base + t for t in t_walls)
    iterations, negative = 0, 0
    best, stalled = math.inf, 0
    mixing = _Anderson()
    previous = math.inf
    for _ in range(max_iter):
        r = bed.radii(state.theta)
        inner = max(0.1 * rtol, INNER_FACTOR * best) if math.isfinite(best) else 0.1 * rtol
        its, neg = _relax(bed, state, r, skin, inner, max_iter)
        iterations += its
        negative = max(negative, neg)
        net = _network(bed, state, r, skin)
        c = _contacts(bed, net, state.x, r)
        joined, _ = _connected(net, c)
        core, spans = _load_bearing(net, c, joined, bed.dims.size + 1)
        if not spans:
            raise UnjammedError(
                f"no cluster of load-bearing particles (each with at least "
                f"{bed.dims.size + 1} closed contacts) joins the cold and the hot wall at wall "
                f"temperatures {shown[0]:.6g} K, {shown[1]:.6g} K: the packing has no load "
                "path between the walls (unjammed)",
                state.x,
            )
        _check_overlaps(bed, net, c, r)
        heated = _heat(bed, net, c, r, state.theta, t_walls, core)
        res = _residuals(bed, net, state.x, heated, t_walls, joined, core)
        worst = max(res.values())
        if worst > 10.0 * best:  # the state jumped (a rearrangement): the history is stale
            mixing.clear()
        # a pass through an indefinite stiffness (a rearrangement) may raise the residual
        stalled = stalled + 1 if worst >= best and not neg else 0
        best = min(best, worst)
        if worst <= rtol or stalled >= STALLED_PASSES:
            state.theta = heated
            break
        if worst > previous:  # the alternation overshot: damp the mixing from here on
            mixing.damping = ANDERSON_DAMPING
        previous = worst
        state.theta = mixing.next(state.theta, heated, t_walls)
    if worst > rtol:
        raise NetworkConvergenceError(
            f"network solver did not converge to rtol={rtol:g} at wall temperatures "
            f"{shown[0]:.6g} K, {shown[1]:.6g} K after {iterations} Newton iterations: "
            f"force residual {res['force']:.2e}, heat residual {res['heat']:.2e}"
        )
    return res, iterations, negative, core


#: Times an increment that does not converge is halved (from its natural start) before
#: the path gives up.
SPLITS = 3


def _increment(
    bed: _Bed,
    state: _State,
    solved: _Snapshot,
    previous: _Snapshot | None,
    t_from: tuple[float, float],
    t_walls: tuple[float, float],
    skin: float,
    rtol: float,
    max_iter: int,
    ratio: float = 1.0,
    depth: int = 0,
) -> tuple[dict[str, float], int, int, BoolArray]:
    """One increment of the path from the previous state ``solved`` (x, θ, h) at wall
    temperatures ``t_from`` to ``t_walls`` (offsets from ``bed.t_base``).

    With an earlier state ``previous`` the increment starts from the secant predictor
    solved + ratio (solved − previous) (``ratio`` = this increment over the last one). The
    predicted start is kept when its solve stays on the branch: its correction is smaller
    than the predictor's own step. Otherwise (the predicted start lay past the edge of the
    branch, or its solve failed) the increment is solved again from ``solved`` itself: the
    natural start, the previous state at the new wall temperatures. An increment that does
    not converge from there either is done as two halves (at most ``SPLITS`` times over): a
    smaller step starts the alternation nearer the fixed point.
    """
    its = 0
    if previous is not None:
        guess = (
            solved[0] + ratio * (solved[0] - previous[0]),
            solved[1] + ratio * (solved[1] - previous[1]),
            solved[2] + ratio * (solved[2] - previous[2]),
        )
        _restore(state, guess)
        try:
            res, its, neg, joined = _solve_state(bed, state, t_walls, skin, rtol, max_iter)
            every = np.ones(bed.packing.n, bool)
            correction = _largest_move(state.x, guess[0], every)
            if correction <= _largest_move(guess[0], solved[0], every):
                return res, its, neg, joined
        except (NetworkConvergenceError, OverlapTooLargeError, UnjammedError):
            pass
        _restore(state, solved)
    try:
        res, more, neg, joined = _solve_state(bed, state, t_walls, skin, rtol, max_iter)
        return res, its + more, neg, joined
    except NetworkConvergenceError:
        if depth >= SPLITS:
            raise
    _restore(state, solved)
    mid = (0.5 * (t_from[0] + t_walls[0]), 0.5 * (t_from[1] + t_walls[1]))
    args = (skin, rtol, max_iter)
    _, first, neg, _ = _increment(
        bed, state, solved, previous, t_from, mid, *args, 0.5 * ratio, depth + 1
    )
    half = _snapshot(state)
    res, second, more_neg, joined = _increment(
        bed, state, half, solved, mid, t_walls, *args, 1.0, depth + 1
    )
    return res, its + first + second, max(neg, more_neg), joined


def _largest_move(x: FloatArray, start: FloatArray, among: BoolArray) -> float:
    """Largest displacement [m] of the particles ``among`` from ``start`` to ``x``."""
    return float(np.max(np.linalg.norm((x - start)[among], axis=1), initial=0.0))


#: Halvings of an increment in which the branch ended: the event is approached in steps of
#: 1/2^LOCATE_DEPTH of the increment, so the descent starts at most that far past the fold.
LOCATE_DEPTH = 3


@dataclass
class _Located:
    """An increment re-solved by halves around the event in it (``LOCATE_DEPTH`` deep).

    Past the end of a branch the relaxation descends from the natural start into some
    minimum; which one depends on how far past the fold the start lies. Each half is
    solved from its own natural start; the half whose displacement still jumps (a negative
    mode met, ``JUMP_FACTOR`` × the smooth motion of a step that size) is halved again, so
    the state moves onto the new branch from within 1/2^LOCATE_DEPTH of the increment of
    the fold.
    """

    bed: _Bed
    skin: float
    rtol: float
    max_iter: int
    iterations: int = 0

    def solve(
        self,
        state: _State,
        previous: _Snapshot | None,
        ratio: float,
        carried: BoolArray,
        t_from: tuple[float, float],
        t_to: tuple[float, float],
        typical: float,
        depth: int = LOCATE_DEPTH,
    ) -> tuple[dict[str, float], int, BoolArray]:
        """The state at ``t_to`` from the present one at ``t_from`` (``previous`` and
        ``ratio`` as in ``_increment``, for the whole interval); (residuals, most λ < 0
        met, load-bearing set); ``typical`` is the smooth motion over the whole interval."""
        mid = (0.5 * (t_from[0] + t_to[0]), 0.5 * (t_from[1] + t_to[1]))
        negative = 0
        for lo, hi in ((t_from, mid), (mid, t_to)):
            here = _snapshot(state)
            args = (self.skin, self.rtol, self.max_iter, 0.5 * ratio)
            res, its, neg, joined = _increment(self.bed, state, here, previous, lo, hi, *args)
            self.iterations += its
            jumped = neg and _largest_move(state.x, here[0], joined & carried) > (
                JUMP_FACTOR * 0.5 * typical
            )
            if jumped and depth > 1:
                _restore(state, here)
                half = (0.5 * typical, depth - 1)
                res, neg, joined = self.solve(state, previous, 0.5 * ratio, carried, lo, hi, *half)
            negative = max(negative, neg)
            carried = joined
            previous, ratio = here, 2.0  # the second half: predicted from the first
        return res, negative, joined


#: An increment of the path is a rearrangement when its relaxation from the natural start met
#: a negative stiffness mode and its largest particle displacement exceeds ``JUMP_FACTOR``
#: times the median over up to ``JUMP_NEIGHBOURS`` increments on each side.
JUMP_FACTOR, JUMP_NEIGHBOURS = 5.0, 2


def _rearrangements(record: list[tuple[tuple[float, float], int, float]]) -> list[Rearrangement]:
    """The increments in which the branch ended, from (walls, negative modes, largest move).

    On a stable branch the state moves smoothly with the wall temperatures: equal
    increments move the particles by nearly equal amounts, and contacts open or close at
    zero force. A negative stiffness mode met on the way from the natural start alone is no
    branch end: a particle losing its last load-bearing contacts, or a start just past a
    contact opening, shows one and relaxes back onto the same branch. The branch has
    ended when, in addition, the state jumped: the increment's largest displacement of a
    load-bearing particle exceeds ``JUMP_FACTOR`` × the median of its neighbours'
    (``JUMP_NEIGHBOURS`` on each side). A path of one increment (``sudden``) has none.
    """
    moves = [m for _, _, m in record]
    events = []
    for k, (walls, negative, move) in enumerate(record):
        around = moves[max(0, k - JUMP_NEIGHBOURS) : k] + moves[k + 1 : k + 1 + JUMP_NEIGHBOURS]
        if not negative or not around:
            continue
        typical = float(np.median(around))
        if move > JUMP_FACTOR * typical:
            events.append(Rearrangement(walls[0], walls[1], negative, move, typical))
    return events


def _check_overlaps(bed: _Bed, net: ContactNetwork, c: _Contacts, r: FloatArray) -> None:
    """Hertz is a small-strain law: no overlap may reach a sphere's centre."""
    i, j = net.pairs[:, 0], net.pairs[:, 1]
    ratio = np.concatenate((c.gamma / np.minimum(r[i], r[j]), c.w_gamma / c.w_r))
    if ratio.size and ratio.max() >= 1.0:
        raise OverlapTooLargeError(
            f"an overlap reaches {ratio.max():.3g} of a radius: outside small-strain Hertz "
            "contact (Eq 10 assumes γ ≪ R); reduce the compression or the heating"
        )


def solve_network(
    packing: Packing,
    materials: Material | Mapping[int, Material],
    t_cold: float,
    t_hot: float,
    *,
    t_ref: float | None = None,
    wall: str | Wall = "same",
    conductance_law: str = "batchelor-obrien",
    path: str = "quasi-static",
    lateral: str = "free",
    max_step: float = MAX_STEP_K,
    rtol: float = 1e-10,
    max_iter: int = 100,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
    wall_stress: float | None = None,
    area: float | None = None,
) -> NetworkResult:
    """Steady state of ``packing`` with its cold wall at ``t_cold`` and its hot wall at ``t_hot``.

    Args:
        packing: the isothermal state at T_ref (relaxed first if not in force balance).
        materials: one ``Material`` for all particles or a mapping type → ``Material``.
        t_cold: T1 [K], wall at ``box_lo[0]``; t_hot: T2 [K], wall at ``box_hi[0]``.
        t_ref: T_ref [K] at which radii equal R_ref; defaults to T1.
        wall: ``same`` (a wall of the adjacent particle's material), ``rigid`` or a ``Wall``.
        conductance_law: a name from ``analysis.contact.CONDUCTANCE_LAWS``.
        path: ``quasi-static`` (both wall temperatures ramp linearly from T_ref together, in
            increments of at most ``max_step`` K, each solved from the previous state) or
            ``sudden`` (one step from the relaxed state at T_ref).
        lateral: ``free`` (3D motion) or ``locked`` (x motion only: y, z stay as given).
        max_step: largest wall-temperature increment of the quasi-static path [K].
        rtol: required force and heat residual (relative).
        max_iter: Newton and alternation iteration limit.
        normal_law: ``hertz`` (Eq 3, default) or ``thornton`` (elastic–perfectly-plastic
            loading curve, ``analysis.contact.thornton_force``; monotonic loading only, the
            energy minimised is the work of that curve) with p_y = ``yield_pressure_factor``
            × σ_y, σ_y the material's scalar (this solver's properties are constant): the
            weaker body's for a pair, the particle's for a wall contact.
        yield_pressure_factor: p_y/σ_y under ``thornton`` (default 1.6).
        wall_stress: None (the default: both walls fixed at the packing's x bounds) or σ
            [Pa], a dead load P = σA on the hot wall: its x h becomes one more unknown and
            the mechanics minimises the enthalpy U + P h, so the steady state has
            F_hot = P (``walls_m`` of the result gives the gap it settles at;
            docs/network.md).
        area: the A of P = σA [m²] (default the packing's cross-section); only with
            ``wall_stress``.

    Raises:
        ParameterError: invalid input (``WallOverlapError`` for a centre on or past a wall).
        UnjammedError: no load path between the walls.
        OverlapTooLargeError: an overlap reaches a radius.
        NetworkConvergenceError: residuals above ``rtol`` (the message gives them).
    """
    t_cold = temperature("t_cold", t_cold)
    t_hot = temperature("t_hot", t_hot)
    t_ref = t_cold if t_ref is None else temperature("t_ref", t_ref)
    choice("conductance", conductance_law, CONDUCTANCE_LAWS)
    choice("normal_law", normal_law, NORMAL_LAWS)
    yield_pressure_factor = positive("yield_pressure_factor", yield_pressure_factor)
    choice("path", path, PATHS)
    choice("lateral", lateral, LATERAL)
    max_step = positive("max_step", max_step, "K")
    rtol = positive("rtol", rtol)
    max_iter = integer_at_least("max_iter", max_iter, 1)
    bed = _bed(
        packing,
        materials,
        wall,
        conductance_law,
        lateral,
        t_ref,
        t_cold,
        normal_law,
        yield_pressure_factor,
    )
    if wall_stress is not None:
        a = packing.cross_section if area is None else positive("area", area, "m^2")
        bed = replace(bed, load=positive("wall_stress", wall_stress, "Pa") * a)
    elif area is not None:
        raise ParameterError("area is the A of wall_stress: give it only with wall_stress")
    for name, t in (("t_cold", t_cold), ("t_hot", t_hot)):
        for a in np.unique(bed.alpha):
            expansion_factor(float(a), t, t_ref, name=name)
    x0 = packing.positions
    _check_wall_gap(packing, x0)
    skin = 0.1 * float(packing.radii_ref.min())
    t0 = np.full(packing.n, t_ref - t_cold)  # offsets from T1
    r0 = bed.radii(t0)
    state = _State(
        x0.copy(),
        t0,
        ContactNetwork.build(packing, x0, r0, margin=skin),
        x0.copy(),
        r0.copy(),
        skin,
        packing.walls[1],
    )

    # the isothermal state at T_ref
    isothermal = (t_ref - t_cold, t_ref - t_cold)
    everyone = np.ones(packing.n, bool)
    res0 = _residuals(bed, state.net, x0, t0, isothermal, everyone, everyone)
    relaxed = not res0["force"] <= rtol
    res, iterations, _, joined = _solve_state(bed, state, isothermal, skin, rtol, max_iter)
    carried = joined
    relaxation = float(np.max(np.linalg.norm(state.x - x0, axis=1)))

    span = max(abs(t_cold - t_ref), abs(t_hot - t_ref))
    steps = 1 if path == "sudden" else max(1, math.ceil(span / max_step))
    changes: list[ContactChange] = []
    c = _contacts(bed, state.net, state.x, bed.radii(state.theta))
    closed = _closed_set(state.net, c)
    previous: _Snapshot | None = None
    record: list[tuple[tuple[float, float], int, float]] = []  # walls, λ < 0 met, largest move
    reached = isothermal
    for s in range(1, steps + 1):
        walls = (t_ref + (t_cold - t_ref) * s / steps, t_ref + (t_hot - t_ref) * s / steps)
        offsets = ((t_ref - t_cold) * (1 - s / steps), t_ref - t_cold + (t_hot - t_ref) * s / steps)
        if s == steps:
            walls, offsets = (t_cold, t_hot), (0.0, t_hot - t_cold)
        solved = _snapshot(state)
        res, its, neg, joined = _increment(
            bed, state, solved, previous, reached, offsets, skin, rtol, max_iter
        )
        move = _largest_move(state.x, solved[0], joined & carried)
        typical = float(np.median([m for _, _, m in record[-JUMP_NEIGHBOURS:]] or [math.inf]))
        if neg and move > JUMP_FACTOR * typical:  # the branch ended: approach the fold
            _restore(state, solved)
            step = _Located(bed, skin, rtol, max_iter)
            res, neg, joined = step.solve(state, previous, 1.0, carried, reached, offsets, typical)
            its = step.iterations
            move = _largest_move(state.x, solved[0], joined & carried)
        reached = offsets
        previous = solved
        iterations += its
        record.append((walls, neg, move))
        carried = joined
        c = _contacts(bed, state.net, state.x, bed.radii(state.theta))
        now = _closed_set(state.net, c)
        if now != closed:
            changes.append(ContactChange(walls[0], walls[1], len(closed - now), len(now - closed)))
        closed = now
    events = _rearrangements(record)
    return _result(
        bed,
        state,
        (t_cold, t_hot),
        res,
        joined,
        events,
        changes,
        relaxed,
        relaxation,
        path,
        lateral,
        steps,
        iterations,
    )


#: Stiffness sizes (degrees of freedom) up to which λ_min is computed densely, or by
#: shift-invert Lanczos about a shift that Sylvester's law puts below the spectrum (exact);
#: larger ones get a LOBPCG upper bound after ``LOBPCG_ITER`` iterations. At n = 3000
#: (8881 dofs, LU fill 5.3·10⁶) the exact value costs 2.7 s beside a 215 s solve.
DENSE_EIGEN, SHIFT_INVERT_EIGEN, LOBPCG_ITER = 600, 10_000, 40


def _min_eigenvalue(bed: _Bed, net: ContactNetwork, c: _Contacts) -> float:
    """Smallest eigenvalue of the stiffness on the moving degrees of freedom (with a loaded
    hot wall's) [N/m]."""
    dof = _moving_dofs(bed, net, c)
    return lowest_eigenvalue(sp.csr_matrix(_held_stiffness(bed, net, c, dof, dense=False)))


def _shift_below_spectrum(a: sp.csc_matrix) -> tuple[float, SuperLU]:
    """A shift s ≤ 0 with no eigenvalue of K below it, and the LU of K − sI: s = 0 when
    that LU has no negative pivot (Sylvester's law: K positive definite), else
    s = −10⁻⁹ × the mean |diagonal| quadrupled until K − sI has none (an exactly singular
    or unknown-inertia factor counts as not yet), never below the floor
    −(1 + 10⁻⁶) max_i Σ_j |K_ij| − ε, strictly below Gershgorin's bound on the spectrum."""
    bound = float(np.abs(a).sum(axis=1).max())
    floor = -(1.0 + 1e-6) * bound - np.finfo(float).tiny
    first = -1e-9 * (float(np.abs(a.diagonal()).mean()) or bound)
    eye = sp.identity(a.shape[0], format="csc")
    shift = 0.0
    while True:
        try:
            lu, negative = _inertia((a - shift * eye).tocsc())
            if negative == 0 or shift == floor:
                return shift, lu
        except RuntimeError:  # exactly singular: an eigenvalue at the shift
            if shift == floor:
                raise
        step = 4.0 * shift if shift < 0.0 else first
        shift = step if floor < step < shift else floor


def lowest_eigenvalue(kk: sp.csr_matrix) -> float:
    """λ_min of a symmetric stiffness: dense up to ``DENSE_EIGEN`` rows; up to
    ``SHIFT_INVERT_EIGEN`` shift-invert Lanczos about a shift s with no eigenvalue below it
    (``_shift_below_spectrum``, whose LU is the inverse operator: s = 0 for a
    positive-definite K), so the eigenvalue nearest s is λ_min, a zero mode or a negative
    one however far from 0; above, a LOBPCG upper bound."""
    if kk.shape[0] <= DENSE_EIGEN:
        return float(np.linalg.eigvalsh(kk.toarray()).min())
    if kk.shape[0] <= SHIFT_INVERT_EIGEN:
        a = kk.tocsc()
        sigma, lu = _shift_below_spectrum(a)
        inverse = LinearOperator(a.shape, matvec=lu.solve, dtype=np.float64)
        return float(
            eigsh(a, k=1, sigma=sigma, which="LM", OPinv=inverse, return_eigenvectors=False)[0]
        )
    # LOBPCG, Jacobi-preconditioned, from a seeded start: its Rayleigh quotient bounds
    # λ_min from above (a negative value proves an unstable state)
    block = np.random.default_rng(0).standard_normal((kk.shape[0], 3))
    jacobi = sp.diags(1.0 / np.abs(kk.diagonal()))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "not reaching the requested tolerance"
        values = lobpcg(kk, block, M=jacobi, largest=False, tol=1e-4, maxiter=LOBPCG_ITER)[0]
    return float(np.min(values))


def _result(
    bed: _Bed,
    state: _State,
    t_walls: tuple[float, float],
    res: dict[str, float],
    joined: BoolArray,
    events: list[Rearrangement],
    changes: list[ContactChange],
    relaxed: bool,
    relaxation: float,
    path: str,
    lateral: str,
    steps: int,
    iterations: int,
) -> NetworkResult:
    packing = bed.packing
    r = bed.radii(state.theta)
    net = state.net
    c = _contacts(bed, net, state.x, r)
    h, hw = _core_conductances(bed, net, c, r, joined)
    pair_on = c.gamma > 0.0
    wall_on = c.w_gamma > 0.0
    wp, ws = net.wall_particles[wall_on], net.wall_sides[wall_on]
    offsets = (t_walls[0] - bed.t_base, t_walls[1] - bed.t_base)
    q_wall = _heat_flows(net, h, hw, state.theta, offsets)[1][wall_on]  # into the bed
    force_on = c.w_force[wall_on]
    # Love–Weber stress, compression positive: σ = (1/V) Σ F |l| n ⊗ n
    n_on = c.normal[pair_on]
    stress = np.einsum("c,ca,cb->ab", c.force[pair_on] * c.dist[pair_on], n_on, n_on)
    stress[0, 0] += float(np.sum(force_on * net.wall_distances(state.x)[wall_on]))
    stress /= (net.walls[1] - net.walls[0]) * packing.cross_section
    return NetworkResult(
        ids=packing.ids,
        positions_m=state.x,
        radii_m=r,
        temperatures_K=bed.t_base + state.theta,
        pairs=net.pairs[pair_on],
        shifts_m=net.shifts[pair_on],
        overlaps_m=c.gamma[pair_on],
        forces_N=c.force[pair_on],
        conductances_W_K=h[pair_on],
        wall_particles=wp,
        wall_sides=ws,
        wall_overlaps_m=c.w_gamma[wall_on],
        wall_forces_N=force_on,
        wall_conductances_W_K=hw[wall_on],
        force_cold_N=float(np.sum(force_on[ws == 0])),
        force_hot_N=float(np.sum(force_on[ws == 1])),
        heat_cold_W=float(-np.sum(q_wall[ws == 0])),
        heat_hot_W=float(np.sum(q_wall[ws == 1])),
        stress_Pa=stress,
        residuals=res,
        rattlers=packing.ids[~joined],
        rearrangements=tuple(events),
        contact_changes=tuple(changes),
        relaxed_at_t_ref=relaxed,
        relaxation_m=relaxation,
        min_eigenvalue_N_m=_min_eigenvalue(bed, net, c),
        path=path,
        lateral=lateral,
        t_cold_K=t_walls[0],
        t_hot_K=t_walls[1],
        t_ref_K=bed.t_ref,
        increments=steps,
        iterations=iterations,
        walls_m=net.walls,
    )


def solve_data_file(
    data_file: Path,
    materials: Material | Mapping[int, Material],
    t_cold: float,
    t_hot: float,
    **options: Any,
) -> NetworkResult:
    """``solve_network`` on a LAMMPS data file (``atom_style sphere``, y and z periodic; the
    x box bounds are the walls, the diameters 2 R_ref at T_ref); ``options`` are
    ``solve_network``'s keywords. ``result.to_dict()`` holds the JSON keys of
    ``alphatilde solve --model network``."""
    return solve_network(read_data(Path(data_file)).packing, materials, t_cold, t_hot, **options)
