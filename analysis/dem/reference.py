"""The exact steady state a DEM case must reach, and the record of a parsed case.

For a simple-cubic bed the reference is the PMA chain (Eqs 1–10) under the case's own
material, wall model and conductance law: every column of a bed is the chain (lateral
motion is locked and the columns are identical, so no heat crosses between them). For any
other packing it is the contact-network steady state (``analysis.models.network``) on the
case's heating path and lateral constraint; ``model`` says which (``pma`` or ``network``). The
reference is solved once per case, when the case is parsed, and stored in its record,
so tables and checks read it instead of solving it again.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from analysis.dem.case import DEMCase
from analysis.dem.engines.base import load_case
from analysis.dem.errors import DEMError
from analysis.dem.result import DEMResult, lattice_view
from analysis.models.network import solve_network
from analysis.models.pma import solve_pma

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Reference:
    """A steady state in the DEM's conventions: whole-bed wall totals, per-particle arrays.

    ``force_N``/``heat_W`` are the means of the two walls (whole bed); ``temperatures_K``
    and ``x_m`` follow the packing's order; ``model`` names the solver (``pma`` or
    ``network``), ``path`` the heating path it followed, ``rattlers`` the ids of particles
    without a load path (network only) and ``rearrangements`` the wall temperatures
    (T1, T2) of every event on the path (empty when none).
    """

    model: str
    force_N: float
    heat_W: float
    temperatures_K: FloatArray
    x_m: FloatArray
    path: str = "sudden"
    rattlers: tuple[int, ...] = ()
    rearrangements: tuple[tuple[float, float], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view."""
        return {
            "model": self.model,
            "force_N": self.force_N,
            "heat_W": self.heat_W,
            "temperatures_K": self.temperatures_K.tolist(),
            "x_m": self.x_m.tolist(),
            "path": self.path,
            "rattlers": list(self.rattlers),
            "rearrangements": [list(e) for e in self.rearrangements],
        }


def reference(case: DEMCase) -> Reference:
    """The exact steady state of ``case``: a lattice's PMA chain tiled over the columns, any
    other packing's contact-network steady state (``network_reference``)."""
    lattice = case.lattice_geometry
    if lattice is None:
        return network_reference(case)
    pma = solve_pma(
        case.chain(),
        lattice.strain,
        case.loads.t_cold,
        case.loads.t_hot,
        t_ref=case.t_ref,
        wall=case.laws.wall,
        conductance_law=case.conductance,
    )
    cols = lattice.n_columns
    return Reference(
        model="pma",
        force_N=pma.force_N * cols,
        heat_W=pma.heat_W * cols,
        temperatures_K=np.tile(pma.temperatures_K, cols),
        x_m=np.tile(pma.positions_m, cols),
        path=case.path,
    )


def network_reference(case: DEMCase) -> Reference:
    """The contact-network steady state of the case's packing (``solve_network``) on the
    case's heating path, lateral constraint, material, wall model and conductance law.

    Raises ``DEMError`` for a tabulated thermal strain (the network solver takes the
    constant expansion coefficient of the one R(T) law).
    """
    material = case.laws.material
    if material.thermal_strain_table is not None:
        raise DEMError(
            f"material {material.name}: the network reference takes a constant expansion "
            "coefficient, not a tabulated thermal strain"
        )
    res = solve_network(
        case.packing,
        material,
        case.loads.t_cold,
        case.loads.t_hot,
        t_ref=case.t_ref,
        wall=case.laws.wall,
        conductance_law=case.conductance,
        path=case.path,
        lateral=case.lateral,
    )
    return Reference(
        model="network",
        force_N=res.force_N,
        heat_W=res.heat_W,
        temperatures_K=res.temperatures_K,
        x_m=res.positions_m[:, 0],
        path=case.path,
        rattlers=tuple(int(i) for i in res.rattlers),
        rearrangements=tuple((e.t_cold_K, e.t_hot_K) for e in res.rearrangements),
    )


def case_record(workdir: Path, case_id: str, result: DEMResult) -> dict[str, Any]:
    """The record of a parsed case: engine, case, result, reference and lattice view."""
    engine, case, _ = load_case(workdir)
    lattice = case.lattice_geometry
    return {
        "case_id": case_id,
        "engine": engine,
        "case": case.to_dict(),
        "result": result.to_dict(),
        "reference": reference(case).to_dict(),
        "lattice": None if lattice is None else lattice_view(lattice, result),
    }
