"""A DEM engine as the state solver of the effective-property measurement.

``analysis.models.effective_properties.measure`` takes every steady state it needs from a
``StateSolver``; ``EngineSolver`` is one that runs each state as a DEM case of a packing
(``PackingBed``, lateral motion free) in one engine to its steady state, each in a case
directory of its own under one root (``state000``, ``state001``, … in call order; every
directory keeps the exact input that ran, a failed run's too). A state's closed pair
contacts and their overlaps are read from the engine's final positions and radii
(``ContactNetwork``), its wall force
and heat from the engine's wall totals. The packing's positions are the start of each run,
as for the network solver, so both follow the same path to the same state.

Where they do not, ``path_fork`` says where and why: ``Recorded`` keeps every call of the
engine's measurement, the network solver solves each call's start again, and the first
call whose two steady states differ is re-solved by the network solver from the engine's
final positions. That tells a state the network model would not hold (the
network solver moves on from it) from another steady state of the same contact model (it
stays: from the same start the engine's damped dynamics and the solver's Newton/L-BFGS
relaxation reached different minima; docs/assumptions.md RB14). ``state_deviation``
re-solves every engine state so, the check of ``random.dem.compare: states``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from analysis.dem.api import simulate
from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
from analysis.dem.result import DEMResult
from analysis.geometry.network import ContactNetwork
from analysis.geometry.packing import Packing
from analysis.models.effective_properties import StateSolver, SteadyState, relaxed
from analysis.models.network import NetworkResult
from analysis.validation import ParameterError


@dataclass(frozen=True)
class EngineState:
    """A DEM steady state as ``effective_properties.SteadyState``: the mean wall force [N]
    and heat [W], the wall temperatures [K], the final positions (n, 3) [m], the closed
    pair contacts (m, 2) and their overlaps γ > 0 [m] at the final positions and radii;
    ``workdir`` is its case directory."""

    force_N: float
    heat_W: float
    t_cold_K: float
    t_hot_K: float
    positions_m: NDArray[np.float64]
    pairs: NDArray[np.int64]
    overlaps_m: NDArray[np.float64]
    workdir: str


def engine_state(packing: Packing, loads: Loads, result: DEMResult, workdir: Path) -> EngineState:
    """The ``EngineState`` of ``result``, a run of ``packing`` (its box and periodicity)
    under ``loads``."""
    net = ContactNetwork.build(packing, result.positions_m, result.radii_m)
    gamma, _ = net.overlaps(result.positions_m, result.radii_m)
    closed = gamma > 0.0
    return EngineState(
        force_N=result.force_N,
        heat_W=result.heat_W,
        t_cold_K=loads.t_cold,
        t_hot_K=loads.t_hot,
        positions_m=result.positions_m,
        pairs=net.pairs[closed],
        overlaps_m=gamma[closed],
        workdir=str(workdir),
    )


class EngineSolver:
    """``StateSolver`` running each state in ``engine`` under ``root`` with ``laws`` and
    ``control``, call k in ``state<k>`` (``runs`` calls so far; a run that fails keeps its
    directory); ``records`` lists each converged call's case directory, temperatures, gap,
    wall force, heat, steps and wall time."""

    def __init__(
        self, engine: str, root: Path, laws: Laws, control: RunControl, *, np: int = 1
    ) -> None:
        self.engine = engine
        self.root = Path(root)
        self.laws = laws
        self.control = control
        self.np = np
        self.runs = 0
        self.records: list[dict[str, Any]] = []

    def __call__(self, packing: Packing, t_cold: float, t_hot: float, t_ref: float) -> EngineState:
        workdir = self.root / f"state{self.runs:03d}"
        self.runs += 1  # a failed run keeps its directory: the next one takes a new one
        loads = Loads(t_cold, t_hot, t_ref=t_ref)
        case = DEMCase(PackingBed(packing), loads, self.laws, self.control)
        result = simulate(case, self.engine, workdir, np=self.np)
        state = engine_state(packing, loads, result, workdir)
        self.records.append(
            {
                "workdir": workdir.name,
                "t_cold_K": t_cold,
                "t_hot_K": t_hot,
                "t_ref_K": t_ref,
                "gap_m": packing.gap,
                "force_N": result.force_N,
                "heat_W": result.heat_W,
                "steps": result.steps,
                "wall_time_s": result.wall_time_s,
            }
        )
        return state


class Recorded:
    """A ``StateSolver`` that keeps each call: ``calls`` lists (packing, T1, T2, T_ref,
    steady state) in call order, the state None where the solver raised (the error
    propagates; ``errors`` maps the call's index to its message)."""

    def __init__(self, solver: StateSolver) -> None:
        self.solver = solver
        self.calls: list[tuple[Packing, float, float, float, SteadyState | None]] = []
        self.errors: dict[int, str] = {}

    def __call__(self, packing: Packing, t_cold: float, t_hot: float, t_ref: float) -> SteadyState:
        self.calls.append((packing, t_cold, t_hot, t_ref, None))
        try:
            state = self.solver(packing, t_cold, t_hot, t_ref)
        except Exception as exc:
            self.errors[len(self.calls) - 1] = f"{type(exc).__name__}: {exc}"
            raise
        self.calls[-1] = (packing, t_cold, t_hot, t_ref, state)
        return state


@dataclass(frozen=True)
class PathFork:
    """The first state of an engine's measurement that is not the network solver's.

    ``state``: its call index (the engine's case directory ``workdir``); ``t_cold_K``,
    ``t_hot_K``, ``gap_m``: the call; ``force_engine_N``, ``force_network_N``: the mean
    wall forces of the engine's steady state and of the network solver's from the same
    start; ``resolved_force_N``: the network solver's steady state started from the
    engine's final positions (at the engine's gap and temperatures; the network solver
    relaxes a start at the call's T_ref first, so a state with a temperature difference is
    re-solved from the engine's positions relaxed at that T_ref, T1 in ``measure``),
    ``resolved_move_m``:
    the largest particle move of that re-solve (periodic images folded);
    ``contacts``: closed pair contacts of the engine's, the network's and the re-solved
    state, and ``contacts_changed``: pairs closed in one of the re-solved and the network
    state only; ``energy_network_J``, ``energy_resolved_J``: the contact energy of both
    (``contact_energy``). ``verdict``: ``same-state`` (the re-solve meets the network's
    state within ``rtol`` and the same contacts: the fork is the engine's settling),
    ``other-state`` (it stays at the engine's state within ``rtol`` but that is another
    steady state), ``not-steady`` (it leaves the engine's state, or finds none from it:
    ``error`` its message) or ``no-state`` (one of the two solvers raised at this call: the
    other's numbers only, nothing re-solved; ``error`` the raising solver's message).
    """

    state: int
    workdir: str
    t_cold_K: float
    t_hot_K: float
    gap_m: float
    force_engine_N: float
    force_network_N: float
    resolved_force_N: float
    resolved_move_m: float
    contacts: tuple[int, int, int]
    contacts_changed: int
    energy_network_J: float
    energy_resolved_J: float
    verdict: str
    error: str = ""

    def summary(self) -> str:
        """``<verdict> at <workdir> (T1/T2 K)``: the table's ``path_fork``."""
        return f"{self.verdict} at {self.workdir} ({self.t_cold_K:g}/{self.t_hot_K:g} K)"

    def describe(self) -> str:
        """One clause for an error message."""
        meaning = {
            "same-state": "the network solver's own state (the engine's settling differs)",
            "other-state": "another steady state of the network model (a different minimum "
            "from the same start)",
            "not-steady": "no steady state of the network model (the network solver moves on)",
        }
        if self.verdict == "not-steady" and self.error:
            return (
                f"the states fork at {self.workdir} (T {self.t_cold_K:g}/{self.t_hot_K:g} K, "
                f"gap {self.gap_m:.9g} m): wall force {self.force_engine_N:.7g} N against "
                f"{self.force_network_N:.7g} N, and the engine's state is no steady state of "
                f"the network model ({self.error})"
            )
        if self.verdict == "no-state":
            return (
                f"the states fork at {self.workdir} (T {self.t_cold_K:g}/{self.t_hot_K:g} K, "
                f"gap {self.gap_m:.9g} m): one solver found no steady state there (wall force "
                f"{self.force_engine_N:.7g} N engine, {self.force_network_N:.7g} N network: "
                f"{self.error})"
            )
        return (
            f"the states fork at {self.workdir} (T {self.t_cold_K:g}/{self.t_hot_K:g} K, gap "
            f"{self.gap_m:.9g} m): wall force "
            f"{self.force_engine_N:.7g} N against {self.force_network_N:.7g} N; the engine's "
            f"state is {meaning[self.verdict]}: re-solved from it "
            f"{self.resolved_force_N:.7g} N, largest move {self.resolved_move_m:.3g} m, pair "
            f"contacts {self.contacts[0]} / {self.contacts[1]} / {self.contacts[2]} (engine / "
            "network / re-solved, "
            f"{self.contacts_changed} differ), contact energy {self.energy_resolved_J:.7g} J "
            f"against the network's {self.energy_network_J:.7g} J"
        )


def contact_energy(state: NetworkResult) -> float:
    """Hertz energy of a network steady state [J]: Σ (2/5) F γ over its closed pair and
    wall contacts (U = (8/15) E* √R* γ^{5/2} with F = (4/3) E* √R* γ^{3/2}, Eq 3)."""
    return 0.4 * float(
        state.forces_N @ state.overlaps_m + state.wall_forces_N @ state.wall_overlaps_m
    )


#: A network solve that finds no state (its refusals, non-convergence, a singular system).
_NO_STATE = (RuntimeError, ParameterError, np.linalg.LinAlgError)


def _pair_set(pairs: NDArray[np.int64]) -> set[tuple[int, int]]:
    return {(int(i), int(j)) for i, j in np.sort(np.asarray(pairs), axis=1)}


def _relative(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), np.finfo(float).tiny)


def _apart(state: SteadyState, other: SteadyState) -> float:
    """Relative difference of two states' mean wall force and, where the walls differ in
    temperature, mean wall heat (NaN if either is not finite)."""
    off = [_relative(state.force_N, other.force_N)]
    if state.t_cold_K != state.t_hot_K:
        off.append(_relative(state.heat_W, other.heat_W))
    return math.nan if not all(math.isfinite(v) for v in off) else max(off)


def path_fork(engine: Recorded, solver: StateSolver, rtol: float) -> PathFork | None:
    """The first of ``engine``'s calls whose steady state is not the one ``solver`` (the
    network solver) reaches from the same start (mean wall forces, or heats where the walls
    differ in temperature, apart by more than ``rtol``, relative, or one of them without a
    state), as a ``PathFork``; None if every call agrees.
    The engine's state there is re-solved by ``solver`` from its final positions."""
    for k, (packing, t_cold, t_hot, t_ref, state) in enumerate(engine.calls):
        try:
            reference = solver(packing, t_cold, t_hot, t_ref)
        except _NO_STATE as exc:  # the network solver's refusals
            reference, failed = None, f"network solver: {type(exc).__name__}: {exc}"
        else:
            failed = f"engine: {engine.errors.get(k, 'no state')}"
        if state is None and reference is None:
            continue  # neither has a state here: the paths still agree
        call = {
            "state": k,
            "workdir": Path(getattr(state, "workdir", f"state{k:03d}")).name,
            "t_cold_K": t_cold,
            "t_hot_K": t_hot,
            "gap_m": packing.gap,
        }
        if state is None or reference is None:
            nan = math.nan
            return PathFork(
                **call,
                force_engine_N=nan if state is None else state.force_N,
                force_network_N=nan if reference is None else reference.force_N,
                resolved_force_N=nan,
                resolved_move_m=nan,
                contacts=(-1, -1, -1),
                contacts_changed=-1,
                energy_network_J=nan,
                energy_resolved_J=nan,
                verdict="no-state",
                error=failed,
            )
        if _apart(state, reference) <= rtol:
            continue
        try:
            again = solver(relaxed(packing, state), t_cold, t_hot, t_ref)
        except _NO_STATE as exc:  # no steady state near the engine's
            nan = math.nan
            return PathFork(
                **call,
                force_engine_N=state.force_N,
                force_network_N=reference.force_N,
                resolved_force_N=nan,
                resolved_move_m=nan,
                contacts=(len(state.pairs), len(reference.pairs), -1),
                contacts_changed=-1,
                energy_network_J=nan,
                energy_resolved_J=nan,
                verdict="not-steady",
                error=f"network solver from the engine's state: {type(exc).__name__}: {exc}",
            )
        if not isinstance(reference, NetworkResult) or not isinstance(again, NetworkResult):
            raise TypeError("path_fork compares with the network solver's states")
        move = again.positions_m - state.positions_m
        lengths, periodic = packing.lengths, np.array(packing.periodic)
        move[:, periodic] -= lengths[periodic] * np.round(move[:, periodic] / lengths[periodic])
        pairs = _pair_set(again.pairs)
        changed = len(pairs ^ _pair_set(reference.pairs))
        if _apart(again, reference) <= rtol and changed == 0:
            verdict = "same-state"
        elif _apart(again, state) <= rtol:
            verdict = "other-state"
        else:
            verdict = "not-steady"
        return PathFork(
            **call,
            force_engine_N=state.force_N,
            force_network_N=reference.force_N,
            resolved_force_N=again.force_N,
            resolved_move_m=float(np.sqrt(np.max(np.einsum("ij,ij->i", move, move)))),
            contacts=(len(state.pairs), len(reference.pairs), len(pairs)),
            contacts_changed=changed,
            energy_network_J=contact_energy(reference),
            energy_resolved_J=contact_energy(again),
            verdict=verdict,
        )
    return None


def state_deviation(engine: Recorded, solver: StateSolver) -> tuple[float, int]:
    """How far ``engine``'s steady states are from steady states of the network model:
    each recorded state re-solved by ``solver`` from the engine's final positions (at the
    call's gap and temperatures; relaxed at the call's T_ref first where the walls differ
    in temperature), the largest relative difference in mean wall force and, where the
    walls differ in temperature, in mean wall heat; with the index of the call it occurs at
    (inf where a re-solve finds no state or a number is not finite; 0.0 and -1 without
    states)."""
    worst, at = 0.0, -1
    for k, (packing, t_cold, t_hot, t_ref, state) in enumerate(engine.calls):
        if state is None:
            continue
        try:
            again = solver(relaxed(packing, state), t_cold, t_hot, t_ref)
        except _NO_STATE:
            return math.inf, k
        off = _apart(state, again)
        if not math.isfinite(off):
            return math.inf, k
        if off > worst:
            worst, at = off, k
    return worst, at
