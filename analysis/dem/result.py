"""DEM results: the convergence criterion, per-particle steady states and lattice views.

Engines report per-particle arrays in the packing's order and whole-bed wall totals;
nothing here assumes a lattice. ``lattice_view`` turns a result on a simple-cubic bed
into the chain's per-layer and per-column quantities (the PMA's).
"""

from __future__ import annotations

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
    """The convergence criterion's four relative quantities (all must be < tolerance).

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
