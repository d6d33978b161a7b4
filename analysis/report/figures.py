"""Figures of the workflow: the paper's Figs 2–8, α̃(σ, T)/α, DEM validation, readings.

Every function takes tidy tables (``analysis.report.tables`` and the DEM tables) and returns a
``matplotlib`` figure; ``save`` writes it as PNG and SVG. DEM results are drawn on the model
curves wherever a DEM case lies on the plotted slice.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import Normalize, TwoSlopeNorm
from matplotlib.figure import Figure

from analysis.dem.engines import REGISTRY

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
QUANTITY: dict[str, tuple[str, str, float]] = {
    # column, axis label, scale to the plotted unit
    "force": ("force_N", "compaction force F [N]", 1.0),
    "heat_flux": ("heat_flux_W_m2", "heat flux q [kW/m²]", 1e-3),
}
PANEL = "abcdefgh"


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


def _near(values: pd.Series, target: float) -> pd.Series:
    return pd.Series(
        np.isclose(values.to_numpy(dtype=float), target, rtol=1e-9, atol=1e-12), index=values.index
    )


def _dem_points(ax: plt.Axes, dem: pd.DataFrame, x: str, y: str, scale: float = 1.0) -> None:
    for engine, rows in dem.groupby("engine", sort=True):
        style = ENGINE_STYLE.get(str(engine), {"label": f"DEM ({engine})", "marker": "^"})
        rows = rows.sort_values(x)
        ax.plot(
            rows[x] * (100.0 if x == "strain" else 1.0),
            rows[y] * scale,
            linestyle="none",
            markerfacecolor="none",
            markersize=8,
            markeredgewidth=1.5,
            **style,
        )


def _model_lines(ax: plt.Axes, rows: pd.DataFrame, x: str, y: str, scale: float) -> None:
    for model, style in MODEL_STYLE.items():
        r = rows[rows["model"] == model].sort_values(x)
        ax.plot(r[x] * (100.0 if x == "strain" else 1.0), r[y] * scale, linewidth=1.8, **style)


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
    if conductance is not None and not dem.empty:
        dem = dem[dem["conductance"] == conductance]
    fixed = "delta_T_K" if sweep == "strain" else "strain"
    x = "strain" if sweep == "strain" else "delta_T_K"
    fig, axes = plt.subplots(1, len(values), figsize=(5.2 * len(values), 4.2), squeeze=False)
    for i, (ax, value) in enumerate(zip(axes[0], values, strict=True)):
        rows = curves[(curves["sweep"] == sweep) & _near(curves[fixed], value)]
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
    fig.suptitle(title)
    fig.tight_layout()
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


def fig_ratio_map(
    ratio: pd.DataFrame,
    validation: pd.DataFrame,
    quantity: str,
    conductance: str | None = None,
) -> Figure:
    """Figs 2 and 3: CMA/PMA ratio of the force (``force``) or heat (``heat``) over ε × ΔT.

    DEM cases are drawn at their loads, filled with the colour of CMA/DEM on the same
    scale and labelled with that ratio (the first engine's, drawn largest) where the label
    has room. For the heat,
    only engines whose conductance law is the map's PMA law ``conductance`` are drawn:
    another law is another heat flow, not a check of this map.
    """
    column = f"{quantity}_ratio_cma"
    table = ratio.pivot(index="delta_T_K", columns="strain", values=column)
    eps = table.columns.to_numpy(dtype=float) * 100.0
    dts = table.index.to_numpy(dtype=float)
    z = table.to_numpy(dtype=float)
    finite = z[np.isfinite(z)]
    lo, hi = float(finite.min()), float(finite.max())
    half = max(abs(lo - 1.0), abs(hi - 1.0), 1e-3)
    norm = Normalize(vmin=1.0 - half, vmax=1.0 + half)
    fig, ax = plt.subplots(figsize=(6.6, 5.0))
    mesh = ax.pcolormesh(eps, dts, z, cmap="RdBu_r", norm=norm, shading="auto")
    levels = np.unique(np.round(np.linspace(lo, hi, 9), 2))
    if levels.size > 1:
        lines = ax.contour(eps, dts, z, levels=levels, colors="k", linewidths=0.6)
        ax.clabel(lines, fontsize=7, fmt="%.2f")
    name = "force" if quantity == "force" else "heat flow"
    fig.colorbar(mesh, ax=ax, label=f"{name} ratio CMA / PMA")
    measured = pd.to_numeric(validation[f"{quantity}_ratio_cma_dem"], errors="coerce")
    dem = validation[np.isfinite(measured.to_numpy(dtype=float))]
    if quantity == "heat" and conductance is not None:
        dem = dem[dem["conductance"] == conductance]
    if not dem.empty:
        for k, (engine, rows) in enumerate(dem.groupby("engine", sort=True)):
            style = ENGINE_STYLE.get(str(engine), {"label": f"DEM ({engine})", "marker": "^"})
            ax.scatter(
                rows["strain"] * 100.0,
                rows["delta_T_K"],
                c=rows[f"{quantity}_ratio_cma_dem"],
                cmap="RdBu_r",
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
        x_span = float(eps.max() - eps.min()) or 1.0
        y_span = float(dts.max() - dts.min()) or 1.0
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
            )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)
    # room for the DEM markers and labels at the edges of the grid
    for setter, values in ((ax.set_xlim, eps), (ax.set_ylim, dts)):
        span = float(values.max() - values.min())
        setter(values.min() - 0.04 * span, values.max() + 0.08 * span)
    ax.set_xlabel("compaction strain ε [%]")
    ax.set_ylabel("thermal load T₂ − T₁ [K]")
    fig_no = 2 if quantity == "force" else 3
    ax.set_title(f"Fig {fig_no} — {name}: CMA / PMA")
    fig.tight_layout()
    return fig


def fig_displacement(
    profiles: pd.DataFrame, dem_particles: pd.DataFrame, loads: Sequence[tuple[float, float]]
) -> Figure:
    """Fig 8: displacement u vs initial position X of every particle/node."""
    fig, axes = plt.subplots(1, len(loads), figsize=(5.2 * len(loads), 4.2), squeeze=False)
    for i, (ax, (eps, dt)) in enumerate(zip(axes[0], loads, strict=True)):
        sel = _near(profiles["strain"], eps) & _near(profiles["delta_T_K"], dt)
        for model, style in MODEL_STYLE.items():
            r = profiles[sel & (profiles["model"] == model)].sort_values("particle")
            ax.plot(
                r["initial_position_m"] * 1e3,
                r["displacement_m"] * 1e6,
                marker=".",
                linewidth=1.5,
                **style,
            )
        if not dem_particles.empty:
            d = dem_particles[
                _near(dem_particles["strain"], eps) & _near(dem_particles["delta_T_K"], dt)
            ]
            for engine, rows in d.groupby("engine", sort=True):
                style = ENGINE_STYLE.get(str(engine), {"label": f"DEM ({engine})", "marker": "^"})
                ax.plot(
                    rows["initial_position_m"] * 1e3,
                    rows["displacement_m"] * 1e6,
                    linestyle="none",
                    markerfacecolor="none",
                    markersize=8,
                    markeredgewidth=1.5,
                    **style,
                )
        ax.set_title(f"({PANEL[i]}) ΔT = {dt:g} K, ε = {eps:g}")
        ax.set_xlabel("initial position X [mm]")
        ax.set_ylabel("displacement u [µm] (compression < 0)")
        ax.grid(alpha=0.3)
    _legend(fig, axes[0][0])
    fig.suptitle("Fig 8 — displacement profile")
    fig.tight_layout()
    return fig


def fig_alpha_tilde(alpha: pd.DataFrame) -> Figure:
    """α̃(σ, T)/α along the Improved-CMA states, Eq 22 (solid) and Eq 23 (dashed).

    (a) against the stress σ, (b) against the strain ε that produced it, (c) the
    first-order error Eq 23/Eq 22 − 1 in parts per million.
    """
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(15, 4.2))
    loads = sorted(alpha["delta_T_K"].unique())
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(loads)))
    for dt, color in zip(loads, colors, strict=True):
        rows = alpha[_near(alpha["delta_T_K"], dt)]
        e22 = rows[rows["form"] == "eq22"].sort_values("strain")
        e23 = rows[rows["form"] == "eq23"].sort_values("strain")
        t_mean = float(e22["temperature_K"].iloc[0])
        label = f"ΔT = {dt:g} K (T = {t_mean:g} K)"
        for axis, x in ((ax, e22["stress_Pa"] / 1e6), (bx, e22["strain"] * 100.0)):
            axis.plot(x, e22["alpha_ratio"], color=color, label=label)
            axis.plot(x, e23["alpha_ratio"].to_numpy(), color=color, linestyle="--")
        cx.plot(
            e22["stress_Pa"] / 1e6,
            (e23["alpha_ratio"].to_numpy() / e22["alpha_ratio"].to_numpy() - 1.0) * 1e6,
            color=color,
            label=label,
        )
    ax.set_xscale("log")
    ax.set_xlabel("stress σ [MPa]")
    ax.set_title("(a) α̃/α vs stress: Eq 22 (solid), Eq 23 (dashed)")
    bx.set_xlabel("compaction strain ε [%]")
    bx.set_title("(b) α̃/α vs strain")
    cx.set_xscale("log")
    cx.set_xlabel("stress σ [MPa]")
    cx.set_ylabel("Eq 23 / Eq 22 − 1 [ppm]")
    cx.set_title("(c) first-order error of Eq 23")
    for axis in (ax, bx):
        axis.set_ylabel("α̃ / α")
    for axis in (ax, bx, cx):
        axis.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.suptitle("Effective thermal expansion coefficient α̃(σ, T)")
    fig.tight_layout()
    return fig


ERRORS: dict[str, str] = {
    "err_force": "force F",
    "err_heat": "heat flow Q",
    "err_temperature": "temperatures T (scaled by ΔT)",
    "err_position": "displacements u (scaled by max |u|)",
}
#: Errors below this are drawn on it (as ▽): exact agreement has no place on a log axis.
ERROR_FLOOR = 1e-12


def fig_dem_validation(validation: pd.DataFrame) -> Figure:
    """Relative DEM-vs-PMA error of F, Q, T and x for every case and engine (log scale)."""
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
            y = rows[column].to_numpy(dtype=float)
            style = ENGINE_STYLE.get(str(engine), {"label": str(engine), "marker": "^"})
            above = np.isfinite(y) & (y >= ERROR_FLOOR)
            below = np.isfinite(y) & (y < ERROR_FLOOR)
            ax.plot(x[above], y[above], linestyle="none", markersize=7, **style)
            if not below.any():
                continue
            ax.plot(
                x[below],
                np.full(int(below.sum()), ERROR_FLOOR),
                linestyle="none",
                marker="v",
                markersize=7,
                color=style.get("color"),
                markerfacecolor="none",
                label=f"{style['label']}: < {ERROR_FLOOR:g}",
            )
        ax.axhline(tol, color="k", linestyle=":", linewidth=1, label=f"DEM tolerance {tol:g}")
        ax.set_yscale("log")
        ax.set_ylim(ERROR_FLOOR / 3.0, max(10.0 * tol, 1e-3))
        ax.set_title(f"relative error of {title}")
        ax.grid(alpha=0.3, axis="y", which="major")
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, fontsize=7, rotation=90)
    _legend(fig, axes[0][0])
    fig.suptitle(
        "DEM vs PMA (each engine against the PMA with its own conductance law and wall model)"
    )
    fig.tight_layout()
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
}
