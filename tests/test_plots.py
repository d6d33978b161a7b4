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
def random_table():
    """The chain and one generated 30-sphere bed at 1 MPa, 340 K (network solver)."""
    from analysis.geometry.generate import generate_packing
    from analysis.materials import STAINLESS_304
    from analysis.report.random_beds import (
        chain_states,
        effective_properties_table,
        packing_spec,
        random_states,
    )

    section = {"polydispersity": 0.1, "size_ratio": None}
    spec = packing_spec(30, 1, 1e6, section, 1e-3, STAINLESS_304)
    bed = generate_packing(spec).packing
    return effective_properties_table(
        [
            chain_states(4, 1e-3, STAINLESS_304, [1e6], [340.0], 300.0),
            random_states({1e6: (bed, spec)}, [340.0], 300.0),
        ]
    )


@pytest.fixture(scope="module")
def empty_dem():
    cases, particles = dem_tables([])
    return cases, particles, dem_validation(cases, particles, Readings())


def _marker_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_linestyle() == "None"]


def test_every_figure_draws_without_dem(model_tables, empty_dem, random_table, tmp_path: Path):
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
        "validity_map": {"ratio": model_tables["ratio"]},
        "random_beds": {"properties": random_table},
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


def test_ratio_map_colour_scale_spans_the_data_white_at_one(model_tables, empty_dem):
    fig = plots.fig_ratio_map(model_tables["ratio"], empty_dem[2], "force")
    mesh = fig.axes[0].collections[0]
    ratios = model_tables["ratio"]["force_ratio_cma"]
    assert mesh.norm.vmin == pytest.approx(ratios.min())
    assert mesh.norm.vmax == pytest.approx(ratios.max())
    assert mesh.norm(1.0) == pytest.approx(0.5)


def test_ratio_norm_is_one_sided_when_every_ratio_is_above_one():
    norm, cmap = plots.ratio_norm([1.02, 1.3, np.nan])
    assert (norm.vmin, norm.vmax, cmap) == (1.02, 1.3, "Reds")


def test_map_contour_labels_do_not_overlap(model_tables, empty_dem):
    fig = plots.fig_ratio_map(model_tables["ratio"], empty_dem[2], "force")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in fig.axes[0].texts if t.get_text()]
    assert len(boxes) >= 2
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert not a.overlaps(b)


def _gids(ax, prefix="validity:"):
    found = [a for a in ax.get_children() if str(a.get_gid() or "").startswith(prefix)]
    return {a.get_gid() for a in found}, found


def test_exceedance_spans_interpolate_the_crossings():
    x = [0.0, 1.0, 2.0, 3.0, 4.0]
    v = [0.0, 0.2, 0.0, 0.4, 0.4]
    assert plots.exceedance_spans(x, v, 0.1) == [(0.5, 1.5), (2.25, 4.0)]
    assert plots.exceedance_spans(x, v, 1.0) == []
    assert plots.exceedance_spans(x, [np.nan, 1, 1, 1, 1], 0.5) == [(1.0, 4.0)]


def test_sweeps_shade_where_the_pma_state_leaves_the_model(model_tables, empty_dem):
    curves = model_tables["curves"]
    fig = plots.fig_force_vs_strain(curves, empty_dem[0], LOW_HIGH_DT)
    ax = fig.axes[0]
    names, spans = _gids(ax)
    assert names == {f"validity:{lim.column}" for lim in plots.LIMITS}
    rows = curves[(curves.sweep == "strain") & (curves.delta_T_K == 40.0) & (curves.model == "pma")]
    rows = rows.sort_values("strain")
    for lim in plots.LIMITS:
        expected = plots.exceedance_spans(rows["strain"], rows[lim.column], lim.level)
        drawn = [
            (p.get_x() / 100.0, (p.get_x() + p.get_width()) / 100.0)
            for p in spans
            if p.get_gid() == f"validity:{lim.column}"
        ]
        np.testing.assert_allclose(drawn, expected)
    legend_text = " ".join(t.get_text() for t in fig.legends[0].get_texts())
    assert "p0/p_y" in legend_text
    assert "a/R > 0.1" in legend_text
    assert "Bi" in legend_text


def test_maps_draw_the_validity_contours_at_their_limits(model_tables, empty_dem):
    ratio = model_tables["ratio"]
    for fig in (
        plots.fig_ratio_map(ratio, empty_dem[2], "force"),
        plots.fig_validity_map(ratio),
    ):
        levels = {}
        for ax in fig.axes:
            for artist in _gids(ax)[1]:
                if hasattr(artist, "levels"):
                    levels[artist.get_gid()] = list(artist.levels)
        for lim in plots.LIMITS:
            values = ratio[lim.column]
            if values.min() < lim.level < values.max():
                assert levels[f"validity:{lim.column}"] == [lim.level]
            else:
                assert f"validity:{lim.column}" not in levels
    # on this chain the map has no elastic point: the legend says so
    assert not ratio["elastic"].any()
    text = " ".join(t.get_text() for t in fig.legends[0].get_texts())
    assert "(outside everywhere)" in text


def test_displacement_panels_state_their_validity(model_tables, empty_dem):
    profiles = model_tables["profiles"]
    fig = plots.fig_displacement(profiles, empty_dem[1], [(0.05, 1000.0)])
    row = profiles[(profiles.strain == 0.05)].iloc[0]
    title = fig.axes[0].get_title()
    assert f"✗ a/R = {row['max_contact_radius_ratio']:.3g}" in title
    assert f"✗ p0/p_y = {row['max_pressure_to_yield_ratio']:.3g}" in title


def test_alpha_tilde_figure_draws_and_legends_both_forms(model_tables):
    fig = plots.fig_alpha_tilde(model_tables["alpha"])
    ax = fig.axes[0]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 2  # one Eq 23 curve per thermal load
    legend = ax.get_legend()
    styles = {
        t.get_text().split(" ")[0] + " " + t.get_text().split(" ")[1]: h.get_linestyle()
        for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)
    }
    assert styles["Eq 23"] == "--"
    assert styles["Eq 22"] == "-"


def test_engine_markers_differ_so_both_stay_visible():
    lammps, liggghts = plots._engine_style("lammps"), plots._engine_style("liggghts")
    assert liggghts["markersize"] < 0.6 * lammps["markersize"]
    assert liggghts["zorder"] > lammps["zorder"]
    assert lammps["markerfacecolor"] == "none"


def test_heat_figures_name_the_engines_left_out(model_tables):
    dem = pd.DataFrame(
        {
            "engine": ["lammps", "liggghts"],
            "conductance": ["batchelor-obrien", "liggghts"],
            "strain": [0.005, 0.005],
            "delta_T_K": [1000.0, 1000.0],
            "heat_flux_W_m2": [1e4, 1e4],
        }
    )
    fig = plots.fig_heat_vs_thermal_load(
        model_tables["curves"], dem, LOW_HIGH_EPS, "batchelor-obrien"
    )
    title = fig.get_suptitle()
    assert "not drawn: DEM (LIGGGHTS) (law liggghts)" in title
    assert "batchelor-obrien" in title
    fig = plots.fig_heat_vs_thermal_load(
        model_tables["curves"], dem[:1], LOW_HIGH_EPS, "batchelor-obrien"
    )
    assert "not drawn" not in fig.get_suptitle()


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
    pma = [ln for ln in markers if "vs network" not in str(ln.get_label())]
    network = [ln for ln in markers if "vs network" in str(ln.get_label())]
    assert sum(len(ln.get_xdata()) for ln in pma) == 2
    assert sum(len(ln.get_xdata()) for ln in network) == 2  # hollow: DEM vs network solver
    assert all(ln.get_markerfacecolor() == "none" for ln in network)
    assert pd.Series(validation["err_force"]).max() < 1e-4
    assert pd.Series(validation["err_force_network"]).max() < 1e-4
    assert pd.Series(validation["network_vs_pma_force"]).max() < 1e-9


def test_a_diverging_colour_bar_has_ticks_on_both_sides_of_one_inside_its_range():
    # The Fig 2 force ratio spans 0.88–1.87: a linear locator put no tick below 1.
    norm, _ = plots.ratio_norm(np.array([0.88363191554655, 1.86581927798076]))
    ticks = plots.colorbar_ticks(norm)
    assert (ticks < 1.0).sum() >= 2
    assert (ticks > 1.0).sum() >= 2
    assert 1.0 in ticks
    assert ticks.min() >= norm.vmin
    assert ticks.max() <= norm.vmax
    one_sided, _ = plots.ratio_norm(np.array([1.017, 1.2997]))
    assert len(plots.colorbar_ticks(one_sided)) == 5


def test_random_beds_title_names_the_state_of_the_tangents(random_table):
    """The title says where (c), (d), (f)'s tangents were taken: T_ref (the default table),
    or each state's T when the rows' tangent_temperature_K is their temperature."""
    assert "tangents at T_ref" in plots.fig_random_beds(random_table)._suptitle.get_text()
    heated = random_table.assign(tangent_temperature_K=random_table["temperature_K"])
    title = plots.fig_random_beds(heated)._suptitle.get_text()
    assert "tangents at each state's T" in title
    assert "lateral box rigid" in title  # random.box_expansion 0
    grown = random_table.assign(box_expansion_per_K=random_table["box_expansion_per_K"] + 1.73e-5)
    assert "box α_box = 1.73e-05/K" in plots.fig_random_beds(grown)._suptitle.get_text()


def test_random_beds_draws_the_friction_rows_as_stars(random_table):
    """The friction table's rows appear in (b), (d), (f): β/α = tangent β over α, the
    stiffness in GPa, the thermal stress in kPa/K, hollow without friction, filled with it,
    the sticking limit's pushed-wall β and stiffness as triangles; (a) names the contact
    mean."""
    from analysis.report.friction import friction_table

    base = {"packing": "random", "n": 30, "seed": 1, "stress_Pa": 1e6, "material": "304ss"}
    base |= {"method": "lammps", "expansion_per_K": 1.7e-5, "alpha_tilde_eq22_per_K": 1.0e-5}
    rows = [
        {**base, "friction": mu, "tangent_beta_per_K": beta, "stiffness_Pa": m,
         "thermal_stress_coefficient_Pa_per_K": dsig,
         "sticking_thermal_stress_coefficient_Pa_per_K": dsig, "sticking_stiffness_Pa": m,
         "sticking_tangent_beta_per_K": beta, "sticking_oedometric_stiffness_Pa": 1.5 * m,
         "sticking_oedometric_tangent_beta_per_K": beta / 1.5}
        for mu, beta, m, dsig in ((0.0, 3.4e-5, 1.2e9, 4.1e4), (0.3, 2.5e-5, 1.6e9, 3.9e4))
    ]  # fmt: skip
    fig = plots.fig_random_beds(random_table, friction_table([rows]), contact_mean="number")
    ax = fig.axes
    assert "ε_c: number mean" in ax[0].get_title()
    for k, want in ((1, [2.0, 2.5e-5 / 1.7e-5]), (3, [1.2, 1.6]), (5, [41.0, 39.0])):
        stars = [ln for ln in ax[k].get_lines() if ln.get_marker() == "*"]
        assert stars[0].get_markerfacecolor() == "none"
        assert stars[1].get_markerfacecolor() == "darkorange"
        np.testing.assert_allclose([ln.get_ydata()[0] for ln in stars], want, rtol=1e-12)
    # the frictional row's sticking limit under a pushed wall: triangles in (b), (d) only
    for k, want in ((1, 2.5e-5 / 1.5 / 1.7e-5), (3, 1.5 * 1.6)):
        (pushed,) = [ln for ln in ax[k].get_lines() if ln.get_marker() == "^"]
        np.testing.assert_allclose(pushed.get_ydata(), [want], rtol=1e-12)
    assert not [ln for ln in ax[5].get_lines() if ln.get_marker() == "^"]
