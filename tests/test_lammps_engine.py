"""What only LAMMPS does: its modulus and conductivity mapping, rigid walls, blow-ups."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.dem.api import check_case, run_case, simulate, write_case
from analysis.dem.case import DEMCase
from analysis.dem.engines.lammps import ENGINE, effective_conductivity
from analysis.dem.errors import EngineFailedError
from analysis.dem.numerics import choose_numerics
from analysis.dem.reference import reference
from analysis.validation import ParameterError

T_COLD = 300.0


def _case(strain, dt, **kw):
    return check_case(
        DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw), "lammps"
    )


@pytest.mark.engine
def test_rigid_wall_matches_pma_rigid(tmp_path):
    case = _case(0.005, 1000.0, wall="rigid")
    res = simulate(case, "lammps", tmp_path)
    ref, same = reference(case), reference(_case(0.005, 1000.0))
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    # the wall model matters far more than the tolerance, so the test can tell them apart
    assert abs(ref.force_N / same.force_N - 1.0) > 1e-2


@pytest.mark.engine
def test_numerical_blow_up_fails_loudly(tmp_path):
    # an input whose explicit heat update is far beyond its stability bound (the heat
    # capacity edited down by 10^6 in the written input) must end as an engine failure
    write_case(_case(0.05, 1000.0), tmp_path, "lammps")
    path = tmp_path / ENGINE.files.input
    lines = path.read_text().splitlines()
    (i,) = [k for k, ln in enumerate(lines) if ln.startswith("fix             heat all heat/flow")]
    *head, capacity = lines[i].split()
    lines[i] = " ".join([*head, repr(float(capacity) * 1e-6)])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(EngineFailedError, match="numerically unstable"):
        run_case(tmp_path)
    assert not (tmp_path / ENGINE.files.atoms).exists()


def test_moduli_and_conductivities_are_mapped_onto_lammps():
    case = _case(0.05, 40.0)
    values = ENGINE.template_values(case, choose_numerics(case))
    assert values["pairs"][0]["k"] == "15.0"
    # rigid wall: E_eff = E/(1 - ν²) is passed as Emod = 2E, and k = 2 k_particle
    rigid = _case(0.05, 40.0, wall="rigid")
    wall = ENGINE.template_values(rigid, choose_numerics(rigid))["walls"][0]
    assert wall["emod"] == "386000000000.0"
    assert wall["k"] == "30.0"
    assert ENGINE.laws == ("batchelor-obrien", "eq8-printed", "arithmetic")


def test_a_law_lammps_cannot_represent_is_refused_before_writing(tmp_path):
    with pytest.raises(ParameterError, match="cannot represent it"):
        effective_conductivity("liggghts", 15.0, 15.0)
    case = DEMCase.lattice(strain=0.01, t_cold=300.0, t_hot=400.0, conductance="liggghts")
    with pytest.raises(ParameterError, match="cannot represent it"):
        write_case(case, tmp_path / "case", "lammps")
    assert not (tmp_path / "case").exists()
