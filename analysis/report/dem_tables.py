"""Tidy tables of the DEM cases: per case, per particle, and the validation against the PMA.

The records come from ``analysis.dem.reference.case_record`` (one ``record.json`` per
case): the case, the engine's result, the exact reference solved once when the case was
parsed, and the lattice view. Every field a table takes is checked first; a record that
is not a converged, finite result is refused with its file named.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from analysis.dem.case import DEMCase
from analysis.dem.reference import network_unsupported
from analysis.materials import get_material
from analysis.models.solve import Setup
from analysis.readings import Readings


class RecordError(ValueError):
    """A DEM record is not a converged, finite, complete result."""


def _finite(name: str, value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise RecordError(f"{where}: {name} is not a finite number: {value!r}")
    return float(value)


def _finite_list(name: str, values: Any, n: int, where: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float) if isinstance(values, list) else np.array([])
    if arr.shape[:1] != (n,) or not np.all(np.isfinite(arr)):
        raise RecordError(f"{where}: {name} must be {n} finite values")
    return arr


def _all_finite(value: Any, key: str, where: str) -> None:
    """Every number anywhere in ``value`` (nested dicts and lists) is finite."""
    if isinstance(value, Mapping):
        for k, v in value.items():
            _all_finite(v, f"{key}.{k}", where)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _all_finite(v, f"{key}[{i}]", where)
    elif isinstance(value, float) and not math.isfinite(value):
        raise RecordError(f"{where}: {key} is not a finite number: {value!r}")


def check_record(rec: Mapping[str, Any], where: str = "record") -> DEMCase:
    """The record's case if every field is present and finite (else raises).

    Checked: ``converged`` is true; the reference was solved under the law the case ran
    (``law``, with its ``law_model``); every number of the result, the reference and the
    lattice view is finite; the wall totals, steps and numerics of the result, the
    per-particle arrays (radii > 0), the reference and the lattice view the tables take are
    present with their sizes. ``where`` names the record's file in the message.
    """
    try:
        for part in ("result", "reference", "lattice"):
            _all_finite(rec[part], part, where)
        case = DEMCase.from_dict(rec["case"])
        res, ref, lat = rec["result"], rec["reference"], rec["lattice"]
        if res.get("converged") is not True:
            raise RecordError(f"{where}: DEM case {rec.get('case_id')!r} is not converged")
        for key in ("force_N", "heat_W", "force_cold_N", "force_hot_N", "heat_cold_W",
                    "heat_hot_W", "heat_capacity_scale", "timestep_s", "steps"):  # fmt: skip
            _finite(key, res[key], where)
        if not float(res["steps"]).is_integer() or res["steps"] < 0:
            raise RecordError(f"{where}: steps is not a count: {res['steps']!r}")
        n = case.packing.n
        for key in ("temperatures_K", "radii_m", "positions_m", "wall_forces_N", "wall_heats_W"):
            _finite_list(key, res[key], n, where)
        if not np.all(np.asarray(res["radii_m"], dtype=float) > 0.0):
            raise RecordError(f"{where}: a particle radius (radii_m) is not > 0")
        if not isinstance(ref["law_model"], str):
            raise RecordError(f"{where}: reference law_model is not a text: {ref['law_model']!r}")
        if ref["law"] != case.conductance:
            raise RecordError(
                f"{where}: the reference was solved under law {ref['law']!r}, the case ran "
                f"{case.conductance!r}; delete the record and the pipeline re-runs that case"
            )
        _finite("reference force_N", ref["force_N"], where)
        _finite("reference heat_W", ref["heat_W"], where)
        _finite_list("reference temperatures_K", ref["temperatures_K"], n, where)
        _finite_list("reference x_m", ref["x_m"], n, where)
        _check_network(rec["network"], case, n, where)
        if lat is None:
            raise RecordError(f"{where}: not a simple-cubic case (no lattice view)")
        layers = case.lattice_geometry.n  # type: ignore[union-attr]
        for key in ("layer_temperatures_K", "layer_x_m", "layer_radii_m"):
            _finite_list(key, lat[key], layers, where)
        for key in ("force_per_column_N", "heat_per_column_W"):
            _finite(key, lat[key], where)
    except (KeyError, TypeError, AttributeError, ValueError) as exc:
        if isinstance(exc, RecordError):
            raise
        raise RecordError(f"{where}: not a complete DEM record ({exc!r})") from None
    return case


def _check_network(net: Any, case: DEMCase, n: int, where: str) -> None:
    """The record's ``network`` state: present exactly where ``network_beside_pma`` gives
    one, and then complete and finite."""
    expected = case.lattice_geometry is not None and not network_unsupported(case)
    if net is None:
        if expected:
            raise RecordError(
                f"{where}: no network state beside the PMA reference (a record from before "
                "the network model); delete the record and the pipeline re-runs that case"
            )
        return
    if not expected:
        raise RecordError(f"{where}: a network state where the case has none")
    _all_finite(net, "network", where)
    _finite("network force_N", net["force_N"], where)
    _finite("network heat_W", net["heat_W"], where)
    _finite_list("network temperatures_K", net["temperatures_K"], n, where)
    _finite_list("network x_m", net["x_m"], n, where)


def read_records(paths: Iterable[str | Path]) -> list[tuple[str, dict[str, Any]]]:
    """(file name, record) of every ``record.json``; ``RecordError`` naming a bad file."""
    records = []
    for path in paths:
        try:
            records.append((str(path), json.loads(Path(path).read_text())))
        except (OSError, ValueError) as exc:
            raise RecordError(
                f"{path}: not a readable DEM record ({exc}); delete it and the pipeline "
                "re-runs that case"
            ) from None
    return records


def read_batches(paths: Iterable[str | Path]) -> list[tuple[str, dict[str, Any]]]:
    """(file name, record) of every record the batch manifests at ``paths`` list."""
    listed = []
    for path in paths:
        try:
            listed += list(json.loads(Path(path).read_text())["records"].values())
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            raise RecordError(
                f"{path}: not a readable DEM batch list ({exc!r}); delete it and the pipeline "
                "re-runs that batch (cases with a complete record are kept)"
            ) from None
    return read_records(listed)


def dem_tables(
    records: Iterable[tuple[str, Mapping[str, Any]]],
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-case and per-layer tables of converged simple-cubic DEM results.

    ``records`` are (file name, record) pairs. Forces and heats are per column (the
    chain's), with the PMA reference beside them (``force_pma_N``, ``heat_pma_W`` and, per
    layer, ``temperature_pma_K`` and ``position_pma_m``), solved under the case's law
    (``reference_law``) and the R(T), stiffness and walls it comes with
    (``reference_model``), and the contact-network solver's state of the same packing
    (``force_network_N``, ``heat_network_W``, ``temperature_network_K``,
    ``position_network_m``; NaN where the network solver has no model for the case's laws).
    Run-time measurements (wall time) are left out so that the
    tables depend on the physics only; u is measured from X_m = (2m − 1) R_ref.
    """
    cases, particles = [], []
    for where, rec in records:
        case = check_record(rec, where)
        res, ref, lat, net = rec["result"], rec["reference"], rec["lattice"], rec["network"]
        lattice = case.lattice_geometry
        assert lattice is not None  # check_record refuses other beds
        cols, n, radius = lattice.n_columns, lattice.n, lattice.radius
        area = 4.0 * radius**2
        force, heat = float(lat["force_per_column_N"]), float(lat["heat_per_column_W"])
        load = {
            "engine": str(rec["engine"]),
            "case": str(rec["case_id"]),
            "strain": lattice.strain,
            "delta_T_K": case.loads.delta_t,
        }
        cases.append(
            {
                **load,
                "material": case.laws.material.name,
                "n_particles": n,
                "columns": f"{lattice.ny}x{lattice.nz}",
                "radius_m": radius,
                "t_cold_K": case.loads.t_cold,
                "t_hot_K": case.loads.t_hot,
                "t_ref_K": case.t_ref,
                "wall": case.laws.wall,
                "conductance": case.conductance,
                "tolerance": case.control.tolerance,
                "force_N": force,
                "heat_W": heat,
                "stress_Pa": force / area,
                "heat_flux_W_m2": heat / area,
                "force_cold_N": float(res["force_cold_N"]) / cols,
                "force_hot_N": float(res["force_hot_N"]) / cols,
                "heat_cold_W": float(res["heat_cold_W"]) / cols,
                "heat_hot_W": float(res["heat_hot_W"]) / cols,
                "force_pma_N": float(ref["force_N"]) / cols,
                "heat_pma_W": float(ref["heat_W"]) / cols,
                "force_network_N": np.nan if net is None else float(net["force_N"]) / cols,
                "heat_network_W": np.nan if net is None else float(net["heat_W"]) / cols,
                "reference_law": str(ref["law"]),
                "reference_model": str(ref["law_model"]),
                "steps": int(res["steps"]),
                "converged": True,
                "heat_capacity_scale": float(res["heat_capacity_scale"]),
                "timestep_s": float(res["timestep_s"]),
            }
        )
        x0 = (2.0 * np.arange(1, n + 1) - 1.0) * radius
        x = np.asarray(lat["layer_x_m"], dtype=float)
        t = np.asarray(lat["layer_temperatures_K"], dtype=float)
        r = np.asarray(lat["layer_radii_m"], dtype=float)
        t_ref = lattice.layer_mean(ref["temperatures_K"])
        x_ref = lattice.layer_mean(ref["x_m"])
        nan = np.full(n, np.nan)
        t_net = nan if net is None else lattice.layer_mean(net["temperatures_K"])
        x_net = nan if net is None else lattice.layer_mean(net["x_m"])
        for m in range(n):
            particles.append(
                {
                    **load,
                    "particle": m + 1,
                    "initial_position_m": float(x0[m]),
                    "position_m": float(x[m]),
                    "displacement_m": float(x[m] - x0[m]),
                    "temperature_K": float(t[m]),
                    "radius_m": float(r[m]),
                    "temperature_pma_K": float(t_ref[m]),
                    "position_pma_m": float(x_ref[m]),
                    "temperature_network_K": float(t_net[m]),
                    "position_network_m": float(x_net[m]),
                }
            )
    case_cols = ["engine", "case", "strain", "delta_T_K"]
    order = ["engine", "strain", "delta_T_K"]
    cases_df = pd.DataFrame(cases, columns=None if cases else case_cols)
    particles_df = pd.DataFrame(particles, columns=None if particles else [*case_cols, "particle"])
    if cases:
        cases_df = cases_df.sort_values(order, ignore_index=True)
        particles_df = particles_df.sort_values([*order, "particle"], ignore_index=True)
    return cases_df, particles_df


class ValidationError(ValueError):
    """A DEM result misses its PMA reference beyond the validation tolerance."""


#: What a DEM run must reproduce, against each exact model: (quantity, error column, DEM
#: column, model column, unit, model). A NaN error (no such model for the case) is not judged.
CHECKED_QUANTITIES: tuple[tuple[str, str, str | None, str | None, str, str], ...] = (
    ("force", "err_force", "force_dem_N", "force_pma_N", "N", "PMA"),
    ("heat", "err_heat", "heat_dem_W", "heat_pma_W", "W", "PMA"),
    ("temperature", "err_temperature", None, None, "", "PMA"),
    ("position", "err_position", None, None, "", "PMA"),
    ("force", "err_force_network", "force_dem_N", "force_network_N", "N", "network"),
    ("heat", "err_heat_network", "heat_dem_W", "heat_network_W", "W", "network"),
    ("temperature", "err_temperature_network", None, None, "", "network"),
    ("position", "err_position_network", None, None, "", "network"),
)
#: What ``judge_validation`` does with a miss: ``fail`` the run, or ``flag`` the row.
ON_FAILURE: tuple[str, ...] = ("fail", "flag")


def judge_validation(
    table: pd.DataFrame, tolerance: float, on_failure: str = "fail"
) -> pd.DataFrame:
    """The validation table with ``validation_tolerance``, ``flagged`` and ``flag`` columns.

    A row is flagged when any relative error of ``CHECKED_QUANTITIES`` exceeds
    ``tolerance`` (a NaN error, e.g. the heat at ΔT = 0, is not judged). With
    ``on_failure = "fail"`` (the default) a flagged row raises ``ValidationError``
    naming the engine, the case, the quantity and both numbers.
    """
    if on_failure not in ON_FAILURE:
        raise ValueError(f"on_failure must be one of {', '.join(ON_FAILURE)}, got {on_failure!r}")
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise ValueError(f"validation tolerance must be finite and > 0, got {tolerance!r}")
    flags = []
    for row in table.itertuples():
        misses = []
        for name, err, dem, exact, unit, model in CHECKED_QUANTITIES:
            value = float(getattr(row, err))
            if math.isnan(value) or value <= tolerance:
                continue
            both = (
                f"DEM {getattr(row, dem):.6g} {unit} vs {model} ({row.reference_law} law) "
                f"{getattr(row, exact):.6g} {unit}, "
                if dem is not None and exact is not None
                else f"DEM vs {model}, "
            )
            misses.append(f"{name}: {both}relative error {value:.3g} > tolerance {tolerance:g}")
        flags.append("; ".join(misses))
    out = table.assign(
        validation_tolerance=tolerance,
        flagged=[bool(f) for f in flags],
        flag=flags,
    )
    failed = [
        f"{row.engine} case {row.case}: {flag}"
        for row, flag in zip(table.itertuples(), flags, strict=True)
        if flag
    ]
    if failed and on_failure == "fail":
        raise ValidationError(
            f"{len(failed)} DEM case(s) miss their exact reference: "
            + " | ".join(failed)
            + " (set dem.validation.on_failure: flag to report them as flagged rows instead)"
        )
    return out


VALIDATION_COLUMNS: tuple[str, ...] = (
    "engine", "case", "strain", "delta_T_K", "conductance", "wall", "tolerance",
    "reference_law", "reference_model", "force_dem_N", "force_pma_N", "heat_dem_W", "heat_pma_W",
    "err_force", "err_heat", "err_temperature", "err_position",
    "force_network_N", "heat_network_W", "err_force_network", "err_heat_network",
    "err_temperature_network", "err_position_network",
    "network_vs_pma_force", "network_vs_pma_heat",
    "force_cma_N", "heat_cma_W", "force_icma_N", "heat_icma_W",
    "force_ratio_cma_dem", "heat_ratio_cma_dem",
)  # fmt: skip


FloatArray = NDArray[np.float64]
#: (F, Q, T per layer, u per layer) of one solution of a DEM case.
Solution = tuple[float, float, FloatArray, FloatArray]


def _exact(case: Any, parts: pd.DataFrame, model: str) -> Solution:
    """(F, Q, T per layer, u per layer) of the exact ``model`` (``pma`` or ``network``)
    in a DEM case's rows of the cases and particles tables."""
    return (
        float(getattr(case, f"force_{model}_N")),
        float(getattr(case, f"heat_{model}_W")),
        parts[f"temperature_{model}_K"].to_numpy(dtype=float),
        (parts[f"position_{model}_m"] - parts["initial_position_m"]).to_numpy(dtype=float),
    )


def relative_errors(dem: Solution, exact: Solution, delta_t: float) -> dict[str, float]:
    """``err_force`` = |F_DEM/F − 1|, ``err_heat`` likewise (NaN at ΔT = 0),
    ``err_temperature`` = max_m |T_DEM − T| / |ΔT| (/ T at ΔT = 0) and ``err_position`` =
    max_m |u_DEM − u| / max_m |u| of a DEM solution against an exact one, each given as
    (F, Q, T per layer, u per layer); NaN throughout where the exact one is NaN."""
    f_dem, q_dem, t_dem, u_dem = dem
    f, q, t, u = exact
    heat_ok = delta_t != 0.0
    t_err = np.max(np.abs(t_dem - t))
    return {
        "err_force": abs(f_dem / f - 1.0),
        "err_heat": abs(q_dem / q - 1.0) if heat_ok else np.nan,
        "err_temperature": float(t_err / abs(delta_t) if heat_ok else np.max(t_err / t)),
        "err_position": float(np.max(np.abs(u_dem - u)) / np.max(np.abs(u))),
    }


def dem_validation(
    dem_cases: pd.DataFrame, dem_particles: pd.DataFrame, readings: Readings
) -> pd.DataFrame:
    """DEM against the PMA and the network solver, solved (once, at parse time) under the
    laws the case ran
    (``reference_law`` and ``reference_model``: its conductance law with the R(T), stiffness
    and walls that law comes with) and its wall model.

    Relative errors (``relative_errors``): ``err_force`` = |F_DEM/F_PMA − 1|, ``err_heat``
    likewise (NaN at ΔT = 0), ``err_temperature`` = max_m |T_DEM − T_PMA| / |ΔT| (/ T_PMA
    at ΔT = 0), ``err_position`` = max_m |u_DEM − u_PMA| / max_m |u_PMA|; the same against
    the contact-network solver's state (``err_*_network``, NaN where it has no model for
    the case's laws), and how far the network solver is from the PMA
    (``network_vs_pma_force``, ``network_vs_pma_heat``). The CMA and Improved-CMA at the
    same loads (under ``readings``) are added for the Fig 2/3 overlays.
    """
    rows = []
    for case in dem_cases.itertuples():
        setup = Setup(
            get_material(case.material),
            int(case.n_particles),
            float(case.radius_m),
            float(case.t_cold_K),
            float(case.t_ref_K),
            readings.with_(conductance=case.conductance, wall=case.wall),
        )
        parts = dem_particles[
            (dem_particles["engine"] == case.engine) & (dem_particles["case"] == case.case)
        ].sort_values("particle")
        dem = (
            case.force_N,
            case.heat_W,
            parts["temperature_K"].to_numpy(dtype=float),
            parts["displacement_m"].to_numpy(dtype=float),
        )
        dt = case.delta_T_K
        cma = setup.solve("cma", case.strain, dt)
        icma = setup.solve("icma", case.strain, dt)
        heat_ok = dt != 0.0
        rows.append(
            {
                "engine": case.engine,
                "case": case.case,
                "strain": case.strain,
                "delta_T_K": dt,
                "conductance": case.conductance,
                "wall": case.wall,
                "tolerance": case.tolerance,
                "reference_law": case.reference_law,
                "reference_model": case.reference_model,
                "force_dem_N": case.force_N,
                "force_pma_N": case.force_pma_N,
                "heat_dem_W": case.heat_W,
                "heat_pma_W": case.heat_pma_W,
                **relative_errors(dem, _exact(case, parts, "pma"), dt),
                "force_network_N": case.force_network_N,
                "heat_network_W": case.heat_network_W,
                **{
                    f"{k}_network": v
                    for k, v in relative_errors(dem, _exact(case, parts, "network"), dt).items()
                },
                "network_vs_pma_force": abs(case.force_network_N / case.force_pma_N - 1.0),
                "network_vs_pma_heat": abs(case.heat_network_W / case.heat_pma_W - 1.0)
                if heat_ok
                else np.nan,
                "force_cma_N": cma.force_N,
                "heat_cma_W": cma.heat_W,
                "force_icma_N": icma.force_N,
                "heat_icma_W": icma.heat_W,
                "force_ratio_cma_dem": cma.force_N / case.force_N,
                "heat_ratio_cma_dem": cma.heat_W / case.heat_W if heat_ok else np.nan,
            }
        )
    return pd.DataFrame(rows, columns=list(VALIDATION_COLUMNS))
