"""Coulomb friction in the DEM case: validated, refused where not modelled, rendered into the
LAMMPS input as typed values, and never validated against the frictionless references."""

from __future__ import annotations

import json
from functools import cache

import numpy as np
import pandas as pd
import pytest
from random_beds import jammed_bed

from analysis.dem.api import check_case, friction_engines, simulate, write_case
from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
from analysis.dem.reference import (
    NoReferenceError,
    case_record,
    network_beside_pma,
    network_reference,
    no_reference,
    reference,
)
from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.materials import STAINLESS_304
from analysis.models.network import solve_network
from analysis.models.sticking import tangent_response
from analysis.report.claims import friction_claims
from analysis.report.friction import COLUMNS as FRICTION_COLUMNS
from analysis.report.friction import friction_states, friction_table
from analysis.validation import ParameterError

T1 = 300.0
#: Tolerance of the uniform-T runs: their heat-imbalance criterion stalls near 1.4e-8 on the
#: round-off of the explicit temperature update (docs/assumptions.md, F2).
TOL = 1e-7


@cache
def bed() -> PackingBed:
    return PackingBed(jammed_bed(1))


def frictional(mu: float, t: float = 340.0, path: str | None = None) -> DEMCase:
    return DEMCase(
        bed(),
        Loads(t, t, t_ref=T1, path=path),
        Laws(STAINLESS_304, "same", "batchelor-obrien", mu),
        RunControl(TOL, max_steps=1_000_000),
    )


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), "0.3", True, None])
def test_friction_is_validated(bad):
    with pytest.raises(ParameterError, match="friction"):
        Laws(friction=bad)


def test_frictionless_description_is_unchanged_and_friction_round_trips():
    lattice = DEMCase.lattice(strain=0.005, t_cold=T1, t_hot=800.0)
    assert lattice.laws.friction == 0.0
    assert "friction" not in lattice.to_dict()["laws"]
    rough = DEMCase.lattice(strain=0.005, t_cold=T1, t_hot=800.0, friction=0.3)
    assert rough.to_dict()["laws"]["friction"] == 0.3
    assert DEMCase.from_dict(rough.to_dict()).laws.friction == 0.3
    assert DEMCase.from_dict(lattice.to_dict()).laws.friction == 0.0


def test_engines_without_friction_refuse_it(tmp_path):
    assert friction_engines() == ("lammps", "liggghts")
    with pytest.raises(ParameterError, match=r"friction 0\.3.*frictionless.*lammps, liggghts"):
        write_case(frictional(0.3), tmp_path, "yade")
    assert not any(tmp_path.iterdir())


def test_liggghts_refuses_friction_on_its_staircase_ramp(tmp_path):
    """Each increment of LIGGGHTS's staircase redefines the walls (erasing the wall
    contacts' tangential history): a frictional case that ramps is refused before any
    file; the sudden path and the isothermal state at T_ref are accepted."""
    with pytest.raises(ParameterError, match=r"quasi-static path.*tangential history.*sudden"):
        write_case(frictional(0.3).with_conductance("liggghts"), tmp_path / "ramp", "liggghts")
    assert not (tmp_path / "ramp").exists()
    sudden = frictional(0.3, path="sudden")
    text = write_case(sudden.with_conductance("liggghts"), tmp_path / "sudden", "liggghts")
    assert "coefficientFriction peratomtypepair 1 0.3" in text.read_text()
    iso = frictional(0.3, t=T1).with_conductance("liggghts")
    assert (
        "coefficientFriction peratomtypepair 1 0.3"
        in write_case(iso, tmp_path / "iso", "liggghts").read_text()
    )
    smooth = write_case(frictional(0.0).with_conductance("liggghts"), tmp_path / "s", "liggghts")
    assert "coefficientFriction peratomtypepair 1 0.0" in smooth.read_text()


def test_lammps_input_carries_the_typed_friction(tmp_path):
    text = write_case(frictional(0.3), tmp_path / "rough", "lammps").read_text()
    assert text.count("tangential mindlin NULL 0.0 0.3 heat radius") == 3  # pair, two walls
    assert "linear_nohistory" not in text
    assert "fix             motion all nve/sphere" in text
    assert "viscous/sphere" in text
    smooth = write_case(frictional(0.0), tmp_path / "smooth", "lammps").read_text()
    assert smooth.count("tangential linear_nohistory 0.0 0.0 heat radius") == 3
    assert "nve/sphere" not in smooth
    assert "viscous/sphere" not in smooth
    meta = json.loads((tmp_path / "rough" / "case.json").read_text())
    assert meta["case"]["laws"]["friction"] == 0.3


def test_a_frictional_case_claims_no_reference():
    case = check_case(frictional(0.3), "lammps")
    assert "no exact reference" in no_reference(case)
    assert no_reference(frictional(0.0)) == ""
    with pytest.raises(NoReferenceError, match=r"friction 0\.3"):
        reference(case)
    with pytest.raises(NoReferenceError):
        network_reference(case)
    rough_lattice = DEMCase.lattice(strain=0.005, t_cold=T1, t_hot=800.0, friction=0.3)
    assert network_beside_pma(rough_lattice.with_conductance("batchelor-obrien")) is None
    with pytest.raises(NoReferenceError):
        reference(rough_lattice.with_conductance("batchelor-obrien"))


def test_frictional_lammps_run_converges_and_is_labelled(tmp_path):
    """A real LAMMPS run of a 108-sphere bed heated uniformly by 40 K at a fixed gap with
    μ = 0.3: it converges, its record has no reference and says why, and its wall force is
    not the frictionless network's (the friction is in the run)."""
    case = frictional(0.3)
    res = simulate(case, "lammps", tmp_path)
    assert res.converged
    record = case_record(tmp_path, "rough", res)
    assert record["reference"] is None
    assert "no exact reference" in record["no_reference"]
    assert record["case"]["laws"]["friction"] == 0.3
    smooth = reference(check_case(frictional(0.0), "lammps"))
    assert abs(res.force_N / smooth.force_N - 1.0) > 1e-4


def test_friction_study_meets_the_network_without_friction_and_moves_with_it(tmp_path):
    """Six real LAMMPS runs (three fixed-gap states × μ = 0, 0.3) of the generated n = 30
    seed 1 bed at 1 MPa: the frictionless row meets the network solver's states, the
    frictional one differs and carries no deviation; every state's case directory keeps its
    input."""
    spec = PackingSpec(n=30, seed=1, stress=1e6)
    smooth, rough = friction_states(
        {1e6: (generate_packing(spec).packing, spec)},
        engine="lammps",
        root=tmp_path,
        friction=0.3,
        thermal_load=1.0,
        t_ref=T1,
        strain=1e-5,
        control=RunControl(1e-9, max_steps=3_000_000),
        rtol=1e-4,
    )
    assert smooth["friction"] == 0.0
    assert rough["friction"] == 0.3
    assert smooth["network_deviation"] <= 1e-4
    assert np.isnan(rough["network_deviation"])
    assert rough["stiffness_Pa"] > 1.05 * smooth["stiffness_Pa"]  # measured × 1.34
    assert rough["tangent_beta_per_K"] < smooth["tangent_beta_per_K"]
    for mu in ("0", "0.3"):
        for state in ("ref", "hot", "squeezed"):
            assert (tmp_path / f"sigma1e+06_mu{mu}" / state / "in.lammps").is_file()
    table = friction_table([[smooth, rough]])
    assert list(table.columns) == list(FRICTION_COLUMNS)
    assert table["tangent_beta_ratio"].iloc[0] == 1.0
    assert table["tangent_beta_ratio"].iloc[1] == pytest.approx(
        rough["tangent_beta_per_K"] / smooth["tangent_beta_per_K"], rel=1e-12
    )
    assert table["sticking_deviation"].iloc[1] < 1e-2  # measured 1.5e-3: no contact slides
    assert table["sticking_oedometric_beta_ratio"].iloc[1] < table["tangent_beta_ratio"].iloc[1]


def _table(ratios: list[float], deviation: float = 1e-7, slip: float = 0.0) -> pd.DataFrame:
    """A friction table of one bed per ratio: the frictionless row β = 4α, the frictional
    one β = 4α × ratio (every other property scaled alike), its sticking limit the same
    ratio off by ``slip`` (its pushed-wall β the ratio squared)."""
    rows = []
    for seed, ratio in enumerate(ratios, start=1):
        for mu, scale, sticking in ((0.0, 1.0, 1.0), (0.3, ratio, ratio * (1.0 + slip))):
            rows.append(
                {
                    "packing": "random",
                    "n": 30,
                    "seed": seed,
                    "stress_Pa": 1e6,
                    "material": "304ss",
                    "friction": mu,
                    "method": "lammps",
                    "expansion_per_K": 1.7e-5,
                    "alpha_tilde_eq22_per_K": 0.6 * 1.7e-5,
                    "thermal_stress_coefficient_Pa_per_K": 4e4 * scale,
                    "stiffness_Pa": 1e9,
                    "tangent_beta_per_K": 4e-5 * scale,
                    "sticking_thermal_stress_coefficient_Pa_per_K": 4e4 * sticking,
                    "sticking_stiffness_Pa": 1e9,
                    "sticking_tangent_beta_per_K": 4e-5 * sticking,
                    "sticking_oedometric_stiffness_Pa": 1e9 / sticking,
                    "sticking_oedometric_tangent_beta_per_K": 4e-5 * sticking**2,
                    "network_deviation": deviation if mu == 0.0 else float("nan"),
                }
            )
    return friction_table([rows])


def test_friction_claims_follow_the_measured_ratios():
    """β_μ/β_0 = 0.7 ± 0.1 moves β (found −0.3), Eq 22 misses it; a ratio of 1.05 does not
    move it; the frictionless rows' deviation is judged against rtol; rows at their sticking
    limit hold that claim, a 2 % miss (a contact that slid) does not."""
    claims = friction_claims(_table([0.6, 0.7, 0.8]), 1e-4).set_index("claim")
    assert claims.loc["friction_moves_beta", "found"] == pytest.approx(-0.3, rel=1e-12)
    assert bool(claims.loc["friction_moves_beta", "holds"])
    assert not bool(claims.loc["sc_alpha_tilde_predicts_frictional_beta", "holds"])
    assert bool(claims.loc["frictionless_lammps_equals_network", "holds"])
    small = friction_claims(_table([1.05], deviation=2e-4), 1e-4).set_index("claim")
    assert not bool(small.loc["friction_moves_thermal_stress", "holds"])
    assert not bool(small.loc["frictionless_lammps_equals_network", "holds"])
    assert bool(claims.loc["frictional_lammps_is_sticking_limit", "holds"])
    assert claims.loc["frictional_lammps_is_sticking_limit", "found"] < 1e-12
    assert "friction_moves_pushed_wall_beta" not in claims.index  # the random claims judge it
    slid = friction_claims(_table([0.7], slip=0.02), 1e-4).set_index("claim")
    assert slid.loc["frictional_lammps_is_sticking_limit", "found"] == pytest.approx(
        1 - 1 / 1.02, rel=1e-9
    )
    assert not bool(slid.loc["frictional_lammps_is_sticking_limit", "holds"])
    unknown = _table([0.7, 0.8])
    unknown.loc[unknown["seed"].eq(2), "sticking_deviation"] = float("nan")
    none = (
        friction_claims(unknown, 1e-4).set_index("claim").loc["frictional_lammps_is_sticking_limit"]
    )
    assert none["found"] < 1e-12
    assert bool(none["holds"])
    assert "1 without a value" in none["judged_on"]
    assert friction_claims(_table([1.0]).iloc[:1], 1e-4).empty  # no frictional row


def test_frictionless_small_heating_meets_the_tangent_the_sticking_limit_lowers(tmp_path):
    """The μ = 0 run of the generated n = 30 seed 1 bed (1 MPa) heated by 0.01 K at its gap
    meets the frictionless tangent of ``analysis.models.sticking`` (measured 7.9e-5: the
    increment's curvature); the sticking limit is 4 % below it (each friction engine meets
    that limit in tests/test_engine_contract.py)."""
    packing = generate_packing(PackingSpec(n=30, seed=1, stress=1e6)).packing
    state = solve_network(packing, STAINLESS_304, T1, T1, t_ref=T1)
    sticking = tangent_response(packing, state, STAINLESS_304, sticking=True)
    smooth = tangent_response(packing, state, STAINLESS_304, sticking=False)
    dt = 0.01
    laws = Laws(STAINLESS_304, "same", "batchelor-obrien", 0.0)
    loads = Loads(T1 + dt, T1 + dt, t_ref=T1)
    case = DEMCase(PackingBed(packing), loads, laws, RunControl(1e-9, max_steps=3_000_000))
    result = simulate(case, "lammps", tmp_path)
    free = (result.force_N - state.force_N) / packing.cross_section / dt
    assert free == pytest.approx(smooth.thermal_stress_coefficient_Pa_per_K, rel=3e-4)
    assert sticking.thermal_stress_coefficient_Pa_per_K < 0.97 * free
