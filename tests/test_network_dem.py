"""Random packings in both engines against the network solver, and the DEM heating path.

Real engine runs (LAMMPS wheel, Debian's LIGGGHTS) on a 108-sphere seeded polydisperse
packing: seconds each.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from random_beds import jammed_bed

from analysis.dem.api import simulate, write_case
from analysis.dem.case import DEMCase, LatticeBed, Laws, Loads, PackingBed, RunControl
from analysis.dem.reference import reference
from analysis.materials import STAINLESS_304
from analysis.validation import ParameterError

T1 = 300.0


def packing_case(seed: int, dt: float, law: str, path: str | None = None) -> DEMCase:
    bed = PackingBed(jammed_bed(seed, law))
    return DEMCase(
        bed, Loads(T1, T1 + dt, path=path), Laws(STAINLESS_304, "same", law), RunControl(1e-9)
    )


def test_default_heating_paths_and_record(tmp_path):
    lattice = DEMCase(LatticeBed(0.005), Loads(T1, 800.0))
    assert lattice.path == "sudden"  # lattices do not rearrange: today's runs unchanged
    case = packing_case(1, 500.0, "batchelor-obrien")
    assert case.path == "quasi-static"
    write_case(case, tmp_path, "lammps")
    meta = json.loads((tmp_path / "case.json").read_text())
    assert meta["case"]["loads"]["path"] == "quasi-static"
    assert meta["heating"]["ramp_steps"] > 0
    assert meta["heating"]["ramp_steps"] % meta["numerics"]["window_steps"] == 0
    assert set(meta["numerics"]["initial_temperature_K"]) == {T1}  # the ramp starts at T_ref
    assert DEMCase.from_dict(meta["case"], case.packing).path == "quasi-static"
    with pytest.raises(ParameterError, match="path"):
        Loads(T1, 800.0, path="slow")
    with pytest.raises(ParameterError, match="ramp_times"):
        RunControl(ramp_times=0.5)


@pytest.mark.parametrize(("engine", "law", "tol"), [("lammps", "batchelor-obrien", 1e-6),
                                                    ("liggghts", "liggghts", 1e-5)])  # fmt: skip
@pytest.mark.parametrize("dt", [0.0, 500.0])
def test_random_packing_equals_the_network_solver(engine, law, tol, dt, tmp_path):
    case = packing_case(1, dt, law)
    ref = reference(case)
    assert ref.model == "network"
    assert ref.rearrangements == ()
    res = simulate(case, engine, tmp_path)
    assert res.force_N == pytest.approx(ref.force_N, rel=tol)
    if dt:
        assert res.heat_W == pytest.approx(ref.heat_W, rel=tol)
        ramp = res.history[res.history.get("ramp", 0) == 1]
        assert ramp["t_hot_K"].iloc[-1] == pytest.approx(T1 + dt)  # the ramp reached T2
    joined = ~np.isin(case.packing.ids, ref.rattlers)
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)[joined]) <= 1e-3
