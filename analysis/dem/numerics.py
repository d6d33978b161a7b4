"""Engine settings of a DEM case from its contact network: time step, heat capacity, damping.

``choose_numerics`` turns a case into the settings that reach the steady state fast
without changing it. Nothing assumes a lattice: the bounds come from the contact network
of the packing (``analysis.geometry.network.ContactNetwork``) at two states, the initial
one (the packing's positions, radii at the initial temperatures, linear in x between the
walls) and the hottest (the same positions with every radius at the hottest wall's
temperature), which bound the stiffest and most conductive state the run visits:

* time step Δt = s_t · 2/ω_max, ω_max² bounded by Gershgorin's theorem on M^{-1/2} K M^{-1/2}
  with K the Hertz stiffness of the contacts (k = dF/dγ = 2 E* √(R* γ), Eq 3), which is
  bounded above by the graph Laplacian of k since n nᵀ ≤ I;
* heat capacity scaled so the explicit temperature update T += Δt Q/(m c_p) runs at a
  fraction s_θ of its stability bound (the steady state, Eq 2, does not involve c_p),
  again by Gershgorin on C^{-1/2} L_H C^{-1/2}, L_H the conductance Laplacian with the walls
  as Dirichlet nodes (Eqs 7–9);
* viscous damping γ = 2 m̄ ω_min, critical for the packing's lowest mechanical mode (the
  smallest non-zero eigenvalue of M^{-1} K on the moving degrees of freedom, K the Hessian
  of the Hertz energy without its stress term, Σ_c k_c n nᵀ: x only when lateral motion is
  locked), so the mechanics follows the temperatures quasi-statically;
* a convergence window of half the slowest relaxation time (1/ω_min, 1/λ_min(C^{-1} L_H)).

Particles without a contact carry no load and exchange no heat; they are left out of the
modes (their temperature stays the initial one).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg import eigh
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import eigsh, spsolve

from analysis.contact import conductance, reduced_modulus, reduced_radius
from analysis.dem.case import DEMCase
from analysis.geometry.network import ContactNetwork
from analysis.models.network import load_path
from analysis.validation import ParameterError

FloatArray = NDArray[np.float64]

#: Largest number of degrees of freedom for a dense eigen-solve; sparse (shift-invert) above.
DENSE_LIMIT = 3000


@dataclass(frozen=True)
class ContactState:
    """Hertz force, stiffness and conductance of every contact of a network at one state.

    Arrays cover the network's pair contacts then its wall contacts, zero where the
    bodies do not touch (γ ≤ 0); ``i``/``j`` are particle indices (``j = −1`` for a wall,
    ``wall_side`` 0 cold, 1 hot, −1 for pairs), ``normal`` the unit normal from i towards j,
    shape (m, 3) (+x for a wall contact).
    """

    i: NDArray[np.int64]
    j: NDArray[np.int64]
    normal: FloatArray
    overlap_m: FloatArray
    force_N: FloatArray
    stiffness_N_m: FloatArray
    conductance_W_K: FloatArray
    wall_side: NDArray[np.int64]


def contact_state(
    case: DEMCase, network: ContactNetwork, positions: FloatArray, radii: FloatArray
) -> ContactState:
    """Hertz force F = 4/3 E* √R* γ^{3/2} (Eq 3), stiffness dF/dγ = 2 E* √(R* γ) and
    conductance H (the case's law, Eqs 7–9) of every contact with γ > 0.

    The walls are those of the law's model (``DEMCase.wall_radius``): flat (R* = R), or
    spheres tangent to the wall planes, R* = R R_w/(R + R_w), with the same overlap on the
    column's axis; a law whose wall contacts conduct like 1/R_w (``yade-kern``) needs the
    sphere's R_w here, or the time scales and heat floor follow a wall it does not have.
    """
    mat = case.laws.material
    cold, hot = case.walls
    pair_gap, wall_gap = network.overlaps(positions, radii)
    pi, pj = network.pairs[:, 0], network.pairs[:, 1]
    normals = network.normals(positions) if network.n_pairs else np.zeros((0, 3))
    wall = [cold if s == 0 else hot for s in (0, 1)]
    side = network.wall_sides
    e_w = np.array([w.youngs_modulus for w in wall])[side]
    nu_w = np.array([w.poisson_ratio for w in wall])[side]
    k_w = np.array([w.conductivity for w in wall])[side]
    e, nu, k = mat.youngs_modulus, mat.poisson_ratio, mat.conductivity
    wp = network.wall_particles
    r_a = np.concatenate((radii[pi], radii[wp]))
    r_b = np.concatenate((radii[pj], np.full(wp.size, case.wall_radius)))
    gamma = np.concatenate((pair_gap, wall_gap))
    e_red = np.concatenate(
        (np.full(pi.size, float(reduced_modulus(e, nu, e, nu))), reduced_modulus(e, nu, e_w, nu_w))
    )
    k_b = np.concatenate((np.full(pi.size, k), k_w))
    touching = gamma > 0.0
    r_red = reduced_radius(r_a, r_b)
    g = np.where(touching, gamma, 0.0)
    h = np.where(touching, conductance(case.conductance, k, k_b, r_a, r_b, g), 0.0)
    return ContactState(
        i=np.concatenate((pi, wp)),
        j=np.concatenate((pj, np.full(wp.size, -1))),
        normal=np.concatenate((normals, np.tile([1.0, 0.0, 0.0], (wp.size, 1)))),
        overlap_m=g,
        force_N=4.0 / 3.0 * e_red * np.sqrt(r_red) * g**1.5,
        stiffness_N_m=2.0 * e_red * np.sqrt(r_red * g),
        conductance_W_K=h,
        wall_side=np.concatenate((np.full(pi.size, -1), side)),
    )


def _laplacian(n: int, i: NDArray, j: NDArray, weight: FloatArray) -> sp.csr_matrix:
    """Σ_c w_c (e_i − e_j)(e_i − e_j)ᵀ, with j = −1 (a wall, a Dirichlet node) adding w e_i e_iᵀ."""
    pair = j >= 0
    rows = np.concatenate((i, j[pair], i[pair], j[pair]))
    cols = np.concatenate((i, j[pair], j[pair], i[pair]))
    vals = np.concatenate((weight, weight[pair], -weight[pair], -weight[pair]))
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))


def _gershgorin(matrix: sp.csr_matrix, inertia: FloatArray) -> float:
    """Upper bound of the eigenvalues of diag(inertia)^{-1} · matrix (symmetrically scaled)."""
    s = sp.diags(1.0 / np.sqrt(inertia))
    scaled = abs(s @ matrix @ s)
    return float(np.max(np.asarray(scaled.sum(axis=1)).ravel()))


def _stiffness(n: int, state: ContactState, axes: tuple[int, ...]) -> sp.csr_matrix:
    """Σ_c k_c (n nᵀ) ⊗ (e_i − e_j)(e_i − e_j)ᵀ over the ``axes`` coordinates of every
    particle (degree of freedom p·len(axes) + a): the Hessian of the Hertz energy without its
    stress term. Block (a, b) is the ``_laplacian`` of k_c n_a n_b (a wall contact, n = +x,
    adds k_c n nᵀ at (i, i) only)."""
    nd = len(axes)
    rows, cols, vals = [], [], []
    for a, b in itertools.product(range(nd), repeat=2):
        weight = state.stiffness_N_m * state.normal[:, axes[a]] * state.normal[:, axes[b]]
        block = _laplacian(n, state.i, state.j, weight).tocoo()
        rows.append(block.row * nd + a)
        cols.append(block.col * nd + b)
        vals.append(block.data)
    size = n * nd
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)
    )


def _lowest(matrix: sp.csr_matrix, inertia: FloatArray) -> float:
    """Smallest eigenvalue of diag(inertia)^{-1} · matrix above round-off: zero modes (a
    frictionless particle's motion normal to all its contacts, a cluster's lateral slide)
    are skipped, the lowest ones searched in growing sets until one is not zero."""
    s = sp.diags(1.0 / np.sqrt(inertia))
    scaled = (s @ matrix @ s).tocsc()
    n = scaled.shape[0]
    floor = 1e-12 * _gershgorin(matrix, inertia)
    dense = n <= DENSE_LIMIT
    most = n if dense else n - 1  # eigsh finds fewer than n
    count = min(most, 8)
    while True:
        if dense:
            values = eigh(scaled.toarray(), eigvals_only=True, subset_by_index=[0, count - 1])
        else:
            values = eigsh(scaled, k=count, sigma=-floor, which="LM", return_eigenvectors=False)
        above = values[values > floor]
        if above.size:
            return float(above.min())
        if count == most:
            raise ParameterError(
                "the packing has no load-bearing mode: no particle is held between the walls"
            )
        count = min(4 * count, most)


def _connected(n: int, state: ContactState) -> NDArray[np.bool_]:
    """Particles with a contact path to a wall (the only ones that carry load and heat)."""
    touching = state.overlap_m > 0.0
    pair = (state.j >= 0) & touching
    graph = sp.csr_matrix((np.ones(int(pair.sum())), (state.i[pair], state.j[pair])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    walled = np.zeros(n, dtype=bool)
    walled[state.i[(state.j < 0) & touching]] = True
    return np.isin(label, label[walled])


@dataclass(frozen=True)
class Numerics:
    """Engine settings derived from a case (all SI).

    Attributes:
        timestep_s: Δt = timestep_safety · 2/ω_max, ω_max bounded by Gershgorin's theorem.
        mass_kg: mean particle mass m̄ (masses ρ 4/3 π R_ref³ are fixed; radii change).
        heat_capacity_scale: factor s_c on c_p; m c_p s_c is the heat capacity used.
        heat_capacity_J_kgK: the scaled c_p handed to the engine.
        thermal_stability: Δt λ_max bound of the explicit temperature update (stable < 2).
        damping_kg_s: viscous drag coefficient γ = 2 m̄ ω_min (force −γ v).
        omega_min_rad_s, omega_max_rad_s: lowest mode and bound of the highest mode.
        tau_thermal_s: slowest thermal relaxation time 1/λ_min with the scaled capacity.
        tau_mechanical_s: slowest mechanical relaxation time 1/ω_min.
        window_steps: steps between convergence checks (≥ half the slowest time).
        max_steps: step limit actually used (a multiple of window_steps).
        force_floor_N, heat_floor_W: absolute floors of the relative criteria: 10⁻³ of the
            initial state's mean wall force; the larger of 10⁻³ of its heat flow at the
            case's ΔT and its heat flow at 1 K (``HEAT_FLOOR_FRACTION``; a uniform case
            has no heat flow and is judged against the 1 K heat).
        initial_temperature_K: initial temperatures, linear in x between the walls at the
            packing's positions.
        masses_kg: every particle's mass.
    """

    timestep_s: float
    mass_kg: float
    heat_capacity_scale: float
    heat_capacity_J_kgK: float
    thermal_stability: float
    damping_kg_s: float
    omega_min_rad_s: float
    omega_max_rad_s: float
    tau_thermal_s: float
    tau_mechanical_s: float
    window_steps: int
    max_steps: int
    force_floor_N: float
    heat_floor_W: float
    initial_temperature_K: FloatArray = field(repr=False)
    masses_kg: FloatArray = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view."""
        d = asdict(self)
        d["initial_temperature_K"] = self.initial_temperature_K.tolist()
        d["masses_kg"] = self.masses_kg.tolist()
        return d


#: Floors of the relative convergence criteria, as fractions of the initial state's wall
#: force and of its wall heat at the case's ΔT; the heat floor is at least the heat at
#: 1 K. At a uniform temperature the wall heats are round-off: the explicit temperature
#: update stops where an increment falls below half an ulp of T, leaving wall particles
#: tens of ulps from the wall temperature (n = 500 bed at 340 K: 1.2e-13 W at each wall,
#: 3.6e-8 of 10⁻³ of the 1 K heat, so a tolerance below that could never be met; 3.6e-11 of
#: the 1 K heat). A temperature error of tolerance × 1 K is 10⁻⁹ K at tolerance 10⁻⁹.
FORCE_FLOOR_FRACTION = 1e-3
HEAT_FLOOR_FRACTION = 1e-3


def choose_numerics(case: DEMCase) -> Numerics:
    """Time step, heat-capacity scaling, damping, window and initial state for ``case``.

    The case's conductance law must be resolved (an engine's ``check_case`` does it).
    Raises ``ParameterError`` when nothing touches a wall and ``UnjammedError``
    (``analysis.models.network.load_path``) when no cluster of touching particles joins
    the two walls: such a case is refused before any engine runs.
    """
    mat = case.laws.material
    control = case.control
    packing = case.packing
    n = packing.n
    x = packing.positions
    lo, hi = packing.walls
    t0 = case.loads.t_cold + case.loads.delta_t * (x[:, 0] - lo) / (hi - lo)
    r0 = case.radius_at(t0)
    r_hot = case.radius_at(case.t_max_radius)
    reach = float(np.max(r_hot - packing.radii_ref).clip(min=0.0)) * 2.0
    network = ContactNetwork.build(packing, x, np.maximum(r0, r_hot), margin=reach)
    start = contact_state(case, network, x, r0)
    hottest = contact_state(case, network, x, r_hot)
    if not np.any((start.j < 0) & (start.overlap_m > 0.0)):
        raise ParameterError("no particle touches a wall in the initial state: nothing is loaded")
    load_path(packing)  # UnjammedError: no cluster of touching particles joins the walls
    masses = mat.density * 4.0 / 3.0 * math.pi * packing.radii_ref**3
    # stiffest state: contact by contact the larger of the initial and the hottest stiffness
    k_bound = _laplacian(
        n, start.i, start.j, np.maximum(start.stiffness_N_m, hottest.stiffness_N_m)
    )
    omega_max = math.sqrt(_gershgorin(k_bound, masses))
    dt = control.timestep_safety * 2.0 / omega_max

    moving = _connected(n, start)
    keep = np.flatnonzero(moving)
    axes = (0,) if case.lateral == "locked" else (0, 1, 2)
    dofs = (keep[:, None] * len(axes) + np.arange(len(axes))).ravel()
    k_start = _stiffness(n, start, axes)[dofs][:, dofs]
    omega_min = math.sqrt(_lowest(k_start, np.repeat(masses[keep], len(axes))))

    h_bound = _laplacian(
        n, start.i, start.j, np.maximum(start.conductance_W_K, hottest.conductance_W_K)
    )
    physical = masses * mat.heat_capacity
    bound_physical = _gershgorin(h_bound, physical)
    if control.heat_capacity_scale is None:
        scale = dt * bound_physical / (2.0 * control.thermal_safety)
    else:
        scale = control.heat_capacity_scale
    stability = dt * bound_physical / scale
    if stability >= 2.0:
        raise ParameterError(
            f"heat_capacity_scale {scale!r} makes the explicit temperature update unstable "
            f"(Δt λ_max ≤ {stability:.3g} must stay < 2); use a larger scale or the automatic one"
        )
    l_start = _laplacian(n, start.i, start.j, start.conductance_W_K)[keep][:, keep]
    capacity = physical[keep] * scale
    tau_thermal = 1.0 / _lowest(l_start, capacity)
    tau_mech = 1.0 / omega_min
    every = max(control.expansion_every, 1)
    window = every * max(1, math.ceil(0.5 * max(tau_thermal, tau_mech) / dt / every))
    limit = control.max_steps
    if limit is None:
        limit = math.ceil(200.0 * max(tau_thermal, tau_mech) / dt)
    window = min(window, max(every, limit - limit % every))
    limit = max(window, limit - limit % window)

    wall_force = float(np.sum(start.force_N[start.j < 0])) / 2.0
    heat_1k = _wall_heat(l_start, start, keep, 1.0)
    return Numerics(
        timestep_s=dt,
        mass_kg=float(np.mean(masses)),
        heat_capacity_scale=scale,
        heat_capacity_J_kgK=mat.heat_capacity * scale,
        thermal_stability=stability,
        damping_kg_s=2.0 * float(np.mean(masses)) * omega_min,
        omega_min_rad_s=omega_min,
        omega_max_rad_s=omega_max,
        tau_thermal_s=tau_thermal,
        tau_mechanical_s=tau_mech,
        window_steps=window,
        max_steps=limit,
        force_floor_N=FORCE_FLOOR_FRACTION * wall_force,
        heat_floor_W=heat_1k * max(HEAT_FLOOR_FRACTION * abs(case.loads.delta_t), 1.0),
        initial_temperature_K=t0,
        masses_kg=masses,
    )


def _wall_heat(
    laplacian: sp.csr_matrix, state: ContactState, keep: NDArray, delta_t: float
) -> float:
    """Heat flow Q through the initial network for a wall temperature difference ΔT.

    Solves L_H θ = b with θ = 0 at the cold wall and ΔT at the hot one; Q is the heat into
    the cold wall, Σ H_w θ over the cold wall contacts (for a chain Q = ΔT/Σ H_c⁻¹).
    """
    index = np.full(int(max(state.i.max(), keep.max())) + 1, -1)  # a particle may be only a j
    index[keep] = np.arange(keep.size)
    wall = state.j < 0
    hot = wall & (state.wall_side == 1)
    b = np.zeros(keep.size)
    np.add.at(b, index[state.i[hot]], state.conductance_W_K[hot] * delta_t)
    theta = np.atleast_1d(spsolve(laplacian.tocsc(), b))
    cold = wall & (state.wall_side == 0)
    return float(np.sum(state.conductance_W_K[cold] * theta[index[state.i[cold]]]))
