"""A DEM engine as the state solver of the effective-property measurement.

``analysis.models.effective_properties.measure`` takes every steady state it needs from a
``StateSolver``; ``EngineSolver`` is one that runs each state as a DEM case of a packing
(``PackingBed``, lateral motion free) in one engine to its steady state, each in a case
directory of its own under one root (``state000``, ``state001``, … in call order; every
directory keeps the exact input that ran). A state's closed pair contacts and their overlaps
are read from the engine's final positions and radii (``ContactNetwork``), its wall force
and heat from the engine's wall totals. The packing's positions are the start of each run,
as for the network solver, so both follow the same path to the same state.
"""

from __future__ import annotations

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
    ``control``; ``records`` lists each call's case directory, temperatures, gap, wall
    force, heat, steps and wall time."""

    def __init__(
        self, engine: str, root: Path, laws: Laws, control: RunControl, *, np: int = 1
    ) -> None:
        self.engine = engine
        self.root = Path(root)
        self.laws = laws
        self.control = control
        self.np = np
        self.records: list[dict[str, Any]] = []

    def __call__(self, packing: Packing, t_cold: float, t_hot: float, t_ref: float) -> EngineState:
        workdir = self.root / f"state{len(self.records):03d}"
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
