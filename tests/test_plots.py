from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure
from matplotlib.text import Annotation

from analysis.models.solve import Setup
from analysis.readings import Readings
from analysis.report import figures as plots
from analysis.report.dem_tables import dem_tables, dem_validation
from analysis.report.tables import (
    alpha_tilde_table,
    displacement_profiles,
    model_curves,
    ratio_map,
    readings_sensitivity,
)

LOW_HIGH_DT = [40.0, 1000.0]
LOW_HIGH_EPS = [0.005, 0.05]


@pytest.fixture(scope="module")
def setup():
    from analysis.materials import STAINLESS_304

    return Setup(STAINLESS_304, 4, 1e-3, 300.0, 300.0)


@pytest.fixture(scope="module")
def model_tables(setup):
    return {
        "curves": model_curves(
            setup, np.linspace(0.002, 0.05, 5), [0.0, 500.0, 1000.0], LOW_HIGH_DT, LOW_HIGH_EPS
        ),
        "ratio": ratio_map(setup, np.linspace(0.002, 0.05, 4), [0.0, 500.0, 1000.0]),
        "profiles": displacement_profiles(setup, [(e, 1000.0) for e in LOW_HIGH_EPS]),
        "alpha": alpha_tilde_table(setup, np.linspace(0.002, 0.05, 5), LOW_HIGH_DT),
        "sensitivity": readings_sensitivity(setup, [(0.005, 1000.0), (0.05, 40.0)]),
    }


@pytest.fixture(scope="module")
def empty_dem():
    cases, particles = dem_tables([])
    return cases, particles, dem_validation(cases, particles, Readings())


def _marker_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_linestyle() == "None"]


def test_every_figure_draws_without_dem(model_tables, empty_dem, tmp_path: Path):
    cases, particles, validation = empty_dem
    inputs = {
        "fig2_force_ratio": {"ratio": model_tables["ratio"], "validation": validation},
        "fig3_heat_ratio": {
            "ratio": model_tables["ratio"],
            "validation": validation,
            "conductance": "batchelor-obrien",
        },
        "fig4_force_vs_strain": {
            "curves": model_tables["curves"],
            "dem": cases,
            "thermal_loads": LOW_HIGH_DT,
        },
        "fig5_force_vs_thermal_load": {
            "curves": model_tables["curves"],
            "dem": cases,
            "strains": LOW_HIGH_EPS,
        },
        "fig6_heat_vs_thermal_load": {
            "curves": model_tables["curves"],
            "dem": cases,
            "strains": LOW_HIGH_EPS,
        },
        "fig7_heat_vs_strain": {
            "curves": model_tables["curves"],
            "dem": cases,
            "thermal_loads": LOW_HIGH_DT,
        },
        "fig8_displacement": {
            "profiles": model_tables["profiles"],
            "dem_particles": particles,
            "loads": [(e, 1000.0) for e in LOW_HIGH_EPS],
        },
        "alpha_tilde": {"alpha": model_tables["alpha"]},
        "dem_validation": {"validation": validation},
        "readings_sensitivity": {"sensitivity": model_tables["sensitivity"]},
    }
    assert set(inputs) == set(plots.FIGURES)
    for name, kwargs in inputs.items():
        fig = plots.FIGURES[name](**kwargs)
        assert isinstance(fig, Figure), name
        png, svg = tmp_path / f"{name}.png", tmp_path / f"{name}.svg"
        plots.save(fig, png, svg)
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<svg" in svg.read_text()


def test_sweep_figure_has_one_panel_per_value_and_three_models(model_tables, empty_dem):
    fig = plots.fig_force_vs_strain(model_tables["curves"], empty_dem[0], LOW_HIGH_DT)
    assert len(fig.axes) == 2
    for ax, dt in zip(fig.axes, LOW_HIGH_DT, strict=True):
        assert f"ΔT = {dt:g} K" in ax.get_title()
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert labels == ["PMA", "CMA", "Improved-CMA"]
        pma = ax.get_lines()[0]
        rows = model_tables["curves"]
        rows = rows[(rows.sweep == "strain") & (rows.delta_T_K == dt) & (rows.model == "pma")]
        np.testing.assert_allclose(pma.get_ydata(), rows.sort_values("strain")["force_N"])
        np.testing.assert_allclose(pma.get_xdata(), rows.sort_values("strain")["strain"] * 100)


def test_ratio_map_colour_scale_is_centred_on_one(model_tables, empty_dem):
    fig = plots.fig_ratio_map(model_tables["ratio"], empty_dem[2], "force")
    mesh = fig.axes[0].collections[0]
    lo, hi = mesh.norm.vmin, mesh.norm.vmax
    assert lo + hi == pytest.approx(2.0)
    ratios = model_tables["ratio"]["force_ratio_cma"]
    assert lo <= ratios.min()
    assert hi >= ratios.max()


def test_sensitivity_cells_show_the_table_values(model_tables):
    fig = plots.fig_readings_sensitivity(model_tables["sensitivity"])
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert "-75.0" in texts  # Eq 8 as printed quarters the PMA heat flow
    assert "n/a" not in texts  # ΔT > 0 at both loads


@pytest.mark.engine
def test_dem_results_are_drawn_on_their_panels(setup, model_tables, tmp_path: Path):
    from analysis.dem.api import simulate
    from analysis.dem.case import DEMCase
    from analysis.dem.reference import case_record

    records = []
    for eps, dt in ((0.005, 40.0), (0.05, 1000.0)):
        case = DEMCase.lattice(n_particles=4, strain=eps, t_cold=300.0, t_hot=300 + dt)
        workdir = tmp_path / f"{eps}_{dt}"
        result = simulate(case, "lammps", workdir)
        records.append((f"{eps}_{dt}", case_record(workdir, f"{eps}_{dt}", result)))
    cases, particles = dem_tables(records)
    validation = dem_validation(cases, particles, Readings())

    fig = plots.fig_force_vs_strain(model_tables["curves"], cases, LOW_HIGH_DT)
    for ax, (eps, dt) in zip(fig.axes, ((0.005, 40.0), (0.05, 1000.0)), strict=True):
        (dem,) = _marker_lines(ax)
        assert dem.get_label() == "DEM (LAMMPS)"
        np.testing.assert_allclose(dem.get_xdata(), [eps * 100])
        row = cases[(cases.strain == eps) & (cases.delta_T_K == dt)]
        np.testing.assert_allclose(dem.get_ydata(), row["force_N"])
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend == ["PMA", "CMA", "Improved-CMA", "DEM (LAMMPS)"]

    fig = plots.fig_displacement(model_tables["profiles"], particles, [(0.05, 1000.0)])
    (dem,) = _marker_lines(fig.axes[0])
    assert len(dem.get_xdata()) == 4

    fig = plots.fig_ratio_map(model_tables["ratio"], validation, "force")
    ax = fig.axes[0]
    notes = [t for t in ax.texts if isinstance(t, Annotation)]
    assert [t.get_text() for t in notes] == [
        f"{v:.2f}"
        for v in validation.drop_duplicates(["strain", "delta_T_K"])["force_ratio_cma_dem"]
    ]
    fig = plots.fig_dem_validation(validation)
    markers = [ln for ln in _marker_lines(fig.axes[0]) if len(ln.get_xdata())]
    assert sum(len(ln.get_xdata()) for ln in markers) == 2
    assert pd.Series(validation["err_force"]).max() < 1e-4
