"""Figures of the workflow: the paper's Figs 2–8, α̃(σ, T)/α, DEM validation, readings.

Every function takes tidy tables (``analysis.report.tables`` and the DEM tables) and returns a
``matplotlib`` figure; ``save`` writes it as PNG and SVG. DEM results are drawn on the model
curves wherever a DEM case lies on the plotted slice.

Every figure of a result also shows where it leaves the model's range (``LIMITS``, from the
validity columns of the tables): the maps draw the contours p0/p_y = 1, a/R = 0.1 and
Bi = 0.1 where they cross the grid; the sweeps shade the ranges beyond them; a legend on the
figure says what each line or shading means and gives the largest values on it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import LogNorm, Normalize, TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import ScalarFormatter
from numpy.typing import ArrayLike, NDArray

from analysis.dem.engines import REGISTRY
from analysis.models.validity import BIOT_LIMIT, SMALL_CONTACT_LIMIT
from analysis.report.friction import OEDOMETRIC
from analysis.report.random_beds import (
    NETWORK_CONDUCTANCE,
    converged,
    dem_rows,
    network_rows,
    random_summary,
    seed_count,
)

MODEL_STYLE: dict[str, dict[str, object]] = {
    "pma": {"label": "PMA", "color": "black", "linestyle": "-"},
    "cma": {"label": "CMA", "color": "tab:blue", "linestyle": "--"},
    "icma": {"label": "Improved-CMA", "color": "tab:red", "linestyle": "-."},
}
#: Marker and colour of each registered engine's DEM points, in registry order.
_ENGINE_LOOKS = (("o", "tab:green"), ("s", "tab:purple"), ("D", "tab:orange"), ("v", "tab:brown"))
ENGINE_STYLE: dict[str, dict[str, object]] = {
    name: {"label": f"DEM ({engine.label})", "marker": marker, "color": color}
    for (name, engine), (marker, color) in zip(REGISTRY.items(), _ENGINE_LOOKS, strict=False)
}
#: How each engine's points sit on the model curves, in registry order: the reference
#: engine a large open marker, each next one a smaller filled marker drawn above it, so
#: that every engine stays visible where the engines agree.
_MARKER_SIZES = (
    {"markersize": 10, "markerfacecolor": "none", "markeredgewidth": 1.6, "zorder": 3},
    {"markersize": 4.5, "markeredgewidth": 1.0, "zorder": 4},
    {"markersize": 2.5, "markeredgewidth": 0.8, "zorder": 5},
)
ENGINE_MARKERS: dict[str, dict[str, object]] = dict(zip(REGISTRY, _MARKER_SIZES, strict=False))
_OTHER_MARKERS: dict[str, object] = {"markersize": 7, "markerfacecolor": "none", "zorder": 3}


@dataclass(frozen=True)
class Limit:
    """A validity limit of the tables' column ``column``: the model is outside its range
    where the value exceeds ``level``."""

    column: str
    level: float
    symbol: str
    meaning: str
    shading: dict[str, object]
    line: dict[str, object]


#: The three limits of ``analysis.models.validity`` (Johnson 1985; Eqs 9, 10).
LIMITS: tuple[Limit, ...] = (
    Limit(
        "max_pressure_to_yield_ratio",
        1.0,
        "p0/p_y",
        "yield: Hertz peak pressure p0 > p_y = 1.6 σ_y(T)",
        {"facecolor": "tab:red", "alpha": 0.08, "edgecolor": "none"},
        {"colors": "tab:red", "linestyles": "solid", "linewidths": 1.4},
    ),
    Limit(
        "max_contact_radius_ratio",
        SMALL_CONTACT_LIMIT,
        "a/R",
        f"large contact: a/R > {SMALL_CONTACT_LIMIT:g} (Hertz needs a ≪ R)",
        {"facecolor": "none", "edgecolor": "0.7", "hatch": "/", "linewidth": 0.0},
        {"colors": "0.2", "linestyles": "dashed", "linewidths": 1.4},
    ),
    Limit(
        "biot_number",
        BIOT_LIMIT,
        "Bi",
        f"Biot number Bi = 2a/(πR) > {BIOT_LIMIT:g} (Eq 10)",
        {"facecolor": "none", "edgecolor": "0.8", "hatch": "\\", "linewidth": 0.0},
        {"colors": "0.2", "linestyles": "dotted", "linewidths": 1.6},
    ),
)
QUANTITY: dict[str, tuple[str, str, float]] = {
    # column, axis label, scale to the plotted unit
    "force": ("force_N", "compaction force F [N]", 1.0),
    "heat_flux": ("heat_flux_W_m2", "heat flux q [kW/m²]", 1e-3),
}
PANEL = "abcdefgh"
FloatArray = NDArray[np.float64]


def save(fig: Figure, png: Path | str, svg: Path | str) -> None:
    """Write ``fig`` as PNG (150 dpi) and SVG, then close it."""
    fig.savefig(png, dpi=150)
    fig.savefig(svg)
    plt.close(fig)


def _legend(fig: Figure, ax: plt.Axes) -> None:
    """One legend in ``ax`` with the entries of every panel of ``fig`` (first label wins)."""
    entries: dict[str, object] = {}
    for other in fig.axes:
        for handle, label in zip(*other.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    ax.legend(list(entries.values()), list(entries), loc="best", fontsize=9)


def exceedance_spans(x: ArrayLike, values: ArrayLike, level: float) -> list[tuple[float, float]]:
    """The intervals of ``x`` (sorted) where ``values`` > ``level``.

    Each end inside the data is the linear-interpolation crossing
    x* = x_i + (level − v_i)(x_k − x_i)/(v_k − v_i) between the exceeding sample i and its
    neighbour k; an end at the edge of the data, or next to a NaN (which counts as not
    exceeding), is the sample itself.
    """
    x = np.asarray(x, dtype=float)
    v = np.asarray(values, dtype=float)
    above = np.nan_to_num(v, nan=-np.inf) > level
    edges = np.diff(np.concatenate(([0], above.astype(int), [0])))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1

    def crossing(i: int, k: int) -> float:
        """Crossing between the exceeding sample i and its neighbour k (i itself if v_k is NaN)."""
        if not np.isfinite(v[k]):
            return float(x[i])
        return float(x[i] + (level - v[i]) * (x[k] - x[i]) / (v[k] - v[i]))

    return [
        (
            float(x[i]) if i == 0 else crossing(i, i - 1),
            float(x[j]) if j == x.size - 1 else crossing(j, j + 1),
        )
        for i, j in zip(starts, stops, strict=True)
    ]


def _range_text(values: pd.Series) -> str:
    v = pd.to_numeric(values, errors="coerce").to_numpy(dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "n/a"
    lo, hi = float(v.min()), float(v.max())
    return f"{lo:.3g}" if np.isclose(lo, hi, rtol=5e-3) else f"{lo:.3g}–{hi:.3g}"


def _validity_legend(fig: Figure, table: pd.DataFrame, *, shaded: bool) -> None:
    """A figure legend below the panels: what each shading (``shaded``) or contour means,
    with the range of each measure over ``table`` (the PMA states on the figure)."""
    handles: list[object] = []
    for lim in LIMITS:
        v = pd.to_numeric(table[lim.column], errors="coerce")
        side = (
            " (outside everywhere)"
            if v.min() > lim.level
            else " (inside everywhere)"
            if v.max() <= lim.level
            else ""
        )
        text = f"{lim.meaning}; here {lim.symbol} = {_range_text(v)}{side}"
        if shaded:
            handles.append(Patch(label=text, **lim.shading))  # type: ignore[arg-type]
        else:
            handles.append(
                Line2D(
                    [],
                    [],
                    color=str(lim.line["colors"]),
                    linestyle=str(lim.line["linestyles"]),
                    linewidth=float(lim.line["linewidths"]),  # type: ignore[arg-type]
                    label=f"{lim.symbol} = {lim.level:g} ({text})",
                )
            )
    what = "shaded: the PMA state there is outside" if shaded else "contours: edges of"
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=1,
        fontsize=8,
        frameon=False,
        title=f"Validity ({what} the elastic, small-contact, low-Biot model)",
        title_fontsize=8,
    )


def _shade_invalid(ax: plt.Axes, rows: pd.DataFrame, x: str, scale: float) -> None:
    """Shade the ranges of ``x`` where any ``LIMITS`` column of ``rows`` exceeds its level.

    ``rows`` hold one PMA state per x (the largest value is taken where x repeats).
    """
    if rows.empty:
        return
    by_x = rows.groupby(x, sort=True)[[lim.column for lim in LIMITS]].max()
    for lim in LIMITS:
        for x0, x1 in exceedance_spans(by_x.index.to_numpy(), by_x[lim.column], lim.level):
            ax.axvspan(
                x0 * scale, x1 * scale, zorder=0, gid=f"validity:{lim.column}", **lim.shading
            )


def _validity_contours(ax: plt.Axes, table: pd.DataFrame, limits: Sequence[Limit] = LIMITS) -> None:
    """Contours of each of ``limits`` on a (strain, delta_T_K) table at its level (ε in %)."""
    for lim in limits:
        grid_ = table.pivot(index="delta_T_K", columns="strain", values=lim.column)
        z = grid_.to_numpy(dtype=float)
        if not np.nanmin(z) < lim.level < np.nanmax(z):
            continue  # the limit does not cross the grid (the legend gives the range)
        lines = ax.contour(
            grid_.columns.to_numpy(dtype=float) * 100.0,
            grid_.index.to_numpy(dtype=float),
            z,
            levels=[lim.level],
            zorder=2,
            **lim.line,
        )
        lines.set_gid(f"validity:{lim.column}")


def _near(values: pd.Series, target: float) -> pd.Series:
    return pd.Series(
        np.isclose(values.to_numpy(dtype=float), target, rtol=1e-9, atol=1e-12), index=values.index
    )


def _engine_style(engine: str) -> dict[str, object]:
    """Label, marker and colour of ``engine`` with its overlay size and fill."""
    style = ENGINE_STYLE.get(engine, {"label": f"DEM ({engine})", "marker": "^"})
    return {**style, **ENGINE_MARKERS.get(engine, _OTHER_MARKERS)}


def _dem_points(ax: plt.Axes, dem: pd.DataFrame, x: str, y: str, scale: float = 1.0) -> None:
    for engine, rows in dem.groupby("engine", sort=True):
        rows = rows.sort_values(x)
        ax.plot(
            rows[x] * (100.0 if x == "strain" else 1.0),
            rows[y] * scale,
            linestyle="none",
            **_engine_style(str(engine)),
        )


def _model_lines(ax: plt.Axes, rows: pd.DataFrame, x: str, y: str, scale: float) -> None:
    for model, style in MODEL_STYLE.items():
        r = rows[rows["model"] == model].sort_values(x)
        ax.plot(r[x] * (100.0 if x == "strain" else 1.0), r[y] * scale, linewidth=1.8, **style)


def _engines_not_drawn(dem: pd.DataFrame, conductance: str | None) -> str:
    """A note naming the engines left out because their conductance law is not ``conductance``."""
    if conductance is None or dem.empty:
        return ""
    other = dem[dem["conductance"] != conductance][["engine", "conductance"]].drop_duplicates()
    names = [
        f"{ENGINE_STYLE.get(str(r.engine), {'label': r.engine})['label']} (law {r.conductance})"
        for r in other.itertuples()
    ]
    if not names:
        return ""
    return (
        f"\nnot drawn: {', '.join(names)}, whose conductance law is not the PMA's"
        f"\n({conductance}): another heat flow, checked in the DEM validation figure"
    )


def _sweep_figure(
    curves: pd.DataFrame,
    dem: pd.DataFrame,
    quantity: str,
    sweep: str,
    values: Sequence[float],
    title: str,
    conductance: str | None = None,
) -> Figure:
    column, ylabel, scale = QUANTITY[quantity]
    note = _engines_not_drawn(dem, conductance)
    if conductance is not None and not dem.empty:
        dem = dem[dem["conductance"] == conductance]
    fixed = "delta_T_K" if sweep == "strain" else "strain"
    x = "strain" if sweep == "strain" else "delta_T_K"
    x_scale = 100.0 if x == "strain" else 1.0
    fig, axes = plt.subplots(
        1, len(values), figsize=(5.2 * len(values), 5.6), squeeze=False, layout="constrained"
    )
    shown = []
    for i, (ax, value) in enumerate(zip(axes[0], values, strict=True)):
        rows = curves[(curves["sweep"] == sweep) & _near(curves[fixed], value)]
        shown.append(rows)
        _shade_invalid(ax, rows[rows["model"] == "pma"], x, x_scale)
        _model_lines(ax, rows, x, column, scale)
        if not dem.empty:
            _dem_points(ax, dem[_near(dem[fixed], value)], x, column, scale)
        what = f"ΔT = {value:g} K" if fixed == "delta_T_K" else f"ε = {value:g}"
        ax.set_title(f"({PANEL[i]}) {what}")
        ax.set_xlabel("compaction strain ε [%]" if x == "strain" else "thermal load T₂ − T₁ [K]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.set_xlim(left=0.0)
        ax.set_ylim(bottom=0.0)
    _legend(fig, axes[0][0])
    _validity_legend(fig, pd.concat(shown), shaded=True)
    fig.suptitle(title + note, fontsize=11 if note else None)
    return fig


def fig_force_vs_strain(
    curves: pd.DataFrame, dem: pd.DataFrame, thermal_loads: Sequence[float]
) -> Figure:
    """Fig 4: compaction force vs ε at each ΔT of ``thermal_loads``."""
    return _sweep_figure(
        curves, dem, "force", "strain", thermal_loads, "Fig 4 — compaction force vs strain"
    )


def fig_force_vs_thermal_load(
    curves: pd.DataFrame, dem: pd.DataFrame, strains: Sequence[float]
) -> Figure:
    """Fig 5: compaction force vs ΔT at each ε of ``strains``."""
    return _sweep_figure(
        curves, dem, "force", "thermal_load", strains, "Fig 5 — compaction force vs thermal load"
    )


def fig_heat_vs_thermal_load(
    curves: pd.DataFrame,
    dem: pd.DataFrame,
    strains: Sequence[float],
    conductance: str | None = None,
) -> Figure:
    """Fig 6: heat flux vs ΔT at each ε of ``strains``.

    DEM cases are drawn if their engine's conductance law is ``conductance`` (the PMA's
    law in the curves), all of them if it is None.
    """
    return _sweep_figure(
        curves,
        dem,
        "heat_flux",
        "thermal_load",
        strains,
        "Fig 6 — heat flux vs thermal load",
        conductance,
    )


def fig_heat_vs_strain(
    curves: pd.DataFrame,
    dem: pd.DataFrame,
    thermal_loads: Sequence[float],
    conductance: str | None = None,
) -> Figure:
    """Fig 7: heat flux vs ε at each ΔT of ``thermal_loads``.

    DEM cases are drawn if their engine's conductance law is ``conductance`` (the PMA's
    law in the curves), all of them if it is None.
    """
    return _sweep_figure(
        curves,
        dem,
        "heat_flux",
        "strain",
        thermal_loads,
        "Fig 7 — heat flux vs strain",
        conductance,
    )


def ratio_norm(values: ArrayLike) -> tuple[Normalize, str]:
    """Colour scale and map spanning exactly the finite ``values``.

    Diverging (blue < 1 < red, white at 1) when 1 lies inside the values; otherwise a
    one-sided map (reds above 1, blues below), so no colour suggests the other side of 1.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    lo, hi = float(v.min()), float(v.max())
    if lo < 1.0 < hi:
        return TwoSlopeNorm(vcenter=1.0, vmin=lo, vmax=hi), "RdBu_r"
    norm = Normalize(vmin=lo, vmax=hi if hi > lo else lo + 1e-3)
    return norm, "Reds" if lo >= 1.0 else "Blues_r"


def colorbar_ticks(norm: Normalize) -> FloatArray:
    """Ticks for a ratio colour bar: for a diverging scale (``TwoSlopeNorm``), ticks on both
    sides of 1, each side spaced by its own range (a linear locator leaves the short side
    bare when one side spans far less than the other); otherwise five even ticks. Rounded
    to four decimals and kept inside [vmin, vmax] (a tick outside a ``TwoSlopeNorm`` blanks
    the bar)."""
    lo, hi = float(norm.vmin), float(norm.vmax)
    if isinstance(norm, TwoSlopeNorm):
        ticks = np.concatenate((np.linspace(lo, 1.0, 3), np.linspace(1.0, hi, 5)))
    else:
        ticks = np.linspace(lo, hi, 5)
    return np.unique(np.clip(np.round(ticks, 4), lo, hi))


def _label_row(dts: FloatArray, dem_loads: FloatArray) -> float:
    """ΔT of the row where the map's contour labels go: the one of 0.2–0.9 ΔT_max that is
    farthest from the DEM rows (their markers and labels)."""
    span = float(dts.max() - dts.min()) or 1.0
    candidates = dts.min() + span * np.linspace(0.2, 0.9, 15)
    if dem_loads.size == 0:
        return float(candidates[-4])
    # a DEM label sits just above its row: keep away from the row and its label
    rows = np.concatenate((dem_loads, dem_loads + 0.06 * span))
    gap = np.min(np.abs(candidates[:, None] - rows[None, :]), axis=1)
    return float(candidates[int(np.argmax(gap))])


def _contour_labels(
    ax: plt.Axes,
    lines: object,
    y_row: float,
    spans: tuple[float, float],
    min_gap: float = 0.1,
) -> None:
    """Label the contours where they cross ΔT = ``y_row``, skipping a level that does not
    come within 15 % of the ΔT range (``spans`` = x and y ranges) of that row or whose
    crossing is closer than ``min_gap`` of the x range to an already labelled one (the
    colour bar reads every level)."""
    x_span, y_span = spans
    positions: list[tuple[float, float]] = []
    levels = []
    for level, segments in zip(lines.levels, lines.allsegs, strict=True):  # type: ignore[attr-defined]
        pieces = [seg for seg in segments if len(seg)]
        if not pieces:
            continue
        points = np.concatenate(pieces)
        k = int(np.argmin(np.abs(points[:, 1] - y_row)))
        x = float(points[k, 0])
        off_row = abs(points[k, 1] - y_row) > 0.15 * y_span
        if off_row or any(abs(x - p[0]) < min_gap * x_span for p in positions):
            continue
        positions.append((x, float(points[k, 1])))
        levels.append(level)
    if positions:
        ax.clabel(lines, levels=levels, manual=positions, fontsize=7, fmt="%.2f", inline=True)


def fig_ratio_map(
    ratio: pd.DataFrame,
    validation: pd.DataFrame,
    quantity: str,
    conductance: str | None = None,
) -> Figure:
    """Figs 2 and 3: CMA/PMA ratio of the force (``force``) or heat (``heat``) over ε × ΔT.

    The colour scale spans the map's and the DEM cases' ratios (white at 1). DEM cases are
    drawn at their loads, filled with the colour of CMA/DEM on the same scale and labelled
    with that ratio (the first engine's, drawn largest) where the label has room. For the
    heat, only engines whose conductance law is the map's PMA law ``conductance`` are
    drawn: another law is another heat flow, not a check of this map (the title names the
    engines left out). The validity contours p0/p_y = 1, a/R = 0.1, Bi = 0.1 are drawn
    where they cross the grid and explained in a legend with each measure's range.
    """
    column = f"{quantity}_ratio_cma"
    table = ratio.pivot(index="delta_T_K", columns="strain", values=column)
    eps = table.columns.to_numpy(dtype=float) * 100.0
    dts = table.index.to_numpy(dtype=float)
    z = table.to_numpy(dtype=float)
    measured = pd.to_numeric(validation[f"{quantity}_ratio_cma_dem"], errors="coerce")
    dem = validation[np.isfinite(measured.to_numpy(dtype=float))]
    note = _engines_not_drawn(dem, conductance) if quantity == "heat" else ""
    if quantity == "heat" and conductance is not None:
        dem = dem[dem["conductance"] == conductance]
    norm, cmap = ratio_norm(
        np.concatenate((z.ravel(), dem[f"{quantity}_ratio_cma_dem"].to_numpy(dtype=float)))
    )
    fig, ax = plt.subplots(figsize=(7.4, 7.4), layout="constrained")
    mesh = ax.pcolormesh(eps, dts, z, cmap=cmap, norm=norm, shading="auto")
    finite = z[np.isfinite(z)]
    levels = np.unique(np.round(np.linspace(finite.min(), finite.max(), 9), 2))
    x_span = float(eps.max() - eps.min()) or 1.0
    if levels.size > 1:
        lines = ax.contour(eps, dts, z, levels=levels, colors="k", linewidths=0.6)
        y_span = float(dts.max() - dts.min()) or 1.0
        row = _label_row(dts, dem["delta_T_K"].to_numpy(float))
        _contour_labels(ax, lines, row, (x_span, y_span))
    _validity_contours(ax, ratio)
    name = "force" if quantity == "force" else "heat flow"
    bar = fig.colorbar(mesh, ax=ax, label=f"{name} ratio CMA / PMA")
    bar.set_ticks(colorbar_ticks(norm))
    if not dem.empty:
        for k, (engine, rows) in enumerate(dem.groupby("engine", sort=True)):
            style = ENGINE_STYLE.get(str(engine), {"label": f"DEM ({engine})", "marker": "^"})
            ax.scatter(
                rows["strain"] * 100.0,
                rows["delta_T_K"],
                c=rows[f"{quantity}_ratio_cma_dem"],
                cmap=cmap,
                norm=norm,
                marker=style["marker"],
                edgecolors="k",
                s=110 if k == 0 else 45,
                label=f"CMA / {style['label']}",
                zorder=3,
            )
        # label each load once, skipping loads too close to an already labelled one
        # (their marker colour still shows the ratio on the colour scale)
        placed: list[tuple[float, float]] = []
        for r in dem.drop_duplicates(["strain", "delta_T_K"]).itertuples():
            at = (r.strain * 100.0 / x_span, r.delta_T_K / y_span)
            if any(abs(at[0] - p[0]) < 0.09 and abs(at[1] - p[1]) < 0.06 for p in placed):
                continue
            placed.append(at)
            ax.annotate(
                f"{getattr(r, f'{quantity}_ratio_cma_dem'):.2f}",
                (r.strain * 100.0, r.delta_T_K),
                textcoords="offset points",
                xytext=(6, 6),
                fontsize=7,
                bbox={"boxstyle": "round,pad=0.1", "facecolor": "white", "alpha": 0.7, "lw": 0},
                zorder=4,
            )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8)
    _validity_legend(fig, ratio, shaded=False)
    # room for the DEM markers and labels at the edges of the grid
    for setter, values in ((ax.set_xlim, eps), (ax.set_ylim, dts)):
        span = float(values.max() - values.min())
        setter(values.min() - 0.04 * span, values.max() + 0.08 * span)
    ax.set_xlabel("compaction strain ε [%]")
    ax.set_ylabel("thermal load T₂ − T₁ [K]")
    fig_no = 2 if quantity == "force" else 3
    ax.set_title(f"Fig {fig_no} — {name}: CMA / PMA" + note, fontsize=11 if note else None)
    return fig


def _validity_note(ax: plt.Axes, row: pd.Series) -> str:
    """One line of the PMA state's p0/p_y, a/R and Bi, each marked ✗ beyond its limit (✓
    within); the panel is shaded as a sweep is wherever a limit is exceeded."""
    marks = []
    for lim in LIMITS:
        value = float(row[lim.column])
        marks.append(f"{'✗' if value > lim.level else '✓'} {lim.symbol} = {value:.3g}")
        if value > lim.level:
            ax.add_patch(
                Rectangle(
                    (0.0, 0.0),
                    1.0,
                    1.0,
                    transform=ax.transAxes,
                    zorder=0,
                    gid=f"validity:{lim.column}",
                    **lim.shading,
                )
            )
    return "   ".join(marks)


def fig_displacement(
    profiles: pd.DataFrame, dem_particles: pd.DataFrame, loads: Sequence[tuple[float, float]]
) -> Figure:
    """Fig 8: displacement u vs initial position X of every particle/node, with the PMA
    state's validity (p0/p_y, a/R, Bi) in each panel."""
    fig, axes = plt.subplots(
        1, len(loads), figsize=(5.2 * len(loads), 5.6), squeeze=False, layout="constrained"
    )
    shown = []
    for i, (ax, (eps, dt)) in enumerate(zip(axes[0], loads, strict=True)):
        sel = _near(profiles["strain"], eps) & _near(profiles["delta_T_K"], dt)
        shown.append(profiles[sel])
        for model, style in MODEL_STYLE.items():
            r = profiles[sel & (profiles["model"] == model)].sort_values("particle")
            ax.plot(
                r["initial_position_m"] * 1e3,
                r["displacement_m"] * 1e6,
                marker=".",
                linewidth=1.5,
                **style,
            )
        note = _validity_note(ax, profiles[sel].iloc[0]) if profiles[sel].size else ""
        if not dem_particles.empty:
            d = dem_particles[
                _near(dem_particles["strain"], eps) & _near(dem_particles["delta_T_K"], dt)
            ]
            for engine, rows in d.groupby("engine", sort=True):
                ax.plot(
                    rows["initial_position_m"] * 1e3,
                    rows["displacement_m"] * 1e6,
                    linestyle="none",
                    **_engine_style(str(engine)),
                )
        ax.set_title(f"({PANEL[i]}) ΔT = {dt:g} K, ε = {eps:g}\n{note}", fontsize=10)
        ax.set_xlabel("initial position X [mm]")
        ax.set_ylabel("displacement u [µm] (compression < 0)")
        ax.grid(alpha=0.3)
    _legend(fig, axes[0][0])
    _validity_legend(fig, pd.concat(shown), shaded=True)
    fig.suptitle("Fig 8 — displacement profile")
    return fig


def fig_alpha_tilde(alpha: pd.DataFrame) -> Figure:
    """α̃(σ, T)/α along the Improved-CMA states, Eq 22 (wide, light) and Eq 23 (dashed).

    (a) against the stress σ, (b) against the strain ε that produced it, shaded where the
    PMA state at any plotted ΔT leaves the model's range, (c) the first-order error
    Eq 23/Eq 22 − 1 in parts per million. Both forms are drawn and in the legend: Eq 23's
    dashes run inside Eq 22's wider band because the two differ by ppm (panel c).
    """
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(15, 5.8), layout="constrained")
    loads = sorted(alpha["delta_T_K"].unique())
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(loads)))
    worst = 0.0
    for dt, color in zip(loads, colors, strict=True):
        rows = alpha[_near(alpha["delta_T_K"], dt)]
        e22 = rows[rows["form"] == "eq22"].sort_values("strain")
        e23 = rows[rows["form"] == "eq23"].sort_values("strain")
        t_mean = float(e22["temperature_K"].iloc[0])
        label = f"ΔT = {dt:g} K (T = {t_mean:g} K)"
        error = (e23["alpha_ratio"].to_numpy() / e22["alpha_ratio"].to_numpy() - 1.0) * 1e6
        worst = max(worst, float(np.max(np.abs(error))))
        for axis, x in ((ax, e22["stress_Pa"] / 1e6), (bx, e22["strain"] * 100.0)):
            axis.plot(x, e22["alpha_ratio"], color=color, linewidth=4.0, alpha=0.4, label=label)
            axis.plot(x, e23["alpha_ratio"].to_numpy(), color=color, linestyle="--", linewidth=1.2)
        cx.plot(e22["stress_Pa"] / 1e6, error, color=color, label=label)
    _shade_invalid(bx, alpha[alpha["form"] == "eq22"], "strain", 100.0)
    ax.set_xscale("log")
    ax.set_xlabel("stress σ [MPa]")
    ax.set_title("(a) α̃/α vs stress")
    bx.set_xlabel("compaction strain ε [%]")
    bx.set_title("(b) α̃/α vs strain (shaded: outside the model at some ΔT)", fontsize=10)
    cx.set_xscale("log")
    cx.set_xlabel("stress σ [MPa]")
    cx.set_ylabel("Eq 23 / Eq 22 − 1 [ppm]")
    cx.set_title("(c) first-order error of Eq 23")
    for axis in (ax, bx):
        axis.set_ylabel("α̃ / α")
    for axis in (ax, bx, cx):
        axis.grid(alpha=0.3, which="both")
    forms = [
        Line2D([], [], color="0.4", linewidth=4.0, alpha=0.4, label="Eq 22 (wide band)"),
        Line2D(
            [],
            [],
            color="0.2",
            linestyle="--",
            linewidth=1.2,
            label=f"Eq 23 (dashed; within {worst:.2g} ppm of Eq 22, see c)",
        ),
    ]
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=[*handles, *forms], fontsize=8)
    _validity_legend(fig, alpha[alpha["form"] == "eq22"], shaded=True)
    fig.suptitle("Effective thermal expansion coefficient α̃(σ, T)")
    return fig


def fig_validity_map(ratio: pd.DataFrame) -> Figure:
    """Where the model holds over the Fig 2/3 grid (ε, ΔT): the PMA state's (a) largest
    p0/p_y (log colour), (b) largest a/R, (c) Eq 10 Biot number, each with its limit's
    contour where it crosses the grid and the region beyond the limit hatched."""
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.6), layout="constrained")
    for i, (ax, lim) in enumerate(zip(axes, LIMITS, strict=True)):
        grid_ = ratio.pivot(index="delta_T_K", columns="strain", values=lim.column)
        eps = grid_.columns.to_numpy(dtype=float) * 100.0
        dts = grid_.index.to_numpy(dtype=float)
        z = grid_.to_numpy(dtype=float)
        log = lim.column == "max_pressure_to_yield_ratio"
        norm = LogNorm(vmin=np.nanmin(z), vmax=np.nanmax(z)) if log else None
        mesh = ax.pcolormesh(eps, dts, z, cmap="viridis", norm=norm, shading="auto")
        fig.colorbar(mesh, ax=ax, label=lim.symbol)
        beyond = ax.contourf(
            eps, dts, z, levels=[lim.level, np.inf], colors="none", hatches=["//"], zorder=1
        )
        beyond.set_edgecolor("w")
        beyond.set_linewidth(0.0)
        share = float(np.mean(z <= lim.level))
        ax.set_title(
            f"({PANEL[i]}) {lim.symbol}: limit {lim.level:g}, inside on {100 * share:.0f}% of the grid",
            fontsize=10,
        )
        ax.set_xlabel("compaction strain ε [%]")
        ax.set_ylabel("thermal load T₂ − T₁ [K]")
        _validity_contours(ax, ratio, (lim,))
    _validity_legend(fig, ratio, shaded=False)
    fig.suptitle("Where the elastic, small-contact, low-Biot PMA holds (hatched: beyond the limit)")
    return fig


ERRORS: dict[str, str] = {
    "err_force": "force F",
    "err_heat": "heat flow Q",
    "err_temperature": "temperatures T (scaled by ΔT)",
    "err_position": "displacements u (scaled by max |u|)",
}
#: Errors below this are drawn on it (as ▽): exact agreement has no place on a log axis.
ERROR_FLOOR = 1e-12


def _error_points(ax: plt.Axes, x: FloatArray, y: FloatArray, style: dict[str, object]) -> None:
    """Relative errors ``y`` at ``x`` in ``style``; those below ``ERROR_FLOOR`` drawn on it
    as ▽, NaN (not judged) left out."""
    above = np.isfinite(y) & (y >= ERROR_FLOOR)
    below = np.isfinite(y) & (y < ERROR_FLOOR)
    ax.plot(x[above], y[above], linestyle="none", **{"markersize": 7, **style})
    if below.any():
        ax.plot(
            x[below],
            np.full(int(below.sum()), ERROR_FLOOR),
            linestyle="none",
            marker="v",
            markersize=float(style.get("markersize", 7)),  # type: ignore[arg-type]
            color=style.get("color"),
            markerfacecolor="none",
            label=f"{style['label']}: < {ERROR_FLOOR:g}",
        )


def fig_dem_validation(validation: pd.DataFrame) -> Figure:
    """Relative error of F, Q, T and x for every case and engine (log scale) against the
    PMA (filled markers) and the contact-network solver (hollow, where it has a model)."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), sharex=True)
    if validation.empty:
        for ax in axes.flat:
            ax.text(0.5, 0.5, "no DEM cases configured", ha="center", va="center")
            ax.set_axis_off()
        return fig
    cases = (
        validation[["strain", "delta_T_K"]]
        .drop_duplicates()
        .sort_values(["strain", "delta_T_K"])
        .reset_index(drop=True)
    )
    labels = [f"ε={r.strain:g}, ΔT={r.delta_T_K:g}" for r in cases.itertuples()]
    index = {(r.strain, r.delta_T_K): i for i, r in enumerate(cases.itertuples())}
    engines = sorted(validation["engine"].unique())
    shift = 0.3 / max(len(engines), 1)
    tol = float(validation["tolerance"].max())
    for ax, (column, title) in zip(axes.flat, ERRORS.items(), strict=True):
        for j, engine in enumerate(engines):
            rows = validation[validation["engine"] == engine]
            x = np.array([index[(r.strain, r.delta_T_K)] for r in rows.itertuples()], dtype=float)
            x += (j - 0.5 * (len(engines) - 1)) * shift
            style = ENGINE_STYLE.get(str(engine), {"label": str(engine), "marker": "^"})
            _error_points(ax, x, rows[column].to_numpy(dtype=float), style)
            network = rows.get(f"{column}_network")
            if network is not None:
                hollow = {
                    **style,
                    "label": f"{style['label']} vs network",
                    "markerfacecolor": "none",
                    "markersize": 11,
                }
                _error_points(ax, x, network.to_numpy(dtype=float), hollow)
        ax.axhline(tol, color="k", linestyle=":", linewidth=1, label=f"DEM tolerance {tol:g}")
        ax.set_yscale("log")
        ax.set_ylim(ERROR_FLOOR / 3.0, max(10.0 * tol, 1e-3))
        ax.set_title(f"relative error of {title}")
        ax.grid(alpha=0.3, axis="y", which="major")
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, fontsize=7, rotation=90)
    entries: dict[str, object] = {}
    for ax in fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    # Below the panels: inside one, the legend hides points (the errors fill every panel).
    fig.legend(list(entries.values()), list(entries), loc="lower center", ncol=4, fontsize=9)
    fig.suptitle(
        "DEM vs the exact models: each engine against the PMA (filled) and the network "
        "solver (hollow),\nunder its own conductance law and wall model"
    )
    rows = -(-len(entries) // 4)
    fig.tight_layout(rect=(0.0, 0.01 + 0.03 * rows, 1.0, 1.0))
    return fig


def fig_readings_sensitivity(sensitivity: pd.DataFrame) -> Figure:
    """Change of F and Q (in %) of each model under each alternative reading, per load."""
    loads = sensitivity[["strain", "delta_T_K"]].drop_duplicates().to_numpy()
    readings = list(dict.fromkeys(sensitivity["reading"]))
    columns = [(m, q) for m in MODEL_STYLE for q in ("force", "heat")]
    short = {"pma": "PMA", "cma": "CMA", "icma": "ICMA"}
    ncols = 2 if len(loads) > 1 else 1
    nrows = int(np.ceil(len(loads) / ncols))
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(4.0 + 4.6 * ncols, 0.36 * len(readings) * nrows + 1.6),
        squeeze=False,
        sharey=True,
        layout="constrained",
    )
    norm = TwoSlopeNorm(vcenter=0.0, vmin=-50.0, vmax=50.0)
    mesh = None
    for k, (ax, (eps, dt)) in enumerate(zip(axes.flat, loads, strict=False)):
        rows = sensitivity[_near(sensitivity["strain"], eps) & _near(sensitivity["delta_T_K"], dt)]
        z = np.full((len(readings), len(columns)), np.nan)
        for r in rows.itertuples():
            for j, (m, q) in enumerate(columns):
                if r.model == m:
                    z[readings.index(r.reading), j] = 100.0 * getattr(r, f"{q}_change")
        mesh = ax.imshow(np.clip(z, -50, 50), cmap="RdBu_r", norm=norm, aspect="auto")
        for (i, j), v in np.ndenumerate(z):
            text = "n/a" if not np.isfinite(v) else ("0" if abs(v) < 0.05 else f"{v:+.1f}")
            dark = np.isfinite(v) and abs(v) > 30.0
            ax.text(j, i, text, ha="center", va="center", fontsize=7, color="w" if dark else "k")
        ax.set_xticks(range(len(columns)))
        ax.set_xticklabels(
            [f"{short[m]} {'F' if q == 'force' else 'Q'}" for m, q in columns], fontsize=8
        )
        ax.set_yticks(range(len(readings)))
        if k % ncols == 0:
            ax.set_yticklabels(readings, fontsize=8)
        ax.set_title(f"ε = {eps:g}, ΔT = {dt:g} K", fontsize=10)
    for ax in list(axes.flat)[len(loads) :]:
        ax.set_axis_off()
    if mesh is not None:
        fig.colorbar(mesh, ax=axes, label="change vs chosen readings [%] (colour clipped at ±50%)")
    fig.suptitle("How much each alternative reading of the paper moves F and Q")
    return fig


#: Panels of ``fig_random_beds`` after (a) and (b): column, axis label, scale, log y, and
#: the affine EMT column drawn beside it (None: no EMT curve).
_RANDOM_PANELS = (
    ("conductivity_W_per_mK", "k_eff [W/(m K)]", 1.0, True, "conductivity_emt_W_per_mK"),
    ("stiffness_Pa", "(∂σ/∂ε)_T [GPa]", 1e-9, True, "stiffness_emt_Pa"),
    ("coordination", "Z (rattlers excluded)", 1.0, False, None),
    ("thermal_stress_coefficient_Pa_per_K", "(∂σ/∂T)_L [kPa/K]", 1e-3, True, None),
)


#: Markers of the DEM engines' rows in ``fig_random_beds``, in the engines' name order.
_DEM_MARKERS = ("x", "+", "1")


def _packings(rows: pd.DataFrame) -> str:
    """``n = 30, seed 1`` or ``n = 30, 2 seeds``: which packings ``rows`` are of."""
    sizes = ", ".join(str(n) for n in sorted(rows["n"].unique()))
    seeds = sorted(int(v) for v in rows["seed"].dropna().unique())
    which = f"seed {seeds[0]}" if len(seeds) == 1 else f"{len(seeds)} seeds"
    laws = sorted(set(rows["conductance_law"]) - {NETWORK_CONDUCTANCE})
    return f"n = {sizes}, {which}" + "".join(f", {law} k law" for law in laws)


def _same_packings(network: pd.DataFrame, dem: pd.DataFrame) -> pd.DataFrame:
    """The network rows of the packings and states ``dem`` has rows for, on the same heating
    path (``heating_step_K``: with random.dem.heating_step the DEM rows may have their own)."""
    keys = ["n", "seed", "stress_Pa", "temperature_K", "heating_step_K"]
    return network.merge(dem[keys].drop_duplicates(), on=keys)


#: The friction table's columns drawn in ``fig_random_beds``: panel index, column, scale
#: (the tangent β over α in (b), the stiffness in (d), the thermal stress in (f)).
_FRICTION_PANELS = (
    (1, "tangent_beta_per_K", None),
    (3, "stiffness_Pa", 1e-9),
    (5, "thermal_stress_coefficient_Pa_per_K", 1e-3),
)


def _draw_friction(ax: np.ndarray, friction: pd.DataFrame) -> None:
    """The friction study's rows on panels (b), (d), (f): filled stars with friction, hollow
    without (the same fixed-gap runs; in (b) their tangent β, not the secant one); for the
    frictional rows also the sticking limit's pushed-wall β and stiffness in (b), (d)
    (orange triangles, exact while no contact slides)."""
    for (mu, engine), part in friction.groupby(["friction", "method"]):
        for k, column, scale in _FRICTION_PANELS:
            y = part[column] / part["expansion_per_K"] if scale is None else part[column] * scale
            ax[k].plot(
                part["stress_Pa"] / 1e6,
                y,
                "*",
                color="darkorange",
                markerfacecolor="darkorange" if mu > 0 else "none",
                markersize=13,
                linestyle="none",
                label=f"{engine} μ = {mu:g} ({_packings(part)}"
                + (", tangent β, DEM only)" if scale is None else ", DEM only)"),
            )
    rough = friction[friction["friction"] > 0.0]
    if rough.empty:
        return
    beta, stiffness = OEDOMETRIC[1], OEDOMETRIC[0]
    for k, y in (
        (1, rough[beta] / rough["expansion_per_K"]),
        (3, rough[stiffness] * 1e-9),
    ):
        ax[k].plot(
            rough["stress_Pa"] / 1e6,
            y,
            "^",
            color="darkorange",
            markersize=8,
            linestyle="none",
            label=f"sticking limit, pushed wall ({_packings(rough)}, exact tangent)",
        )


def fig_random_beds(
    properties: pd.DataFrame, friction: pd.DataFrame | None = None, contact_mean: str = "force"
) -> Figure:
    """Random consolidated beds against the simple-cubic chain, over the wall stress σ.

    (a) α̃/α: Eq 22 (line), the chain by the same construction (squares), the random beds
    by the construction with their own φ_s, Z (seed mean ± standard deviation, circles);
    (b) β/α, the measured secant expansion at constant σ, with Eq 22's α̃/α (the
    simple-cubic prediction) as the line; (c) k_eff, (d) oedometric stiffness, (e) Z,
    (f) the thermal stress coefficient at a fixed gap, chain and random beds; (c), (d) with
    the affine EMT prediction at the beds' φ, Z and mean stress (dashed). The DEM engines'
    rows (``method`` an engine) are drawn per packing beside the means (crosses and pluses,
    ``_DEM_MARKERS``) with the network row of the same packing and state (hollow diamonds).
    Rows with an ``error`` (states the network solver could not reach)
    are left out and counted in the title, as are the states beyond the elastic limit
    (``elastic`` false). ``friction`` (the friction study's table, ``report.friction``)
    adds its rows with and without friction to (b), (d), (f) (``_draw_friction``);
    ``contact_mean`` names the ε_c mean of (a)'s α̃ (``random.contact_mean``).
    """
    summary = random_summary(properties)
    dem = converged(dem_rows(properties))
    beside = _same_packings(converged(network_rows(properties)), dem)
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5), layout="constrained")
    ax = axes.ravel()
    loads = sorted((summary["temperature_K"] - properties["t_ref_K"].iloc[0]).unique())
    colors = dict(
        zip(loads, plt.cm.viridis(np.linspace(0.0, 0.8, max(len(loads), 1))), strict=True)
    )
    sizes = sorted(summary["n"].unique())
    offsets = dict(
        zip(sizes, np.linspace(-0.04, 0.04, len(sizes)) if len(sizes) > 1 else [0.0], strict=True)
    )
    for (n, t), rows in summary.groupby(["n", "temperature_K"]):
        rows = rows.sort_values("stress_Pa")
        dt = t - float(properties["t_ref_K"].iloc[0])
        color = colors[dt]
        x = rows["stress_Pa"].to_numpy() / 1e6 * 10 ** offsets[n]
        alpha = rows["expansion_per_K"].to_numpy()
        s = rows["stress_Pa"].to_numpy() / 1e6
        label = f"ΔT = {dt:g} K"
        for axis, col in ((ax[0], "alpha_tilde_per_K"), (ax[1], "beta_per_K")):
            axis.plot(
                s,
                rows["alpha_tilde_eq22_per_K"] / alpha,
                color=color,
                linewidth=3,
                alpha=0.35,
                label=f"Eq 22 (simple cubic), {label}",
            )
            axis.plot(
                s,
                rows[f"{col}_sc"] / alpha,
                "s",
                color=color,
                markerfacecolor="none",
                markersize=9,
                label=f"chain N = {int(properties.loc[properties['packing'] == 'sc', 'n'].iloc[0])}, network, {label}",
            )
            axis.errorbar(
                x,
                rows[f"{col}_mean"] / alpha,
                yerr=rows[f"{col}_std"] / alpha,
                fmt="o-",
                color=color,
                capsize=3,
                label=f"random n = {n} (mean ± std, {seed_count(rows['seeds'])}), {label}",
            )
            for k, (engine, part) in enumerate(dem[dem["temperature_K"] == t].groupby("method")):
                part = part.sort_values("stress_Pa")
                axis.plot(
                    part["stress_Pa"] / 1e6,
                    part[col] / part["expansion_per_K"],
                    _DEM_MARKERS[k % len(_DEM_MARKERS)],
                    color=color,
                    markersize=11,
                    linestyle="none",
                    label=f"{engine} ({_packings(part)})",
                )
            same = beside[beside["temperature_K"] == t]
            if not same.empty:
                axis.plot(
                    same["stress_Pa"] / 1e6,
                    same[col] / same["expansion_per_K"],
                    "D",
                    color=color,
                    markerfacecolor="none",
                    markersize=6,
                    linestyle="none",
                    label="network, the DEM's packing",
                )
    first = summary[summary["temperature_K"] == summary["temperature_K"].min()]
    dem_first = dem[dem["temperature_K"] == summary["temperature_K"].min()]
    for axis, (col, ylabel, scale, logy, emt) in zip(ax[2:], _RANDOM_PANELS, strict=True):
        sc = first.drop_duplicates("stress_Pa").sort_values("stress_Pa")
        axis.plot(
            sc["stress_Pa"] / 1e6,
            sc[f"{col}_sc"] * scale,
            "s-",
            color="black",
            markerfacecolor="none",
            label="simple-cubic chain (network)",
        )
        for n, rows in first.groupby("n"):
            rows = rows.sort_values("stress_Pa")
            axis.errorbar(
                rows["stress_Pa"] / 1e6 * 10 ** offsets[n],
                rows[f"{col}_mean"] * scale,
                yerr=rows[f"{col}_std"] * scale,
                fmt="o-",
                capsize=3,
                label=f"random n = {n} (mean ± std)",
            )
            if emt is not None:
                axis.plot(
                    rows["stress_Pa"] / 1e6,
                    rows[f"{emt}_mean"] * scale,
                    "--",
                    color=axis.lines[-1].get_color(),
                    label=f"affine EMT at the n = {n} beds' φ, Z, p",
                )
        for k, (engine, part) in enumerate(dem_first.groupby("method")):
            axis.plot(
                part["stress_Pa"] / 1e6,
                part[col] * scale,
                _DEM_MARKERS[k % len(_DEM_MARKERS)],
                color="crimson",
                markersize=11,
                linestyle="none",
                label=f"{engine} ({_packings(part)})",
            )
        same = beside[beside["temperature_K"] == summary["temperature_K"].min()]
        if not same.empty:
            axis.plot(
                same["stress_Pa"] / 1e6,
                same[col] * scale,
                "D",
                color="crimson",
                markerfacecolor="none",
                markersize=6,
                linestyle="none",
                label="network, the DEM's packing",
            )
        axis.set_ylabel(ylabel)
        if logy:
            axis.set_yscale("log")
            axis.yaxis.set_major_formatter(ScalarFormatter())
            axis.yaxis.set_minor_formatter(ScalarFormatter())
    if friction is not None:
        _draw_friction(ax, friction)
    for axis in ax[2:]:
        axis.legend(fontsize=8)
    titles = (
        f"(a) α̃/α by the Eqs 17–22 construction (ε_c: {contact_mean} mean)",
        "(b) β/α: measured expansion at constant σ",
        "(c) effective conductivity",
        "(d) oedometric stiffness",
        "(e) coordination",
        "(f) thermal stress coefficient, fixed gap",
    )
    for axis, title in zip(ax, titles, strict=True):
        axis.set_xscale("log")
        axis.set_xlabel("wall stress σ [MPa]")
        axis.set_title(title, fontsize=10)
        axis.grid(alpha=0.3, which="both")
    ax[0].set_ylabel("α̃ / α")
    ax[1].set_ylabel("β / α")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    net = network_rows(properties)
    failed = len(net) - len(converged(net))
    plastic = net[net["elastic"].eq(False)]
    tangent_t = net["tangent_temperature_K"]  # NaN in a row that was not measured
    at_ref = tangent_t.eq(net["t_ref_K"]) | tangent_t.isna()
    boxes = sorted(set(net.loc[net["packing"] == "random", "box_expansion_per_K"].dropna()))
    fig.suptitle(
        "Random consolidated packings vs the simple-cubic chain (network solver; tangents at "
        + ("T_ref" if at_ref.all() else "each state's T")
        + ("; lateral box rigid)" if boxes in ([], [0.0]) else f"; box α_box = {boxes[0]:.3g}/K)")
        + (f"; {failed} state(s) not reached or rearranged, left out" if failed else "")
        + (
            f"\n{len(plastic)} of {len(net)} states beyond the elastic limit of Hertz "
            f"(p0/p_y up to {plastic['max_pressure_to_yield_ratio'].max():.3g}): elastic model only"
            if len(plastic)
            else ""
        )
    )
    return fig


#: Figure name → plotting function (the workflow's figure rules use these names).
FIGURES: dict[str, Callable[..., Figure]] = {
    "fig2_force_ratio": lambda ratio, validation: fig_ratio_map(ratio, validation, "force"),
    "fig3_heat_ratio": lambda ratio, validation, conductance: fig_ratio_map(
        ratio, validation, "heat", conductance
    ),
    "fig4_force_vs_strain": fig_force_vs_strain,
    "fig5_force_vs_thermal_load": fig_force_vs_thermal_load,
    "fig6_heat_vs_thermal_load": fig_heat_vs_thermal_load,
    "fig7_heat_vs_strain": fig_heat_vs_strain,
    "fig8_displacement": fig_displacement,
    "alpha_tilde": fig_alpha_tilde,
    "dem_validation": fig_dem_validation,
    "readings_sensitivity": fig_readings_sensitivity,
    "validity_map": fig_validity_map,
    "random_beds": fig_random_beds,
}
