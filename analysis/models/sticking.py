"""The tangent response of a bed whose contacts stick: linear, exact, and the reference of
the frictional DEM's small increments (docs/assumptions.md F5).

A bed in force balance at a uniform temperature T (a ``NetworkResult`` of the frictionless
network solver: its contacts bear normal Hertz forces only) is given a Mindlin tangential
spring at every contact, unstretched in that state. For an increment small enough that no
contact reaches |F_t| = μ F_n the response is linear and does not depend on μ: this is the
sticking limit of Coulomb friction (``sticking=True``); without the springs it is the
frictionless tangent of the network solver (``sticking=False``).

Degrees of freedom: translations u_i, and with the springs rotations θ_i, of every
particle. Stiffness (Eq 3 differentiated; a = √(R* γ), E*, R* as in Eqs 4–5):

- normal, pair (branch b = x_j + s − x_i, n = b/|b|, force F): on Δu = u_j − u_i,
  K = k_n n nᵀ − (F/|b|)(I − n nᵀ), k_n = dF/dγ = 2 E* a;
- normal, wall: k_n e_x e_xᵀ on u_i;
- tangential (Mindlin, ``sticking``): energy ½ k_t |s|², k_t = 8 G* a,
  G* = [(2 − ν_m)/G_m + (2 − ν_n)/G_n]⁻¹ with G = E/(2(1 + ν)) (the ``same`` wall: the
  particle's own material), s the tangential slip of the contact point,
  s = (I − n nᵀ)(u_j − u_i) + n × (ℓ_i θ_i + ℓ_j θ_j) with the arms ℓ = R − γ/2 (so
  ℓ_i + ℓ_j = |b| and a rigid rotation of the pair does not slip); at a wall (fixed,
  n from the particle to the wall) s = −(I − n nᵀ) u_i + ℓ n × θ_i, ℓ = R − γ.

Loads, each solved as K q = f:

- heating by dT at the fixed gap: the radii grow by dR = α R_ref dT at fixed centres, so each contact's force grows by dF = k_n dγ + F dR*/(2 R*) (both γ and the
  prefactor √R* of Eq 3 grow): (∂σ/∂T)_L;
- the oedometric squeeze: the hot wall moves by −ε L and every spring is loaded by the
  displacements it causes: the stiffness (∂σ/∂ε)_T of a bed whose wall is pushed;
- the squeeze of the friction study (``reset``): the positions scaled affinely to the new
  gap, the springs set unstretched there, then relaxed, so only the non-affine part of the
  displacement loads them (the engines' protocol: a squeezed packing is a new case).

Without the springs both squeezes are the same linear problem. The wall stress change is
the mean of the two walls' force changes over the cross-section.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from analysis.contact import reduced_modulus
from analysis.geometry.packing import Packing
from analysis.materials import Material
from analysis.models.network import NetworkResult
from analysis.validation import ParameterError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Diagonal shift, relative to the mean diagonal, that removes the null modes (rattlers,
#: free spins, the lateral translation of a frictionless bed); loads have no part in them.
#: The rotations are carried as R̄ θ, so every diagonal entry is a stiffness in N/m.
_SHIFT = 1e-12
#: A smallest stiffness eigenvalue below −this × the mean normal contact stiffness marks an
#: unstable state (above it, down to −1e-8 N/m at n = 300, is the eigensolver's round-off on
#: the null modes).
_UNSTABLE = 1e-9
#: Largest relative difference of the state's contact forces from Hertz's with
#: ``material`` (a state of another material, wall model or normal law is refused).
_FORCE_RTOL = 1e-9


class UnstableStateError(ParameterError):
    """The frictionless state has a negative stiffness mode: it has no tangent."""


def mindlin_modulus(e_m: float, nu_m: float, e_n: float, nu_n: float) -> float:
    """G* = [(2 − ν_m)/G_m + (2 − ν_n)/G_n]⁻¹, G = E/(2(1 + ν)): Mindlin's k_t = 8 G* a."""
    g_m, g_n = e_m / (2.0 * (1.0 + nu_m)), e_n / (2.0 * (1.0 + nu_n))
    return 1.0 / ((2.0 - nu_m) / g_m + (2.0 - nu_n) / g_n)


@dataclass(frozen=True)
class TangentResponse:
    """Tangent properties of a bed at one state (SI units).

    Attributes:
        sticking: whether the contacts carry Mindlin springs (else frictionless).
        thermal_stress_coefficient_Pa_per_K: (∂σ/∂T)_L at the fixed gap.
        stiffness_Pa: (∂σ/∂ε)_T of the oedometric squeeze (the wall pushed).
        reset_stiffness_Pa: (∂σ/∂ε)_T of the friction study's squeeze (affine map, springs
            unstretched there, relaxed); equals ``stiffness_Pa`` without springs.
    """

    sticking: bool
    thermal_stress_coefficient_Pa_per_K: float
    stiffness_Pa: float
    reset_stiffness_Pa: float

    @property
    def tangent_beta_per_K(self) -> float:
        """(∂σ/∂T)_L/(∂σ/∂ε)_T: the tangent thermal strain per kelvin at constant σ."""
        return self.thermal_stress_coefficient_Pa_per_K / self.stiffness_Pa

    @property
    def reset_tangent_beta_per_K(self) -> float:
        """(∂σ/∂T)_L over the friction study's squeeze stiffness (its ``tangent_beta``)."""
        return self.thermal_stress_coefficient_Pa_per_K / self.reset_stiffness_Pa


def _skew(n: FloatArray) -> FloatArray:
    """[n]×, the (m, 3, 3) matrices with [n]× v = n × v."""
    z = np.zeros((len(n), 3, 3))
    z[:, 0, 1], z[:, 0, 2], z[:, 1, 2] = -n[:, 2], n[:, 1], -n[:, 0]
    return z - np.transpose(z, (0, 2, 1))


def _outer(n: FloatArray) -> FloatArray:
    return n[:, :, None] * n[:, None, :]


def _dofs(particles: IntArray, first: int, dof: int) -> IntArray:
    """(m, 3) global indices of components first..first+2 of each particle."""
    return particles[:, None] * dof + first + np.arange(3)


class _Blocks:
    """COO assembly of dense per-contact blocks into one sparse matrix."""

    def __init__(self) -> None:
        self.rows: list[IntArray] = []
        self.cols: list[IntArray] = []
        self.vals: list[FloatArray] = []

    def add(self, blocks: FloatArray, index: IntArray) -> None:
        p = index.shape[1]
        self.rows.append(np.repeat(index, p, axis=1).ravel())
        self.cols.append(np.tile(index, (1, p)).ravel())
        self.vals.append(blocks.ravel())

    def matrix(self, size: int) -> sp.csc_matrix:
        data = (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols)))
        return sp.csc_matrix(data, shape=(size, size))


def tangent_response(
    packing: Packing, state: NetworkResult, material: Material, *, sticking: bool
) -> TangentResponse:
    """The tangent (∂σ/∂T)_L and both squeeze stiffnesses of ``state`` (module docstring).

    ``state`` is the network solver's state of ``packing`` (same particles, gap and walls)
    at a uniform temperature, Hertz contacts, every particle and both walls (``same``) of
    ``material``, whose properties are constant. Raises ``ParameterError`` for a state with a
    temperature gradient, a material with tables, contact forces that are not this
    material's Hertz forces, and (``sticking=False``, ``UnstableStateError``) a state that
    is not a stable minimum
    (the network solver's ``min_eigenvalue_N_m`` below −10⁻⁹ of the mean contact stiffness:
    a frictionless bed there has no tangent; the springs may still hold it).
    """
    temps = np.asarray(state.temperatures_K, dtype=float)
    if not (state.t_cold_K == state.t_hot_K and np.all(temps == state.t_cold_K)):
        raise ParameterError(
            "tangent_response needs a state at one uniform temperature, got walls at "
            f"{state.t_cold_K!r} K and {state.t_hot_K!r} K"
        )
    tables = [f for f in dataclasses.fields(material) if f.name.endswith("_table")]
    if any(getattr(material, f.name) is not None for f in tables):
        raise ParameterError(
            f"tangent_response needs constant properties; material {material.name} has tables"
        )
    n = len(state.radii_m)
    dof = 6 if sticking else 3
    x, r = np.asarray(state.positions_m), np.asarray(state.radii_m)
    e, nu = material.youngs_modulus, material.poisson_ratio
    e_red = float(reduced_modulus(e, nu, e, nu))
    g_red = mindlin_modulus(e, nu, e, nu)
    dr = material.expansion * np.asarray(packing.radii_ref, dtype=float)  # dR/dT (R(T) law)
    scale = float(np.mean(r))  # rotations carried as R̄ θ

    # pair contacts
    i, j = state.pairs[:, 0], state.pairs[:, 1]
    b = x[j] + state.shifts_m - x[i]
    dist = np.linalg.norm(b, axis=1)
    normal = b / dist[:, None]
    gamma = np.asarray(state.overlaps_m, dtype=float)
    r_red = r[i] * r[j] / (r[i] + r[j])
    a = np.sqrt(r_red * gamma)
    force = 4.0 / 3.0 * e_red * np.sqrt(r_red) * gamma**1.5
    k_n = 2.0 * e_red * a
    # wall contacts, n from the particle to the wall
    wp, side = state.wall_particles, state.wall_sides
    wgamma = np.asarray(state.wall_overlaps_m, dtype=float)
    wa = np.sqrt(r[wp] * wgamma)
    wforce = 4.0 / 3.0 * e_red * np.sqrt(r[wp]) * wgamma**1.5
    wk_n = 2.0 * e_red * wa
    wnormal = np.zeros((len(wp), 3))
    wnormal[:, 0] = np.where(side == 1, 1.0, -1.0)
    floor = -_UNSTABLE * float(np.mean(k_n))
    if not sticking and not state.min_eigenvalue_N_m >= floor:
        raise UnstableStateError(
            "the frictionless state is not a stable minimum (smallest stiffness eigenvalue "
            f"{state.min_eigenvalue_N_m:.3g} N/m < {floor:.3g} N/m, {_UNSTABLE:g} of the mean "
            "contact stiffness): it has no tangent response"
        )
    for name, mine, theirs in (
        ("pair", force, state.forces_N),
        ("wall", wforce, state.wall_forces_N),
    ):
        miss = np.abs(mine - np.asarray(theirs, dtype=float))
        if miss.size and not miss.max() <= _FORCE_RTOL * float(np.mean(force)):
            raise ParameterError(
                f"the state's {name} contact forces are not Hertz forces of {material.name} "
                f"(largest difference {miss.max():.3g} N): tangent_response models Hertz "
                "contacts, one material and walls of that material"
            )

    eye = np.eye(3)
    proj = eye - _outer(normal)
    k_pair = k_n[:, None, None] * _outer(normal) - (force / dist)[:, None, None] * proj
    iu, ju, wu = _dofs(i, 0, dof), _dofs(j, 0, dof), _dofs(wp, 0, dof)
    normal_part = _Blocks()
    normal_part.add(np.block([[k_pair, -k_pair], [-k_pair, k_pair]]), np.hstack([iu, ju]))
    normal_part.add(wk_n[:, None, None] * _outer(wnormal), wu)
    k_normal = normal_part.matrix(n * dof)
    stiffness = k_normal
    if sticking:
        springs = _Blocks()
        k_t = 8.0 * g_red * a
        skew = _skew(normal)
        arm_i, arm_j = (r[i] - gamma / 2.0) / scale, (r[j] - gamma / 2.0) / scale
        slip = np.concatenate(
            [-proj, proj, arm_i[:, None, None] * skew, arm_j[:, None, None] * skew], axis=2
        )
        index = np.hstack([iu, ju, _dofs(i, 3, dof), _dofs(j, 3, dof)])
        springs.add(k_t[:, None, None] * np.einsum("mki,mkj->mij", slip, slip), index)
        wslip = np.concatenate(
            [-(eye - _outer(wnormal)), ((r[wp] - wgamma) / scale)[:, None, None] * _skew(wnormal)],
            axis=2,
        )
        wk_t = 8.0 * g_red * wa
        springs.add(
            wk_t[:, None, None] * np.einsum("mki,mkj->mij", wslip, wslip),
            np.hstack([wu, _dofs(wp, 3, dof)]),
        )
        stiffness = stiffness + springs.matrix(n * dof)
    shift = _SHIFT * float(stiffness.diagonal().mean())
    lu = spla.splu((stiffness + shift * sp.identity(n * dof, format="csc")).tocsc())

    def wall_stress(q: FloatArray, wall_dr: FloatArray, wall_move: float) -> float:
        """Mean wall force change over the cross-section for displacements ``q``, radius
        changes ``wall_dr`` of the wall particles and a hot-wall move ``wall_move``."""
        ux = q.reshape(n, dof)[wp, 0]
        prefactor = wforce * wall_dr / (2.0 * r[wp])
        hot = wk_n * (wall_dr + ux - wall_move) + prefactor
        cold = wk_n * (wall_dr - ux) + prefactor
        change = 0.5 * (hot[side == 1].sum() + cold[side == 0].sum())
        return float(change / packing.cross_section)

    # heating: the contact forces grow at fixed centres
    dr_red = (dr[i] * r[j] ** 2 + dr[j] * r[i] ** 2) / (r[i] + r[j]) ** 2
    df = k_n * (dr[i] + dr[j]) + force * dr_red / (2.0 * r_red)
    dwf = wk_n * dr[wp] + wforce * dr[wp] / (2.0 * r[wp])
    load = np.zeros((n, dof))
    np.add.at(load[:, :3], i, -df[:, None] * normal)
    np.add.at(load[:, :3], j, df[:, None] * normal)
    np.add.at(load[:, :3], wp, -dwf[:, None] * wnormal)
    thermal = wall_stress(lu.solve(load.ravel()), dr[wp], 0.0)

    # oedometric squeeze per unit strain: the hot wall moves by −L
    move = -packing.gap
    hot = side == 1
    push = np.zeros((n, dof))
    np.add.at(push[:, 0], wp[hot], wk_n[hot] * move)
    oedometric = wall_stress(lu.solve(push.ravel()), np.zeros(len(wp)), move)

    # the study's squeeze: affine map (x scaled about the cold wall), springs reset there
    affine = np.zeros((n, dof))
    affine[:, 0] = -(x[:, 0] - packing.box_lo[0])
    imbalance = push.ravel() - k_normal @ affine.ravel()
    q = affine.ravel() + lu.solve(imbalance)
    reset = wall_stress(q, np.zeros(len(wp)), move)
    return TangentResponse(sticking, thermal, oedometric, reset)


def tangent_pair(
    packing: Packing, state: NetworkResult, material: Material
) -> tuple[TangentResponse | None, TangentResponse]:
    """The frictionless and the sticking ``tangent_response`` of ``state``; the frictionless
    one None where the state is unstable (``UnstableStateError``), the springs' still given."""
    rough = tangent_response(packing, state, material, sticking=True)
    try:
        smooth = tangent_response(packing, state, material, sticking=False)
    except UnstableStateError:
        return None, rough
    return smooth, rough
