"""DEM engines as state solvers of the effective-property measurement (real LAMMPS and
LIGGGHTS on an n = 30 generated bed): a state equals the network solver's, every case keeps
its directory, and a DEM row beyond its tolerance stops the job."""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from random_beds import generated_bed

from analysis.dem.case import Laws, RunControl
from analysis.dem.effective import (
    EngineSolver,
    EngineState,
    Recorded,
    contact_energy,
    path_fork,
    state_deviation,
)
from analysis.dem.errors import UnconvergedError
from analysis.geometry.generate import PackingSpec
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304
from analysis.models.effective_properties import at_temperature, network_solver
from analysis.report.random_beds import (
    DEM_COMPARED,
    DEMMismatchError,
    dem_states,
    job_resources,
    largest_deviation,
    random_states,
)
from analysis.validation import ParameterError

T_REF = 300.0
#: Engine → the conductance law both it and the network solver use.
LAWS = {"lammps": "batchelor-obrien", "liggghts": "liggghts"}
#: ``dem_states``'s engine keywords of the LAMMPS measurements below.
IN_LAMMPS = {
    "engine": "lammps",
    "conductance": LAWS["lammps"],
    "control": RunControl(1e-9, max_steps=3_000_000),
    "stress_rtol": 1e-5,
}


@cache
def spec() -> PackingSpec:
    return PackingSpec(n=30, seed=1, stress=1e6, polydispersity=0.1)


@cache
def bed() -> Packing:
    """``spec()``'s bed as stored (``random_beds.GENERATED_BED``: its numbers are pinned)."""
    return generated_bed()


def solver(engine: str, root: Path) -> EngineSolver:
    law = Laws(STAINLESS_304, "same", LAWS[engine])
    return EngineSolver(engine, root, law, RunControl(1e-9, max_steps=3_000_000))


@pytest.mark.parametrize("engine", sorted(LAWS))
def test_engine_state_is_the_network_state(engine, tmp_path):
    """The generated bed heated uniformly by 1 K at its gap (radii R(301 K)): the engine's
    wall force, closed pair contacts and their overlaps equal the network solver's."""
    hot = at_temperature(bed(), STAINLESS_304, T_REF + 1.0, T_REF)
    run = solver(engine, tmp_path)
    dem = run(hot, T_REF + 1.0, T_REF + 1.0, T_REF + 1.0)
    net = network_solver(STAINLESS_304, conductance_law=LAWS[engine])(
        hot, T_REF + 1.0, T_REF + 1.0, T_REF + 1.0
    )
    assert dem.force_N == pytest.approx(net.force_N, rel=1e-7)
    assert dem.heat_W == 0.0 or abs(dem.heat_W) < 1e-9
    pairs = {tuple(p) for p in np.sort(dem.pairs, axis=1).tolist()}
    assert pairs == {tuple(p) for p in np.sort(net.pairs, axis=1).tolist()}
    order_dem, order_net = np.lexsort(dem.pairs.T), np.lexsort(np.sort(net.pairs, axis=1).T)
    # the engine's positions settle to ≈ 1e-12 m at tolerance 1e-9 (measured ≤ 8.3e-13 m
    # against overlaps of 8e-8 to 1.6e-6 m)
    np.testing.assert_allclose(
        dem.overlaps_m[order_dem], net.overlaps_m[order_net], rtol=1e-6, atol=1e-11
    )
    assert dem.workdir == str(tmp_path / "state000")
    assert (tmp_path / "state000" / f"in.{engine}").exists()
    (record,) = run.records
    assert record["workdir"] == "state000"
    assert record["steps"] > 0
    assert record["gap_m"] == hot.gap


def test_a_failed_run_keeps_its_case_directory(tmp_path):
    """A run that stops at its step limit (10 steps) raises and keeps ``state000``; the next
    call runs in ``state001`` (it used to take the failed run's directory over)."""
    hot = at_temperature(bed(), STAINLESS_304, T_REF + 1.0, T_REF)
    law = Laws(STAINLESS_304, "same", LAWS["lammps"])
    run = EngineSolver("lammps", tmp_path, law, RunControl(1e-9, max_steps=10))
    for _ in range(2):
        with pytest.raises(UnconvergedError):
            run(hot, T_REF + 1.0, T_REF + 1.0, T_REF + 1.0)
    assert (run.runs, run.records) == (2, [])
    for k in (0, 1):
        assert (tmp_path / f"state{k:03d}" / "in.lammps").exists()
        assert (tmp_path / f"state{k:03d}" / "history.jsonl").exists()


def test_dem_row_beyond_its_tolerance_stops_the_job(tmp_path):
    """A LAMMPS measurement (n = 30, 1 MPa, ΔT = 40 K) beside the network row: within 1e-4
    (measured 2.6e-7 on the stored bed, 1.8e-5 on an earlier machine's bed of this seed: the
    stiffness's finite difference), and refused at rtol 1e-8; the message names the paths'
    halved steps only where they differ."""
    beds = {1e6: (bed(), spec())}
    with pytest.raises(
        DEMMismatchError, match=r"lammps on the random packing n = 30, seed 1.* in "
    ) as refused:
        dem_states(beds, [T_REF + 40.0], T_REF, root=tmp_path / "strict", rtol=1e-8, **IN_LAMMPS)
    assert "the paths differ" not in str(refused.value)  # neither path halved a step
    # every state of the two paths agrees to 1e-5: no fork, no fork.json
    assert "every lammps state is the network solver's from its start within 1e-05" in str(
        refused.value
    )
    assert not (tmp_path / "strict" / "sigma1e+06_T340" / "fork.json").exists()
    assert (tmp_path / "strict" / "sigma1e+06_T340" / "state000" / "in.lammps").exists()


def test_dem_row_checked_state_by_state(tmp_path):
    """``compare="states"`` in LAMMPS: every engine state of the measurement (7 runs)
    re-solved by the network solver from its positions (measured 6.1e-9 in force and heat
    at most), and a row beyond rtol (1e-8 here; measured 2.6e-7) is kept with its deviation
    where the paths do not fork."""
    beds = {1e6: (bed(), spec())}
    (row,), _ = dem_states(
        beds, [T_REF + 40.0], T_REF, root=tmp_path, rtol=1e-8, compare="states", **IN_LAMMPS
    )
    assert 0.0 < row["state_deviation"] <= 1e-6
    assert row["network_deviation"] > 1e-8
    assert row["path_fork"] == "none beyond 1e-05"
    assert not (tmp_path / "sigma1e+06_T340" / "fork.json").exists()
    with pytest.raises(ParameterError, match="compare"):
        dem_states(beds, [T_REF + 40.0], T_REF, root=tmp_path, rtol=1e-4, compare="x", **IN_LAMMPS)


def test_dem_row_with_tangents_at_the_heated_state(tmp_path):
    """``tangents="state"`` in LAMMPS: the three tangents at 340 K run in the engine from
    its own heated constant-σ state and meet the network solver's (measured 1.27e-5, 10
    engine runs), which differ from the T_ref tangents (stiffness × 0.934 on this bed,
    docs/assumptions.md RB12)."""
    beds = {1e6: (bed(), spec())}
    (row,), cases = dem_states(
        beds, [T_REF + 40.0], T_REF, root=tmp_path, rtol=1e-4, tangents="state", **IN_LAMMPS
    )
    assert row["tangent_temperature_K"] == T_REF + 40.0
    assert row["network_deviation"] <= 1e-4
    (records,) = cases.values()
    assert len(records) == 10  # the two constant-σ states' runs and six tangent increments
    reference = random_states(beds, [T_REF + 40.0], T_REF)[0]
    assert reference["tangent_temperature_K"] == T_REF
    assert row["heating_step_K"] == reference["heating_step_K"] == 50.0  # the default path
    assert abs(row["stiffness_Pa"] / reference["stiffness_Pa"] - 1.0) > 0.03


def test_dem_row_in_a_box_growing_with_the_grains(tmp_path):
    """``box_expansion = α`` in LAMMPS: the engine runs each state in the wider periodic
    box the network solver uses and meets its row; the bed then expands as its grains do,
    β = α within the σ matching (docs/assumptions.md RB13)."""
    beds = {1e6: (bed(), spec())}
    alpha = STAINLESS_304.expansion
    (row,), _ = dem_states(
        beds, [T_REF + 40.0], T_REF, root=tmp_path, rtol=1e-4, box_expansion=alpha, **IN_LAMMPS
    )
    assert row["box_expansion_per_K"] == alpha
    assert row["network_deviation"] <= 1e-4
    assert row["beta_per_K"] / alpha == pytest.approx(1.0, abs=2e-3)  # σ matched to 1e-5
    assert row["constant_stress_changes"] == 0


def test_deviation_is_the_largest_relative_difference():
    base = dict.fromkeys(DEM_COMPARED, 2.0)
    assert largest_deviation(base, base)[1] == 0.0
    assert largest_deviation({**base, "stiffness_Pa": 1.9}, base) == (
        "stiffness_Pa",
        pytest.approx(0.05),
    )
    assert largest_deviation({**base, "beta_per_K": float("nan")}, base) == (
        "beta_per_K",
        float("inf"),
    )


def test_job_resources_grow_with_size_heating_and_engine():
    """The cluster sizing of the random jobs: longer for larger beds and larger heatings, in
    the network solver and the engines, never below 10 min; memory grows with n."""
    small = job_resources("properties", 100, 3, [40.0], 50.0)
    assert small["runtime"] >= 10
    assert job_resources("properties", 1000, 3, [40.0], 50.0)["runtime"] > small["runtime"]
    assert job_resources("properties", 100, 3, [40.0, 1000.0], 50.0)["runtime"] > small["runtime"]
    assert (
        job_resources("lammps", 500, 3, [40.0], 50.0)["runtime"]
        > job_resources("lammps", 100, 3, [40.0], 50.0)["runtime"]
    )
    assert job_resources("packing", 10000, 3, [0.0], 50.0)["mem_mb"] > small["mem_mb"]
    state = job_resources("properties", 1000, 3, [40.0], 50.0, "state")
    assert state["runtime"] > job_resources("properties", 1000, 3, [40.0], 50.0)["runtime"]
    assert job_resources("packing", 100, 3, [0.0], 50.0, "state") == job_resources(
        "packing", 100, 3, [0.0], 50.0
    )


@cache
def fork_bed() -> Packing:
    """A seeded n = 30 bed (strain 0.02) that has more than one steady state at 400 K."""
    from analysis.geometry.generate import generate_packing

    return generate_packing(PackingSpec(n=30, seed=4, strain=0.02)).packing


def test_path_fork_finds_another_steady_state_of_the_model():
    """Two relaxations of one call to different minima: the network solver from the bed at
    400 K (its radii R(400 K)) and a stand-in engine, the same solver from that start with
    every centre kicked (normal, 0.06/0.2/0.2 R in x/y/z: as a dynamics can carry the bed
    over a barrier). ``path_fork`` finds them apart at the first call and, re-solving from
    the stand-in's state, stays there: ``other-state``, with the contact energies of both
    minima. Measured: 1231.5 N against 1328.9 N (21 pair contacts differ), the re-solve
    not moving, contact energy 0.0663 J against 0.0831 J."""
    hot = at_temperature(fork_bed(), STAINLESS_304, 400.0, T_REF)
    solve = network_solver(STAINLESS_304)
    kick = np.random.default_rng(0).normal(size=hot.positions.shape) * [0.06, 0.2, 0.2] * 1e-3

    def kicked(p: Packing, t_cold: float, t_hot: float, t_ref: float) -> object:
        return solve(p.with_positions(p.wrap(p.positions + kick)), t_cold, t_hot, t_ref)

    engine = Recorded(kicked)
    other, own = engine(hot, 400.0, 400.0, 400.0), solve(hot, 400.0, 400.0, 400.0)
    assert abs(other.force_N / own.force_N - 1.0) > 0.01
    fork = path_fork(engine, solve, 1e-5)
    assert fork is not None
    assert (fork.state, fork.verdict) == (0, "other-state")
    assert (fork.force_engine_N, fork.force_network_N) == (other.force_N, own.force_N)
    assert fork.resolved_force_N == pytest.approx(other.force_N, rel=1e-8)
    assert fork.resolved_move_m < 1e-9 * hot.gap
    assert fork.energy_network_J == contact_energy(own)
    assert fork.energy_resolved_J == pytest.approx(contact_energy(other), rel=1e-8)
    assert fork.energy_resolved_J != pytest.approx(fork.energy_network_J, rel=1e-3)
    assert fork.contacts == (len(other.pairs), len(own.pairs), len(other.pairs))
    assert "another steady state of the network model" in fork.describe()


def test_path_fork_tells_the_engines_settling_from_a_fork():
    """The network solver as the engine: no fork. An 'engine' that reports the network
    solver's state with its wall force 10⁻⁴ off (a settling error) forks at its first call,
    and the re-solve from its positions is the network's own state: ``same-state``. One
    whose state has a centre on a wall (no network state from there) is ``not-steady``;
    one that raises at its second call forks there with ``no-state``."""
    bed = fork_bed()
    solve = network_solver(STAINLESS_304)
    calls = [(bed, T_REF, T_REF + 10.0, T_REF), (bed, T_REF + 10.0, T_REF + 10.0, T_REF)]
    same = Recorded(solve)
    for call in calls:
        same(*call)
    assert path_fork(same, solve, 1e-12) is None

    def off(p: Packing, t_cold: float, t_hot: float, t_ref: float) -> EngineState:
        state = solve(p, t_cold, t_hot, t_ref)
        return EngineState(
            state.force_N * (1.0 + 1e-4), state.heat_W, t_cold, t_hot,
            state.positions_m, state.pairs, state.overlaps_m, "state000",
        )  # fmt: skip

    engine = Recorded(off)
    engine(*calls[0])
    fork = path_fork(engine, solve, 1e-5)
    assert fork is not None
    assert (fork.state, fork.verdict, fork.workdir, fork.contacts_changed) == (
        0,
        "same-state",
        "state000",
        0,
    )
    assert fork.resolved_force_N == pytest.approx(fork.force_network_N, rel=1e-9)
    assert state_deviation(engine, solve) == (pytest.approx(1e-4, rel=1e-6), 0)
    assert state_deviation(same, solve)[0] < 1e-12  # the network's own states
    assert state_deviation(Recorded(solve), solve) == (0.0, -1)  # no states
    not_finite = Recorded(lambda *call: dataclasses.replace(off(*call), force_N=math.nan))
    not_finite(*calls[0])
    assert state_deviation(not_finite, solve) == (math.inf, 0)

    def astray(p: Packing, t_cold: float, t_hot: float, t_ref: float) -> EngineState:
        state = off(p, t_cold, t_hot, t_ref)
        x = state.positions_m.copy()
        x[0, 0] = p.box_lo[0]  # a centre on the cold wall: no network state from there
        return dataclasses.replace(state, force_N=1.1 * state.force_N, positions_m=x)

    engine = Recorded(astray)
    engine(*calls[0])
    fork = path_fork(engine, solve, 1e-5)
    assert fork is not None
    assert (fork.verdict, fork.contacts[2]) == ("not-steady", -1)
    assert fork.error.startswith("network solver from the engine's state: ")
    assert "no steady state of the network model" in fork.describe()

    def fails(p: Packing, t_cold: float, t_hot: float, t_ref: float) -> object:
        if t_cold > T_REF:
            raise RuntimeError("no steady state")
        return solve(p, t_cold, t_hot, t_ref)

    failing = Recorded(fails)
    failing(*calls[0])
    with pytest.raises(RuntimeError):
        failing(*calls[1])
    fork = path_fork(failing, solve, 1e-5)
    assert fork is not None
    assert (fork.state, fork.verdict) == (1, "no-state")
    assert math.isnan(fork.force_engine_N)
    assert fork.error == "engine: RuntimeError: no steady state"
    assert "found no steady state" in fork.describe()
