"""Random packings in both engines against the network solver, and the DEM heating path.

Real engine runs (LAMMPS wheel, Debian's LIGGGHTS) on a 108-sphere seeded polydisperse
packing: seconds each.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from random_beds import jammed_bed, jittered_fcc

from analysis.dem.api import simulate, write_case
from analysis.dem.case import DEMCase, LatticeBed, Laws, Loads, PackingBed, RunControl
from analysis.dem.reference import reference
from analysis.dem.result import RAMP_PAIRS_OPENED, hold_windows, ramp_events
from analysis.materials import STAINLESS_304, get_material
from analysis.models.network import UnjammedError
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
    assert meta["heating"]["hold"]["t_K"] == T1
    assert set(meta["numerics"]["initial_temperature_K"]) == {T1}  # the ramp starts at T_ref
    assert DEMCase.from_dict(meta["case"], case.packing).path == "quasi-static"
    with pytest.raises(ParameterError, match="path"):
        Loads(T1, 800.0, path="slow")
    with pytest.raises(ParameterError, match="ramp_times"):
        RunControl(ramp_times=0.5)


@pytest.mark.parametrize(("engine", "ramp", "law"), [("lammps", "linear", "batchelor-obrien"),
                                                     ("liggghts", "staircase", "liggghts")])  # fmt: skip
def test_case_json_records_the_hold_and_the_ramp(engine, ramp, law, tmp_path):
    """The hold at T_ref and the ramp of the quasi-static path are in ``case.json`` with the
    values the engine input uses; a sudden start records neither."""
    case = DEMCase(PackingBed(jammed_bed(1, law)), Loads(T1, T1 + 500.0, t_ref=T1),
                   Laws(STAINLESS_304, "same", law), RunControl(1e-9, ramp_times=20.0))  # fmt: skip
    text = write_case(case, tmp_path / "qs", engine).read_text()
    meta = json.loads((tmp_path / "qs" / "case.json").read_text())
    heating, window = meta["heating"], meta["numerics"]["window_steps"]
    assert heating["path"] == "quasi-static"
    assert heating["ramp"] == ramp
    assert heating["ramp_times"] == 20.0
    assert heating["from_K"] == [T1, T1]
    assert heating["to_K"] == [T1, T1 + 500.0]
    assert heating["ramp_steps"] == heating["ramp_windows"] * window > 0
    hold = heating["hold"]
    assert hold["t_K"] == T1
    assert hold["criterion"] == ["force_change", "force_imbalance"]
    assert hold["tolerance"] == 1e-9
    assert hold["window_steps"] == window
    assert hold["max_windows"] == meta["numerics"]["max_steps"] // window
    # the values the input runs with
    assert f"variable        hold_window loop {hold['max_windows']}" in text
    assert re.search(rf"hold_window}}? >= {hold['min_windows']}\b", text)
    assert f"ramp_window loop {heating['ramp_windows']}" in text
    sudden = DEMCase(case.bed, Loads(T1, T1 + 500.0, path="sudden"), case.laws, case.control)
    write_case(sudden, tmp_path / "sudden", engine)
    meta = json.loads((tmp_path / "sudden" / "case.json").read_text())
    assert meta["heating"]["path"] == "sudden"
    assert meta["heating"]["ramp"] == "none"
    assert meta["heating"]["ramp_steps"] == 0
    assert meta["heating"]["hold"] is None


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


def _ramp_history(force: np.ndarray, pairs: np.ndarray) -> pd.DataFrame:
    m = force.size
    hot = np.linspace(T1, T1 + 1000.0, m)
    ramp = pd.DataFrame({"step": 100 * np.arange(1, m + 1), "ramp": 1, "t_cold_K": T1,
                         "t_hot_K": hot, "n_pairs": pairs, "force_cold_N": force,
                         "force_hot_N": force})  # fmt: skip
    hold = pd.DataFrame({"step": [100 * m + 100], "force_cold_N": [force[-1]],
                         "force_hot_N": [force[-1]]})  # fmt: skip
    return pd.concat([ramp, hold], ignore_index=True)


def test_ramp_events_flag_force_jumps_and_opened_contacts():
    windows = np.arange(60)
    smooth = 100.0 * (1.0 + 0.002 * windows + 1e-5 * windows**2)
    pairs = 470 + windows // 8  # contacts close one by one
    assert ramp_events(_ramp_history(smooth, pairs)) == ()
    assert ramp_events(_ramp_history(smooth, pairs).drop(columns="ramp")) == ()
    snapped = smooth.copy()
    snapped[30:] -= 5.0  # the bed gave way in window 30
    events = ramp_events(_ramp_history(snapped, pairs))
    assert [e.step for e in events] == [3100]
    assert events[0].force_jump == pytest.approx(5.0 / snapped[30], rel=0.05)
    assert events[0].t_hot_K == pytest.approx(T1 + 1000.0 * 30 / 59)
    opened = pairs.copy()
    opened[42:] -= RAMP_PAIRS_OPENED
    (event,) = ramp_events(_ramp_history(smooth, opened))
    assert (event.step, event.pairs_opened) == (4300, RAMP_PAIRS_OPENED)


def test_unjammed_packing_case_is_refused_before_any_engine(tmp_path):
    p = jammed_bed(1)
    pos = p.positions.copy()
    pos[:, 0] *= 0.9  # every sphere off the hot wall: nothing carries load across the gap
    case = DEMCase(PackingBed(p.with_positions(pos)), Loads(T1, T1 + 500.0))
    with pytest.raises(UnjammedError, match="no load path between the walls"):
        write_case(case, tmp_path, "lammps")
    assert not (tmp_path / "in.lammps").exists()


def test_a_packing_without_an_exact_reference_is_refused_before_any_engine(tmp_path):
    # The network solver takes a constant expansion coefficient: a tabulated thermal strain
    # on a packing would run unchecked, so it is refused before the engine's files exist.
    case = DEMCase(
        PackingBed(jammed_bed(1)),
        Loads(T1, T1 + 500.0),
        Laws(get_material("304ss-alpha-t"), "same", "batchelor-obrien"),
    )
    with pytest.raises(ParameterError, match=r"needs an exact reference.*tabulated thermal strain"):
        write_case(case, tmp_path, "lammps")
    assert not (tmp_path / "in.lammps").exists()


@pytest.mark.parametrize(("engine", "law", "tol"), [("lammps", "batchelor-obrien", 1e-6),
                                                    ("liggghts", "liggghts", 1e-5)])  # fmt: skip
def test_unbalanced_packing_is_relaxed_at_t_ref_before_the_ramp(engine, law, tol, tmp_path):
    """The jittered FCC bed as built is out of balance: both the solver and the DEM relax it
    at T_ref first (the DEM holding its walls at T_ref), then heat it along the ramp."""
    case = DEMCase(PackingBed(jittered_fcc(1)), Loads(T1, T1 + 500.0),
                   Laws(STAINLESS_304, "same", law), RunControl(1e-9))  # fmt: skip
    res = simulate(case, engine, tmp_path)
    assert hold_windows(res.history) > 2
    ref = reference(case)
    assert res.force_N == pytest.approx(ref.force_N, rel=tol)
    assert res.heat_W == pytest.approx(ref.heat_W, rel=tol)
