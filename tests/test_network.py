"""The contact-network solver: exact reduction to the chain PMA, invariants, failures."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from random_beds import generated_bed

from analysis.contact import CONDUCTANCE_LAWS
from analysis.geometry.network import ContactNetwork
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304, Material
from analysis.models import network
from analysis.models.network import (
    NetworkConvergenceError,
    UnjammedError,
    WallOverlapError,
    _bed,
    _contacts,
    _held_stiffness,
    _moving_dofs,
    _net_force,
    _rearrangements,
    _wall_residual,
    hertz_energy,
    hertz_energy_change,
    load_path,
    lowest_eigenvalue,
    solve_network,
)
from analysis.models.pma import Chain, solve_pma
from analysis.validation import ParameterError

R = 1e-3
N = 10
T1 = 300.0
CASES = [(eps, dt) for eps in (0.005, 0.05) for dt in (40.0, 1000.0)]
KEYS = {
    "force_cold_N",
    "force_hot_N",
    "force_N",
    "heat_cold_W",
    "heat_hot_W",
    "heat_W",
    "temperatures_K",
    "positions_m",
    "radii_m",
    "n_contacts",
    "n_wall_contacts",
    "rattlers",
    "rearrangements",
    "residuals",
}


def chain_packing(radii: np.ndarray, strain: float) -> Packing:
    """A chain of touching spheres along x, compressed affinely between walls at 0 and L."""
    x = (np.cumsum(radii) * 2 - radii) * (1 - strain)
    gap = 2 * radii.sum() * (1 - strain)
    yz = np.full(radii.size, 2 * radii.max())
    return Packing(
        np.column_stack((x, yz, yz)),
        radii,
        np.ones(radii.size, int),
        (0, 0, 0),
        (gap, 4 * radii.max(), 4 * radii.max()),
        (False, False, False),
    )


def sc_bed(ny: int, nz: int, strain: float, pitch: float) -> Packing:
    """ny × nz periodic columns of N spheres of radius R (touching columns at pitch 2R)."""
    x = (2 * np.arange(N) + 1) * R * (1 - strain)
    jy, jz = np.meshgrid(np.arange(ny), np.arange(nz), indexing="ij")
    yz = (np.column_stack((jy.ravel(), jz.ravel())) + 0.5) * pitch
    pos = np.column_stack((np.tile(x, ny * nz), np.repeat(yz, N, axis=0)))
    return Packing(
        pos,
        np.full(pos.shape[0], R),
        np.ones(pos.shape[0], int),
        (0, 0, 0),
        (2 * N * R * (1 - strain), ny * pitch, nz * pitch),
    )


def assert_equals_pma(res, pma, columns: int = 1, tol: float = 1e-10) -> None:
    for f in (res.force_cold_N, res.force_hot_N):
        assert f / columns == pytest.approx(pma.force_N, rel=tol, abs=0)
    for q in (res.heat_cold_W, res.heat_hot_W):
        assert q / columns == pytest.approx(pma.heat_W, rel=tol, abs=0)
    x = res.positions_m[:, 0].reshape(columns, N)
    t = res.temperatures_K.reshape(columns, N)
    assert np.max(np.abs(x / pma.positions_m - 1)) <= tol
    assert np.max(np.abs(t / pma.temperatures_K - 1)) <= tol
    assert res.radii_m.reshape(columns, N) == pytest.approx(
        np.tile(pma.radii_m, (columns, 1)), rel=tol, abs=0
    )


@pytest.mark.parametrize("law", CONDUCTANCE_LAWS)
@pytest.mark.parametrize("wall", ["same", "rigid"])
@pytest.mark.parametrize(("strain", "dt"), CASES)
def test_chain_equals_pma(strain, dt, wall, law):
    res = solve_network(
        chain_packing(np.full(N, R), strain),
        STAINLESS_304,
        T1,
        T1 + dt,
        wall=wall,
        conductance_law=law,
        lateral="locked",
        path="sudden",
        rtol=1e-12,
    )
    pma = solve_pma(
        Chain.uniform(N, R, STAINLESS_304),
        strain,
        T1,
        T1 + dt,
        wall=wall,
        conductance_law=law,
        rtol=1e-13,
    )
    assert_equals_pma(res, pma)
    assert max(res.residuals.values()) <= 1e-12
    assert res.rattlers.size == 0
    assert res.rearrangements == ()
    assert res.min_eigenvalue_N_m > 0.0


@pytest.mark.parametrize(("strain", "dt"), CASES)
def test_quasi_static_path_equals_sudden_on_a_chain(strain, dt):
    p = chain_packing(np.full(N, R), strain)
    slow = solve_network(p, STAINLESS_304, T1, T1 + dt, lateral="locked", max_step=100.0)
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), strain, T1, T1 + dt, rtol=1e-13)
    assert slow.increments == int(np.ceil(dt / 100.0))
    assert_equals_pma(slow, pma)
    assert slow.rearrangements == ()
    assert slow.contact_changes == ()
    # the affinely placed chain is out of balance against walls of its own material
    assert slow.relaxed_at_t_ref
    assert slow.relaxation_m > 0.0


@pytest.mark.parametrize("wall", ["same", "rigid"])
@pytest.mark.parametrize(("strain", "dt"), CASES)
@pytest.mark.parametrize(("ny", "pitch"), [(3, 2.5 * R), (2, 2 * R), (3, 2 * R)])
def test_simple_cubic_bed_equals_pma(ny, pitch, strain, dt, wall):
    bed = sc_bed(ny, 2, strain, pitch)
    res = solve_network(
        bed, STAINLESS_304, T1, T1 + dt, wall=wall, lateral="locked", path="sudden", rtol=1e-11
    )
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), strain, T1, T1 + dt, wall=wall, rtol=1e-13)
    assert_equals_pma(res, pma, columns=2 * ny)
    lateral = (
        np.abs(res.positions_m[res.pairs[:, 1]] + res.shifts_m - res.positions_m[res.pairs[:, 0]])[
            :, 0
        ]
        < 0.5 * R
    )
    if pitch == 2 * R:
        # heating closes the lateral contacts (two images per pair along a 2-wide axis)
        # per layer ny × 2 along y (a ring, or 2 images when ny = 2), 2 images × ny along z
        assert lateral.sum() == N * 4 * ny
        assert res.stress_Pa[1, 1] > 0.0
        assert res.stress_Pa[2, 2] > 0.0
    else:
        assert lateral.sum() == 0
        assert res.stress_Pa[1, 1] == 0.0
    assert res.stress_Pa[0, 0] == pytest.approx(res.force_N / bed.cross_section, rel=1e-9)


@settings(max_examples=15, deadline=None)
@given(
    radii=st.lists(st.floats(0.9, 1.1), min_size=2, max_size=8),
    strain=st.floats(0.002, 0.05),
    # |ΔT| ≥ 5 K: temperatures are carried as absolute doubles, so the heat residual relative
    # to Q has a floor of about ulp(T)/(T drop per contact)
    dt=st.one_of(st.floats(-100.0, -5.0), st.floats(5.0, 800.0)),
)
def test_polydisperse_chain_mirror_and_pma(radii, strain, dt):
    r = np.array(radii) * R
    p = chain_packing(r, strain)
    res = solve_network(p, STAINLESS_304, T1, T1 + dt, lateral="locked", path="sudden", rtol=1e-11)
    pma = solve_pma(Chain.of(r, [STAINLESS_304] * r.size), strain, T1, T1 + dt, rtol=1e-13)
    assert res.force_N == pytest.approx(pma.force_N, rel=1e-10)
    assert res.temperatures_K == pytest.approx(pma.temperatures_K, rel=1e-10)
    # mirror: reflect x and swap the wall temperatures (T_ref kept): same force, mirrored T
    m = Packing(
        np.column_stack((p.gap - p.positions[:, 0], p.positions[:, 1:]))[::-1],
        r[::-1],
        p.types,
        p.box_lo,
        p.box_hi,
        p.periodic,
    )
    mir = solve_network(
        m, STAINLESS_304, T1 + dt, T1, t_ref=T1, lateral="locked", path="sudden", rtol=1e-11
    )
    assert mir.force_N == pytest.approx(res.force_N, rel=1e-10)
    assert mir.heat_W == pytest.approx(-res.heat_W, rel=1e-9)
    assert mir.temperatures_K[::-1] == pytest.approx(res.temperatures_K, rel=1e-10)


def random_bed(seed: int, cells: int = 3, squeeze: float = 0.005) -> Packing:
    """A seeded polydisperse (±10 %) jittered FCC bed, squeezed along x, periodic in y, z."""
    rng = np.random.default_rng(seed)
    a = 2 * np.sqrt(2) * R
    base = np.array([[0, 0, 0], [0, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 0.5, 0]])
    grid = np.array(np.meshgrid(*[np.arange(cells)] * 3, indexing="ij")).reshape(3, -1).T
    pos = ((grid[:, None, :] + base[None]) * a).reshape(-1, 3) + a / 4
    pos += rng.normal(0, 0.02 * R, pos.shape)
    pos[:, 0] *= 1 - squeeze
    gap = cells * a * (1 - squeeze)
    pos[:, 0] = np.clip(pos[:, 0], 0.3 * R, gap - 0.3 * R)
    n = pos.shape[0]
    return Packing(
        pos, R * rng.uniform(0.9, 1.1, n), np.ones(n, int), (0, 0, 0), (gap, cells * a, cells * a)
    )


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_packing_balances(seed):
    p = random_bed(seed)
    relaxed = solve_network(p, STAINLESS_304, T1, T1)
    assert relaxed.relaxed_at_t_ref
    assert max(relaxed.residuals.values()) <= 1e-10
    # the relaxed state is a fixed point: solving from it needs no relaxation
    again = solve_network(p.with_positions(relaxed.positions_m), STAINLESS_304, T1, T1)
    assert not again.relaxed_at_t_ref
    hot = solve_network(p.with_positions(relaxed.positions_m), STAINLESS_304, T1, T1 + 500.0)
    assert max(hot.residuals.values()) <= 1e-10
    assert hot.force_cold_N == pytest.approx(hot.force_hot_N, rel=1e-9)
    assert hot.heat_cold_W == pytest.approx(hot.heat_hot_W, rel=1e-9)
    assert hot.force_N > relaxed.force_N  # the confined bed's thermal stress
    joined = ~np.isin(p.ids, hot.rattlers)
    assert np.all(hot.temperatures_K[joined] > T1)
    assert np.all(hot.temperatures_K < T1 + 500.0)
    assert np.all(hot.temperatures_K[~joined] == T1)  # rattlers keep T_ref
    assert hot.min_eigenvalue_N_m > 0.0
    d = hot.to_dict()
    assert set(d) >= KEYS
    assert d["n_contacts"] == hot.pairs.shape[0]
    assert len(d["positions_m"]) == p.n


def test_materials_by_type_and_rigid_wall_bounds():
    p = chain_packing(np.full(4, R), 0.01)
    two = Packing(p.positions, p.radii_ref, [1, 2, 1, 2], p.box_lo, p.box_hi, p.periodic)
    soft = Material("soft", 70e9, 0.33, 200.0, 23e-6)
    res = solve_network(
        two, {1: STAINLESS_304, 2: soft}, T1, T1 + 100, lateral="locked", rtol=1e-12, path="sudden"
    )
    mats = [STAINLESS_304, soft, STAINLESS_304, soft]
    pma = solve_pma(Chain.of(p.radii_ref, mats), 0.01, T1, T1 + 100, rtol=1e-13)
    assert res.force_N == pytest.approx(pma.force_N, rel=1e-10)
    assert res.heat_W == pytest.approx(pma.heat_W, rel=1e-10)
    with pytest.raises(ParameterError, match=r"materials missing for particle types \[2\]"):
        solve_network(two, {1: STAINLESS_304}, T1, T1)


def test_unjammed_packing_is_refused():
    p = chain_packing(np.full(4, R), 0.01)
    loose = Packing(
        p.positions * [0.9, 1, 1],
        p.radii_ref,
        p.types,
        p.box_lo,
        (p.gap * 1.2, *p.box_hi[1:]),
        p.periodic,
    )
    with pytest.raises(UnjammedError, match="no load path between the walls") as refused:
        solve_network(loose, STAINLESS_304, T1, T1 + 10, lateral="locked")
    assert refused.value.positions.shape == loose.positions.shape  # where it was found
    assert np.isfinite(refused.value.positions).all()


def test_particle_on_a_wall_is_refused():
    p = chain_packing(np.full(3, R), 0.01)
    pos = p.positions.copy()
    pos[0, 0] = 0.0
    with pytest.raises(WallOverlapError, match="particle 1 overlaps a wall by its radius"):
        solve_network(p.with_positions(pos), STAINLESS_304, T1, T1)


def test_non_convergence_names_the_residual():
    with pytest.raises(NetworkConvergenceError, match=r"force residual .* heat residual"):
        solve_network(
            chain_packing(np.full(N, R), 0.05),
            STAINLESS_304,
            T1,
            T1 + 500,
            lateral="locked",
            max_iter=1,
        )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"path": "fast"}, "unknown path"),
        ({"lateral": "x"}, "unknown lateral"),
        ({"wall": "soft"}, "unknown wall"),
        ({"conductance_law": "x"}, "unknown conductance"),
        ({"max_step": 0.0}, "max_step must be > 0"),
        ({"t_ref": -1.0}, "t_ref must be > 0 K"),
        ({"wall_stress": 0.0}, "wall_stress must be > 0"),
        ({"wall_stress": 1e6, "area": -1.0}, "area must be > 0"),
        ({"area": 1e-6}, "area is the A of wall_stress"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        solve_network(chain_packing(np.full(3, R), 0.01), STAINLESS_304, T1, T1, **kwargs)


@pytest.mark.parametrize("path", ["sudden", "quasi-static"])
@pytest.mark.parametrize(("strain", "dt"), CASES)
def test_a_dead_loaded_chain_settles_at_the_pma_gap_that_carries_its_load(strain, dt, path):
    """The hot wall under the PMA's force at ε, started at 0.6 ε, ends at the PMA's gap."""
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), strain, T1, T1 + dt, rtol=1e-13)
    start = chain_packing(np.full(N, R), 0.6 * strain)
    area = 4 * R**2
    res = solve_network(
        start,
        STAINLESS_304,
        T1,
        T1 + dt,
        lateral="locked",
        path=path,
        rtol=1e-12,
        wall_stress=pma.force_N / area,
        area=area,
    )
    assert res.walls_m[0] == 0.0
    assert res.walls_m[1] == pytest.approx(2 * N * R * (1 - strain), rel=1e-12, abs=0)
    assert res.force_hot_N == pytest.approx(pma.force_N, rel=1e-12, abs=0)
    assert_equals_pma(res, pma)
    assert res.min_eigenvalue_N_m > 0.0
    assert res.to_dict()["walls_m"] == list(res.walls_m)


def test_a_dead_loaded_random_bed_is_a_fixed_gap_state_at_its_gap():
    """Under 1.3 × its stress the stored bed settles at a smaller gap; the fixed-gap solve
    at that gap from the settled state stays there (and carries the load)."""
    bed = generated_bed()
    area = bed.cross_section
    sigma0 = solve_network(bed, STAINLESS_304, T1, T1, path="sudden").force_N / area
    held = solve_network(bed, STAINLESS_304, T1, T1, path="sudden", wall_stress=1.3 * sigma0)
    assert held.force_hot_N / area == pytest.approx(1.3 * sigma0, rel=1e-10, abs=0)
    assert held.force_cold_N / area == pytest.approx(1.3 * sigma0, rel=1e-10, abs=0)
    gap = held.walls_m[1] - held.walls_m[0]
    assert gap < bed.gap
    settled = Packing(
        bed.wrap(held.positions_m),
        bed.radii_ref,
        bed.types,
        bed.box_lo,
        (held.walls_m[1], bed.box_hi[1], bed.box_hi[2]),
        bed.periodic,
    )
    fixed = solve_network(settled, STAINLESS_304, T1, T1, path="sudden")
    assert fixed.force_N == pytest.approx(held.force_N, rel=1e-10, abs=0)
    moved = np.abs(fixed.positions_m - settled.positions).max()
    assert moved <= 1e-12 * R
    assert held.min_eigenvalue_N_m > 0.0


def test_the_held_stiffness_is_the_derivative_of_the_held_forces():
    """K of the particles and the loaded hot wall (``_held_stiffness``) against central
    differences of (f, F_hot − P) along a random direction."""
    bed = generated_bed()
    b = _bed(bed, STAINLESS_304, "same", "batchelor-obrien", "free", T1, T1)
    b = replace(b, load=0.5)
    r = bed.radii_ref
    net = ContactNetwork.build(bed, margin=0.1 * R, walls=bed.walls)
    x = bed.positions
    c = _contacts(b, net, x, r)
    dof = _moving_dofs(b, net, c)
    k = _held_stiffness(b, net, c, dof, dense=True)
    v = np.random.default_rng(3).standard_normal(dof.size + 1)
    h = 1e-6 * float(c.gamma[c.gamma > 0].mean())

    def forces(e: float) -> np.ndarray:
        move = np.zeros(x.size)
        move[dof] = e * h * v[:-1]
        moved = replace(net, walls=(net.walls[0], net.walls[1] + e * h * v[-1]))
        cc = _contacts(b, moved, x + move.reshape(-1, 3), r)
        f = _net_force(moved, cc).ravel()[dof]
        return np.append(f, _wall_residual(moved, cc, b.load))

    derivative = (forces(-1.0) - forces(1.0)) / (2 * h)  # K = −d(force)/dx
    assert derivative == pytest.approx(k @ v, rel=1e-6, abs=1e-6 * np.abs(k @ v).max())


def test_hertz_energy_change_keeps_its_digits():
    """U(γ + Δγ) − U(γ) formed without cancellation: the direct difference where Δγ is large,
    F Δγ (1 + Δγ/(4γ)) where it is tiny against γ, and the opening/closing branches exact."""
    e, r, g = np.array([1.2e11]), np.array([5e-4]), np.array([1e-5])
    big = np.array([3e-6])
    assert hertz_energy_change(e, r, g, big) == pytest.approx(
        hertz_energy(e, r, g + big) - hertz_energy(e, r, g), rel=1e-14
    )
    tiny = np.array([1e-17])  # the direct difference of two energies keeps no digit here
    force = 4.0 / 3.0 * e * np.sqrt(r) * g**1.5
    assert hertz_energy_change(e, r, g, tiny) == pytest.approx(force * tiny, rel=1e-10)
    assert hertz_energy_change(e, r, g, -2 * g) == pytest.approx(-hertz_energy(e, r, g), rel=1e-15)
    assert hertz_energy_change(e, r, -g, 2 * g) == pytest.approx(hertz_energy(e, r, g), rel=1e-15)


def test_rearrangement_needs_a_negative_mode_and_a_jump():
    """The event rule on a recorded path: (wall temperatures, negative modes met from the
    natural start, largest displacement of a load-bearing particle) per increment."""
    walls = [(T1, T1 + 25.0 * k) for k in range(1, 9)]
    moves = [3.0e-6, 3.1e-6, 3.2e-6, 5.0e-5, 3.3e-6, 3.4e-6, 6.0e-6, 3.5e-6]
    modes = [0, 2, 0, 1, 0, 0, 1, 0]  # 2nd: a mode, no jump; 7th: a mode, 1.8x the median
    (event,) = _rearrangements(list(zip(walls, modes, moves, strict=True)))
    assert (event.t_cold_K, event.t_hot_K, event.negative_modes) == (T1, T1 + 100.0, 1)
    assert event.displacement_m == 5.0e-5
    assert event.typical_m == pytest.approx(np.median([3.1e-6, 3.2e-6, 3.3e-6, 3.4e-6]))
    # a jump on a positive-definite path (contacts closing on the branch) is no event
    assert _rearrangements(list(zip(walls, [0] * 8, moves, strict=True))) == []
    # nor is anything on a path of one increment (the sudden start)
    assert _rearrangements([((T1, T1 + 1000.0), 3, 1e-3)]) == []


def test_touching_lattice_heated_quasi_statically_does_not_rearrange():
    """Heating the touching simple-cubic bed closes every lateral contact on the way (contact
    changes), yet the branch never ends: no rearrangement, and the path equals the sudden
    state and the PMA."""
    bed = sc_bed(2, 2, 0.005, 2 * R)
    slow = solve_network(bed, STAINLESS_304, T1, T1 + 1000.0, lateral="locked", max_step=50.0)
    fast = solve_network(bed, STAINLESS_304, T1, T1 + 1000.0, lateral="locked", path="sudden")
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), 0.005, T1, T1 + 1000.0, rtol=1e-13)
    assert slow.increments == 20
    assert slow.rearrangements == ()
    assert sum(c.closed for c in slow.contact_changes) == N * 4 * 2
    assert_equals_pma(slow, pma, columns=4)
    assert slow.force_N == pytest.approx(fast.force_N, rel=1e-10)


def test_generated_bed_rearranges_on_the_quasi_static_path():
    """A seeded 30-sphere generated bed heated 300 → 1300 K: its branch ends at T2 = 1075 K
    (negative modes met and a displacement far beyond the branch's own motion), and the
    quasi-static state is not the sudden one (the path matters). Measured: events at 1075,
    1100 and 1200 K (171×, 121×, 13× the neighbouring increments' motion), F = 630 N against
    1776 N sudden."""
    from analysis.geometry.generate import PackingSpec, generate_packing

    bed = generate_packing(PackingSpec(n=30, seed=4, strain=0.02)).packing
    slow = solve_network(bed, STAINLESS_304, T1, 1300.0)
    fast = solve_network(bed, STAINLESS_304, T1, 1300.0, path="sudden")
    assert max(slow.residuals.values()) <= 1e-10
    assert max(fast.residuals.values()) <= 1e-10
    first = slow.rearrangements[0]
    assert (first.t_cold_K, first.t_hot_K) == (T1, 1075.0)
    assert first.negative_modes > 0
    assert first.displacement_m > 100.0 * first.typical_m
    assert fast.rearrangements == ()
    assert abs(slow.force_N / fast.force_N - 1.0) > 0.1
    d = slow.to_dict()["rearrangements"][0]
    assert d["t_hot_K"] == 1075.0
    assert d["displacement_m"] == first.displacement_m


def test_large_systems_take_the_levenberg_step_by_conjugate_gradients(monkeypatch):
    """Above ``LEVENBERG_CG_DOFS`` an indefinite stiffness's Levenberg step (K + μI)⁻¹f is
    solved by CG instead of the shifted LUs. With every system routed through the sparse
    model and CG's Newton attempt (``DIRECT_DOFS`` = 0), a seeded 30-sphere bed heated
    suddenly 300 → 700 K reaches the same state both ways, through tens of Levenberg steps
    each and no LU on the CG route. Measured: 30 and 30 shifted steps, positions equal to
    9·10⁻¹⁴ R, force to 6·10⁻¹³."""
    from analysis.geometry.generate import PackingSpec, generate_packing

    bed = generate_packing(PackingSpec(n=30, seed=1, strain=0.02)).packing
    shifts: list[float] = []
    factorised: list[int] = []  # LUs of the relaxation's models (not of λ_min at the end)
    inertia = network._inertia

    class Recorded(network._SparseModel):
        def __init__(self, *args: object) -> None:
            shifts.append(math.nan)  # in a model
            super().__init__(*args)
            shifts[-1] = self.shift

    def counted(k: sp.csc_matrix) -> tuple[object, int]:
        if shifts and math.isnan(shifts[-1]):
            factorised.append(k.shape[0])
        return inertia(k)

    monkeypatch.setattr(network, "_SparseModel", Recorded)
    monkeypatch.setattr(network, "_inertia", counted)
    monkeypatch.setattr(network, "DENSE_EIGEN", 0)
    monkeypatch.setattr(network, "DIRECT_DOFS", 0)
    states, levenberg, lus = [], [], []
    for above in (10**9, 0):  # the shifted LUs, then CG
        monkeypatch.setattr(network, "LEVENBERG_CG_DOFS", above)
        shifts.clear()
        factorised.clear()
        states.append(solve_network(bed, STAINLESS_304, T1, 700.0, path="sudden"))
        levenberg.append(sum(1 for mu in shifts if mu > 0.0))
        lus.append(len(factorised))
    lu, cg = states
    assert min(levenberg) >= 10
    assert lus[0] > levenberg[0]
    assert lus[1] == 0
    assert max(max(s.residuals.values()) for s in states) <= 1e-10
    radius = float(bed.radii_ref.mean())
    assert np.abs(cg.positions_m - lu.positions_m).max() <= 1e-10 * radius
    assert cg.force_N == pytest.approx(lu.force_N, rel=1e-10, abs=0)


def test_newton_steps_at_the_residual_floor_end_the_relaxation(monkeypatch):
    """At an unreachable tolerance (rtol 10⁻¹⁶) a seeded 30-sphere bed's first relaxation
    stops at its floor after ``FLAT_NEWTON`` Newton steps without a new low of the residual,
    not at the 100-iteration limit. Measured: 10 iterations (100 with the rule off)."""
    from analysis.geometry.generate import PackingSpec, generate_packing

    bed = generate_packing(PackingSpec(n=30, seed=1, strain=0.02)).packing
    iterations: list[int] = []
    relax = network._relax

    def counted(*args: object) -> tuple[int, int]:
        out = relax(*args)
        iterations.append(out[0])
        return out

    monkeypatch.setattr(network, "_relax", counted)
    with pytest.raises(NetworkConvergenceError):
        solve_network(bed, STAINLESS_304, T1, T1, path="sudden", rtol=1e-16)
    first, rule = iterations[0], network.FLAT_NEWTON
    iterations.clear()
    monkeypatch.setattr(network, "FLAT_NEWTON", 10**9)  # the rule off
    with pytest.raises(NetworkConvergenceError):
        solve_network(bed, STAINLESS_304, T1, T1, path="sudden", rtol=1e-16)
    assert first <= 4 * rule < iterations[0]


def test_a_stiffness_no_shift_makes_positive_definite_is_refused(monkeypatch):
    """A non-finite K on the conjugate-gradient route: ``SHIFT_TRIES`` quadruplings of μ,
    then a ``NetworkConvergenceError`` (before the cap: an endless loop)."""
    monkeypatch.setattr(network, "LEVENBERG_CG_DOFS", 0)
    k = sp.csr_matrix(np.array([[1.0, np.nan, 0.0], [np.nan, 1.0, 0.0], [0.0, 0.0, -1.0]]))
    with pytest.raises(NetworkConvergenceError, match="no Levenberg shift up to"):
        network._SparseModel(k, np.ones(3), 1e-6, 0.0)


@pytest.mark.parametrize("dt", [1e-3, 0.1])
def test_small_temperature_differences_keep_their_digits(dt):
    """Temperatures are carried as offsets from T1: a millikelvin drop still balances."""
    res = solve_network(
        chain_packing(np.full(N, R), 0.005),
        STAINLESS_304,
        T1,
        T1 + dt,
        lateral="locked",
        path="sudden",
        rtol=1e-12,
    )
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), 0.005, T1, T1 + dt, rtol=1e-13)
    assert_equals_pma(res, pma)
    assert res.residuals["heat"] <= 1e-12


def test_data_file_round_trip(tmp_path):
    from analysis.geometry.io import write_data
    from analysis.models.network import solve_data_file

    p = sc_bed(2, 1, 0.01, 2.5 * R)
    path = write_data(p, tmp_path / "bed.data", densities={1: STAINLESS_304.density})
    kw = {"lateral": "locked", "path": "sudden", "t_ref": T1}
    from_file = solve_data_file(path, STAINLESS_304, T1, T1 + 200.0, **kw).to_dict()
    direct = solve_network(p, STAINLESS_304, T1, T1 + 200.0, **kw).to_dict()
    assert set(from_file) >= KEYS
    for key in ("force_N", "heat_W", "temperatures_K", "positions_m"):
        np.testing.assert_allclose(from_file[key], direct[key], rtol=1e-12, atol=0)
    assert json.loads(json.dumps(from_file)) == from_file


def test_load_path_marks_the_joined_particles_and_refuses_an_unjammed_packing():
    p = chain_packing(np.full(4, R), 0.01)
    assert load_path(p).all()
    pos = p.positions.copy()
    pos[2:, 0] += 0.2 * R  # a gap between the second and the third sphere
    with pytest.raises(UnjammedError, match="no load path between the walls"):
        load_path(p.with_positions(pos))
    pos = p.positions.copy()
    pos[-1, 0] = p.gap  # centre on the hot wall
    with pytest.raises(WallOverlapError, match="particle 4 overlaps a wall by its radius"):
        load_path(p.with_positions(pos))


def test_malformed_data_file_is_refused_with_its_line(tmp_path):
    from analysis.geometry.io import write_data
    from analysis.models.network import solve_data_file

    path = write_data(chain_packing(np.full(3, R), 0.01), tmp_path / "bed.data",
                      densities={1: STAINLESS_304.density})  # fmt: skip
    lines = path.read_text().splitlines()
    atom = next(k for k, ln in enumerate(lines) if ln.startswith("Atoms")) + 2
    bad = lines.copy()
    bad[atom] = " ".join(bad[atom].split()[:3])  # a cut atom line
    path.write_text("\n".join(bad) + "\n")
    with pytest.raises(ParameterError, match=rf":{atom + 1}: expected 7"):
        solve_data_file(path, STAINLESS_304, T1, T1 + 10.0)
    path.write_text("\n".join(lines[: atom + 1]) + "\n")  # the file ends after one atom
    with pytest.raises(ParameterError, match="truncated"):
        solve_data_file(path, STAINLESS_304, T1, T1 + 10.0)


def test_lowest_eigenvalue_of_a_stiffness_with_a_zero_mode():
    """A moving degree of freedom with no stiffness at all makes K exactly singular: the
    shift-invert branch (600 < size ≤ 10 000) finds the zero mode instead of failing on the
    LU ("Factor is exactly singular", met measuring n = 1000 seed 2 at 340 K)."""
    n = 900
    main = np.full(n, 2.5)
    k = sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1]).tolil()
    k[5, :] = 0.0
    k[:, 5] = 0.0
    assert lowest_eigenvalue(k.tocsr()) == pytest.approx(0.0, abs=1e-12)
    k[5, 5] = 0.1  # the same matrix made positive definite: its own λ_min, 0.1
    assert lowest_eigenvalue(k.tocsr()) == pytest.approx(0.1, rel=1e-9)


def test_lowest_eigenvalue_finds_a_negative_mode_beyond_a_soft_positive_one():
    """An unstable K whose negative eigenvalue (−0.5) lies farther from 0 than a soft
    positive one (10⁻³): the eigenvalue nearest 0 (what shift-invert about 0 gives) would
    read the state as stable; the shift below the spectrum (Sylvester's law on the LU)
    gives λ_min, as the dense eigensolver does."""
    n = 900
    rng = np.random.default_rng(3)
    values = np.concatenate(([-0.5, 1e-3], rng.uniform(1.0, 10.0, n - 2)))
    # a sparse orthogonal Q: disjoint Givens rotations of neighbouring pairs mix the modes
    angle = rng.uniform(0.0, np.pi, n // 2)
    i = np.arange(0, n, 2)
    c, s = np.cos(angle), np.sin(angle)
    q = sp.coo_matrix(
        (
            np.concatenate((c, -s, s, c)),
            (np.concatenate((i, i, i + 1, i + 1)), np.concatenate((i, i + 1, i, i + 1))),
        ),
        shape=(n, n),
    ).tocsr()
    k = (q @ sp.diags(values) @ q.T).tocsr()
    dense = float(np.linalg.eigvalsh(k.toarray()).min())
    assert dense == pytest.approx(-0.5, rel=1e-12)
    assert lowest_eigenvalue(k) == pytest.approx(dense, rel=1e-9)
    k_stable = (q @ sp.diags(np.abs(values)) @ q.T).tocsr()
    assert lowest_eigenvalue(k_stable) == pytest.approx(1e-3, rel=1e-9)


@pytest.mark.parametrize(
    "kind",
    ["tight Gershgorin bound", "zero diagonal"],
)
def test_lowest_eigenvalue_where_the_shift_reaches_its_floor(kind: str):
    """The shift's floor lies strictly below Gershgorin's bound: diag(−0.5, 0.1 … 0.4) has
    λ_min on the bound itself (a shift there made K − sI singular), and a K of 2 × 2 blocks
    [[0, 1], [1, 0]] has no diagonal to scale the first step by (the loop did not end)."""
    n = 700
    if kind == "tight Gershgorin bound":
        k = sp.diags(np.concatenate(([-0.5], np.linspace(0.1, 0.4, n - 1)))).tocsr()
        expected = -0.5
    else:
        i = np.arange(0, n, 2)
        rows, cols = np.concatenate((i, i + 1)), np.concatenate((i + 1, i))
        k = sp.coo_matrix((np.ones(n), (rows, cols)), shape=(n, n)).tocsr()
        expected = -1.0
    assert lowest_eigenvalue(k) == pytest.approx(expected, rel=1e-9)
