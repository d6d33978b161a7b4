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


def frictional(mu: float, t: float = 340.0) -> DEMCase:
    return DEMCase(
        bed(),
        Loads(t, t, t_ref=T1),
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


@pytest.mark.parametrize("engine", ["liggghts", "yade"])
def test_engines_without_friction_refuse_it(engine, tmp_path):
    assert friction_engines() == ("lammps",)
    with pytest.raises(ParameterError, match=r"friction 0\.3.*frictionless.*lammps"):
        write_case(frictional(0.3), tmp_path, engine)
    assert not any(tmp_path.iterdir())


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
        thermal_load=40.0,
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


def _table(ratios: list[float], deviation: float = 1e-7) -> pd.DataFrame:
    """A friction table of one bed per ratio: the frictionless row β = 4α, the frictional
    one β = 4α × ratio (every other property scaled alike)."""
    rows = []
    for seed, ratio in enumerate(ratios, start=1):
        for mu, scale in ((0.0, 1.0), (0.3, ratio)):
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
                    "network_deviation": deviation if mu == 0.0 else float("nan"),
                }
            )
    return friction_table([rows])


def test_friction_claims_follow_the_measured_ratios():
    """β_μ/β_0 = 0.7 ± 0.1 moves β (found −0.3), Eq 22 misses it; a ratio of 1.05 does not
    move it; the frictionless rows' deviation is judged against rtol."""
    claims = friction_claims(_table([0.6, 0.7, 0.8]), 1e-4).set_index("claim")
    assert claims.loc["friction_moves_beta", "found"] == pytest.approx(-0.3, rel=1e-12)
    assert bool(claims.loc["friction_moves_beta", "holds"])
    assert not bool(claims.loc["sc_alpha_tilde_predicts_frictional_beta", "holds"])
    assert bool(claims.loc["frictionless_lammps_equals_network", "holds"])
    small = friction_claims(_table([1.05], deviation=2e-4), 1e-4).set_index("claim")
    assert not bool(small.loc["friction_moves_thermal_stress", "holds"])
    assert not bool(small.loc["frictionless_lammps_equals_network", "holds"])
    assert friction_claims(_table([1.0]).iloc[:1], 1e-4).empty  # no frictional row
