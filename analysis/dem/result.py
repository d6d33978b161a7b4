"""DEM results: the convergence criterion, per-particle steady states and lattice views.

Engines report per-particle arrays in the packing's order and whole-bed wall totals;
nothing here assumes a lattice. ``lattice_view`` turns a result on a simple-cubic bed
into the chain's per-layer and per-column quantities (the PMA's).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from analysis.geometry.lattice import SimpleCubic

FloatArray = NDArray[np.float64]

#: Per-particle columns every engine parser returns, in the packing's order.
PARTICLE_COLUMNS: tuple[str, ...] = (
    "id", "x", "y", "z", "radius", "temperature",
    "force_cold_N", "force_hot_N", "heat_cold_W", "heat_hot_W",
)  # fmt: skip


def convergence_metrics(
    force_cold: float,
    force_hot: float,
    heat_cold: float,
    heat_hot: float,
    force_prev: float,
    heat_prev: float,
    force_floor: float,
    heat_floor: float,
) -> dict[str, float]:
    """The convergence criterion's four relative quantities (``weighted_worst`` of them
    must be < tolerance: the force ones below it, the heat ones below the heat tolerance).

    With F = (F_cold + F_hot)/2 and Q = (Q_cold + Q_hot)/2 (Q_cold leaves the particles
    into the cold wall, Q_hot enters from the hot wall), scaled by max(|F|, floor) and
    max(|Q|, floor): the change of F and Q over one window, the wall force imbalance
    |F_cold − F_hot| (Eq 1 summed over the particles) and the heat imbalance
    |Q_hot − Q_cold| (Eq 2 summed).
    """
    force = 0.5 * (force_cold + force_hot)
    heat = 0.5 * (heat_cold + heat_hot)
    f_scale = max(abs(force), force_floor)
    q_scale = max(abs(heat), heat_floor)
    return {
        "force_change": abs(force - force_prev) / f_scale,
        "heat_change": abs(heat - heat_prev) / q_scale,
        "force_imbalance": abs(force_cold - force_hot) / f_scale,
        "heat_imbalance": abs(heat_hot - heat_cold) / q_scale,
    }


def weighted_worst(measures: Mapping[str, float], heat_weight: float) -> float:
    """The largest convergence measure, the heat ones times ``heat_weight``
    (``RunControl.heat_weight``): the number the engines judge against the tolerance."""
    return max(
        measures["force_change"],
        measures["force_imbalance"],
        heat_weight * measures["heat_change"],
        heat_weight * measures["heat_imbalance"],
    )


@dataclass(frozen=True)
class DEMResult:
    """Converged steady state of a DEM case.

    Wall forces (x component, > 0 in compression) and heats (> 0 from the hot wall to the
    cold one) are whole-bed totals; ``force_N`` and ``heat_W`` are the means of the two
    walls. Per-particle arrays follow the packing's order: ``positions_m`` (n, 3),
    ``radii_m``, ``temperatures_K`` and ``wall_forces_N``/``wall_heats_W`` (n, 2: the
    cold and the hot wall's contact with each particle).
    """

    engine: str
    force_N: float
    heat_W: float
    force_cold_N: float
    force_hot_N: float
    heat_cold_W: float
    heat_hot_W: float
    temperatures_K: FloatArray
    positions_m: FloatArray
    radii_m: FloatArray
    wall_forces_N: FloatArray
    wall_heats_W: FloatArray
    steps: int
    wall_time_s: float
    converged: bool
    heat_capacity_scale: float
    timestep_s: float
    n_ranks: int
    convergence: dict[str, float]
    history: pd.DataFrame = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view (the history is left out)."""
        return {
            "engine": self.engine,
            "force_N": self.force_N,
            "heat_W": self.heat_W,
            "force_cold_N": self.force_cold_N,
            "force_hot_N": self.force_hot_N,
            "heat_cold_W": self.heat_cold_W,
            "heat_hot_W": self.heat_hot_W,
            "temperatures_K": self.temperatures_K.tolist(),
            "positions_m": self.positions_m.tolist(),
            "radii_m": self.radii_m.tolist(),
            "wall_forces_N": self.wall_forces_N.tolist(),
            "wall_heats_W": self.wall_heats_W.tolist(),
            "steps": self.steps,
            "wall_time_s": self.wall_time_s,
            "converged": self.converged,
            "heat_capacity_scale": self.heat_capacity_scale,
            "timestep_s": self.timestep_s,
            "n_ranks": self.n_ranks,
            "convergence": dict(self.convergence),
        }


def _spread(a: FloatArray) -> float:
    """(max − min)/max|a|: the relative spread of per-column values."""
    scale = max(float(np.max(np.abs(a))), np.finfo(float).tiny)
    return float((np.max(a) - np.min(a)) / scale)


def lattice_view(lattice: SimpleCubic, result: DEMResult) -> dict[str, Any]:
    """Per-column and per-layer quantities of a result on a simple-cubic bed.

    ``force_per_column_N`` and ``heat_per_column_W`` are the chain's F and Q (whole-bed
    means over the columns); ``layer_*`` are column means per layer (layer 0 at the cold
    wall); ``column_force_N``/``column_heat_W`` the mean of each column's two wall
    contacts, and ``column_spread`` their relative spread and the largest spread of
    temperature [K] and x [m] within a layer.
    """
    cols = lattice.n_columns
    f = result.wall_forces_N
    q = result.wall_heats_W
    column_force = 0.5 * (lattice.column_sum(f[:, 0]) + lattice.column_sum(f[:, 1]))
    column_heat = 0.5 * (lattice.column_sum(q[:, 0]) + lattice.column_sum(q[:, 1]))
    x = result.positions_m[:, 0]
    return {
        "n_columns": cols,
        "force_per_column_N": result.force_N / cols,
        "heat_per_column_W": result.heat_W / cols,
        "layer_temperatures_K": lattice.layer_mean(result.temperatures_K).tolist(),
        "layer_x_m": lattice.layer_mean(x).tolist(),
        "layer_radii_m": lattice.layer_mean(result.radii_m).tolist(),
        "column_force_N": column_force.tolist(),
        "column_heat_W": column_heat.tolist(),
        "column_spread": {
            "force": _spread(column_force),
            "heat": _spread(column_heat) if result.heat_W != 0.0 else 0.0,
            "temperature_K": lattice.layer_spread(result.temperatures_K),
            "position_m": lattice.layer_spread(x),
        },
    }


#: Relative departure of one ramp window's wall-force increment from its neighbours'
#: trend (``ramp_events``) above which the window is a rearrangement. On the stable
#: 108-sphere ramps to 1000 K (99 windows) the largest departure was 7e-4 (the first
#: windows, where the ramp starts) and 1.4e-6 after them.
RAMP_FORCE_JUMP = 2e-3
#: Drop of the pair-contact count within one ramp window that marks a rearrangement; a
#: single contact may open on a stable branch (it did once on those ramps).
RAMP_PAIRS_OPENED = 2
#: Ramp windows at its start whose force increments are not tested: the bed's temperatures
#: lag the walls' by about the slowest thermal time (≤ 2 windows), so the force increment
#: grows from 0 to the ramp's rate there (departures up to 6e-3 on a generated
#: 100-sphere bed).
RAMP_ONSET_WINDOWS = 3


@dataclass(frozen=True)
class RampEvent:
    """A window of the DEM's wall-temperature ramp in which the packing rearranged.

    ``t_cold_K``/``t_hot_K`` are the wall temperatures at the window's end; ``pairs_opened``
    is the drop of the pair-contact count over the window (0 if it did not drop) and
    ``force_jump`` the departure of the window's wall-force increment from the trend of its
    neighbours, relative to the wall force (``ramp_events``).
    """

    step: int
    t_cold_K: float
    t_hot_K: float
    pairs_opened: int
    force_jump: float


def ramp_events(
    history: pd.DataFrame,
    force_jump: float = RAMP_FORCE_JUMP,
    pairs_opened: int = RAMP_PAIRS_OPENED,
) -> tuple[RampEvent, ...]:
    """Rearrangements on the quasi-static heating path seen in the DEM's ramp history.

    The ramp rows (``ramp == 1``: one per convergence window, with the wall temperatures,
    the wall forces and ``n_pairs``) trace the bed's state along the path. Heating a bed
    between fixed walls on one stable branch only closes contacts and changes the wall
    force F = (F_cold + F_hot)/2 smoothly, so window k is an event when

        n_{k−1} − n_k ≥ pairs_opened                          (contacts opened), or
        |ΔF_k − median(ΔF_{k±1}, ΔF_{k±2})| / F_k > force_jump,   ΔF_k = F_k − F_{k−1}

    (the force jumped off the trend of the neighbouring windows; the median keeps one jump
    from flagging its neighbours too), the force test skipping the first
    ``RAMP_ONSET_WINDOWS`` windows. Consecutive flagged windows are one event (a snap may
    take more than a window to settle): its first window, the contacts opened summed, the
    largest jump. Empty when the history has no ramp (``sudden``).
    """
    if "ramp" not in history:
        return ()
    ramp = history[history["ramp"] == 1]
    if len(ramp) < 4:
        return ()
    force = 0.5 * (ramp["force_cold_N"].to_numpy(float) + ramp["force_hot_N"].to_numpy(float))
    pairs = ramp["n_pairs"].to_numpy(int)
    inc = np.diff(force)  # inc[k − 1] = ΔF_k, k = 1 … m − 1
    padded = np.pad(inc, 2, constant_values=np.nan)
    around = np.column_stack([padded[o : o + inc.size] for o in (0, 1, 3, 4)])
    trend = np.nanmedian(around, axis=1)
    jump = np.abs(inc - trend) / np.maximum(np.abs(force[1:]), np.finfo(float).tiny)
    opened = np.maximum(pairs[:-1] - pairs[1:], 0)
    jump[: RAMP_ONSET_WINDOWS - 1] = 0.0  # inc[k − 1] is window k; window 0 has none
    hits = np.flatnonzero((opened >= pairs_opened) | (jump > force_jump))
    runs = np.split(hits, np.flatnonzero(np.diff(hits) > 1) + 1) if hits.size else []
    return tuple(
        RampEvent(
            int(ramp["step"].iloc[run[0] + 1]),
            float(ramp["t_cold_K"].iloc[run[0] + 1]),
            float(ramp["t_hot_K"].iloc[run[0] + 1]),
            int(opened[run].sum()),
            float(jump[run].max()),
        )
        for run in runs
    )


def hold_windows(history: pd.DataFrame) -> int:
    """Windows the DEM held the walls at T_ref before the ramp (``hold == 1`` rows of the
    history): the packing relaxed to mechanical balance there; 2 (the least the criterion
    takes) means it was balanced as given, 0 that there was no hold (``sudden`` path)."""
    return int((history["hold"] == 1).sum()) if "hold" in history else 0
