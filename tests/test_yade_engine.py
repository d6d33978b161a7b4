"""What only YADE does: its native conductance laws, its native thermal model, the hook."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from analysis.contact import conductance
from analysis.dem.api import check_case, simulate
from analysis.dem.case import DEMCase
from analysis.dem.engines.yade import ENGINE, native_reference, wall_radius
from analysis.dem.reference import reference
from analysis.validation import ParameterError

T_COLD = 300.0

needs_yade = pytest.mark.skipif(
    shutil.which("yade") is None, reason=f"YADE is not installed; {ENGINE.install_hint}"
)


def _case(strain, dt, **kw):
    return DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw)


def _thermal_cpp(k1, k2, r1, r2, pd, kern):
    """ThermalEngine::computeSolidSolidFluxes (pkg/pfv/Thermal.cpp, 2023.02a)."""
    d = r1 + r2 - pd
    big, small = max(r1, r2), min(r1, r2)
    if kern:
        rc = math.sqrt((-d + small - big) * (-d - small + big) * (-d + small + big)
                       * (d + small + big)) / (2.0 * d)  # fmt: skip
        return 2.0 * (k1 + k2) * rc * rc / d
    return 2.0 * (k1 + k2) * r1 * r2 / d


@pytest.mark.parametrize("law", ["yade", "yade-kern"])
@pytest.mark.parametrize(
    ("k1", "k2", "r1", "r2", "pd"),
    [(16.2, 16.2, 1e-3, 1e-3, 1e-5), (10.0, 30.0, 1e-3, 2e-3, 3e-5), (16.2, 16.2, 1e-3, 1e3, 2e-5)],
)
def test_native_laws_are_thermal_cpp(law, k1, k2, r1, r2, pd):
    mine = float(conductance(law, k1, k2, r1, r2, pd))
    assert mine == pytest.approx(_thermal_cpp(k1, k2, r1, r2, pd, law == "yade-kern"), rel=1e-9)


def test_native_law_is_far_from_the_paper():
    """Particle radii instead of the contact radius: 4.7x Batchelor-O'Brien on the chain."""
    h = conductance("yade", 16.2, 16.2, 1e-3, 1e-3, 1e-5)
    paper = conductance("batchelor-obrien", 16.2, 16.2, 1e-3, 1e-3, 1e-5)
    assert h / paper > 4.0


def test_native_mode_refuses_what_thermal_engine_lacks():
    with pytest.raises(ParameterError, match="'same'"):
        check_case(_case(0.05, 1000.0, conductance="yade", wall="rigid"), "yade")
    with pytest.raises(ParameterError, match="not"):
        check_case(_case(0.05, 1000.0, conductance="liggghts"), "yade")


@needs_yade
@pytest.mark.engine
def test_paper_mode_reaches_the_pma(tmp_path):
    case = check_case(_case(0.05, 1000.0), "yade")
    res = simulate(case, "yade", tmp_path)
    ref = reference(case)
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3


@needs_yade
@pytest.mark.engine
def test_native_mode_against_the_pma_under_yade_laws(tmp_path):
    """ThermalEngine with sphere walls: the PMA under YADE's laws predicts Q to 1e-5; F is
    off by 1.2e-4 because the incremental expansion R *= 1 + alpha dT is path dependent
    (docs/engine-yade.md), and both are far from the paper's steady state."""
    case = check_case(_case(0.05, 1000.0, conductance="yade"), "yade")
    res = simulate(case, "yade", tmp_path)
    ref = native_reference(case)
    assert wall_radius(case) == pytest.approx(1e3)
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert abs(res.force_N / ref.force_N - 1.0) <= 2e-4
    paper = reference(case.with_conductance("batchelor-obrien"))
    assert res.heat_W / paper.heat_W > 4.0
