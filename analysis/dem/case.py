"""Engine-agnostic DEM cases: parameters, numerics, convergence criterion and results.

A ``DEMCase`` describes one thermo-mechanical compaction run: a simple cubic bed of
``columns = (ny, nz)`` columns of ``n_particles`` spheres between a wall at x = 0 held at
T1 and a wall at x = L = 2 N R_ref (1 − ε) held at T2 (a single column is the paper's
chain, Fig 1). ``choose_numerics`` turns it into the engine settings that reach the
steady state fast without changing it:

* time step from the stiffest contact (Hertz, Eq 3) and the particle mass;
* heat capacity scaled so the explicit temperature update T += Δt Q/(m c_p) runs at a
  fixed fraction of its stability bound (the steady state, Eq 2, does not involve c_p);
* viscous damping critical for the packing's lowest mechanical mode, so every mode
  decays at least at that rate and the mechanics follows the temperatures quasi-statically;
* a convergence window of half the slowest relaxation time.

The engine modules (``analysis.dem.engines.lammps``, ``analysis.dem.engines.liggghts``) write,
run and parse the cases; ``write_case``/``run_case``/``parse_case``/``simulate`` here
dispatch on ``DEMCase.engine``.
"""

from __future__ import annotations

import importlib
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.linalg import eigh_tridiagonal

from analysis.contact import CONDUCTANCE_LAWS
from analysis.geometry.lattice import Packing, simple_cubic
from analysis.materials import STAINLESS_304, Material, thermal_radius
from analysis.models.pma import WALL_MODELS, Chain, Contacts, Wall, resolve_walls
from analysis.validation import (
    ParameterError,
    choice,
    expansion_factor,
    in_open_interval,
    integer_at_least,
    positive,
    temperature,
)

FloatArray = NDArray[np.float64]

ENGINES: tuple[str, ...] = ("lammps", "liggghts")
#: The contact-conductance law each engine computes natively (its default).
ENGINE_LAWS: dict[str, str] = {"lammps": "batchelor-obrien", "liggghts": "liggghts"}

#: Name of the parameter file every case directory holds (read by ``run_case``/``parse_case``).
CASE_FILE = "case.json"

#: Lateral clearance: columns sit 2 R_max (1 + this) apart, R_max the radius at the hottest
#: wall temperature, so neighbouring columns never touch (the paper's Section 2.1 assumption).
LATERAL_CLEARANCE = 1e-3


class DEMError(RuntimeError):
    """A DEM run failed; no result is produced."""


class EngineNotFoundError(DEMError):
    """The engine executable or its MPI launcher is not installed."""


class EngineFailedError(DEMError):
    """The engine stopped with an error (lost atoms, non-numeric values, input error)."""


class UnconvergedError(DEMError):
    """The step limit was reached before the convergence criterion held."""


@dataclass(frozen=True, kw_only=True)
class DEMCase:
    """One steady-state compaction case (SI units).

    Attributes:
        engine: ``lammps`` or ``liggghts``.
        n_particles: spheres per column N (≥ 1).
        columns: (ny, nz) columns of the simple cubic bed, periodic in y and z.
        radius: reference radius R_ref [m] at T_ref.
        material: particle material.
        strain: compaction strain ε ∈ (0, 1); wall gap L = 2 N R_ref (1 − ε).
        t_cold: T1 [K] of the wall at x = 0.
        t_hot: T2 [K] of the wall at x = L.
        t_ref: T_ref [K] at which radii equal R_ref (default T1).
        wall: wall model, ``same`` (the particle's material) or ``rigid``.
        conductance: contact conductance law (``analysis.contact.CONDUCTANCE_LAWS``);
            default: the engine's own (``ENGINE_LAWS``).
        tolerance: convergence tolerance on the relative window change of wall force and
            heat flow and on the force and heat imbalances between the walls, in (0, 1).
        max_steps: step limit (default: 200 slowest relaxation times).
        expansion_every: update radii from temperatures every this many steps; 0 keeps
            the initial radii (no thermal expansion update; for cost measurements).
        heat_capacity_scale: factor on the physical heat capacity (default: automatic).
        thermal_safety: fraction of the explicit temperature update's stability bound
            used by the automatic heat capacity scaling, in (0, 1).
        timestep_safety: time step as a fraction of the explicit integrator's bound
            2/ω_max, in (0, 1).
        lateral_pitch: column spacing [m] (default 2 R_max (1 + 10⁻³): no lateral contacts).
    """

    engine: Literal["lammps", "liggghts"] = "lammps"
    n_particles: int = 10
    columns: tuple[int, int] = (1, 1)
    radius: float = 1e-3
    material: Material = STAINLESS_304
    strain: float
    t_cold: float
    t_hot: float
    t_ref: float | None = None
    wall: str = "same"
    conductance: str | None = None
    tolerance: float = 1e-6
    max_steps: int | None = None
    expansion_every: int = 10
    heat_capacity_scale: float | None = None
    thermal_safety: float = 0.5
    timestep_safety: float = 0.25
    lateral_pitch: float | None = None

    def __post_init__(self) -> None:
        choice("engine", self.engine, ENGINES)
        object.__setattr__(
            self, "n_particles", integer_at_least("n_particles", self.n_particles, 1)
        )
        cols = tuple(self.columns)
        if len(cols) != 2:
            raise ParameterError(f"columns must be (ny, nz), got {self.columns!r}")
        cols = (
            integer_at_least("columns ny", cols[0], 1),
            integer_at_least("columns nz", cols[1], 1),
        )
        object.__setattr__(self, "columns", cols)
        object.__setattr__(self, "radius", positive("radius", self.radius, "m"))
        if not isinstance(self.material, Material):
            raise ParameterError(f"material must be a Material, got {self.material!r}")
        object.__setattr__(self, "strain", in_open_interval("strain", self.strain, 0.0, 1.0))
        object.__setattr__(self, "t_cold", temperature("t_cold", self.t_cold))
        object.__setattr__(self, "t_hot", temperature("t_hot", self.t_hot))
        t_ref = self.t_cold if self.t_ref is None else temperature("t_ref", self.t_ref)
        object.__setattr__(self, "t_ref", t_ref)
        for name in ("t_cold", "t_hot"):
            expansion_factor(self.material.expansion, getattr(self, name), t_ref, name=name)
        choice("wall", self.wall, WALL_MODELS)
        if self.conductance is None:
            object.__setattr__(self, "conductance", ENGINE_LAWS[self.engine])
        choice("conductance", self.conductance, CONDUCTANCE_LAWS)
        tol = in_open_interval("tolerance", self.tolerance, 0.0, 1.0)
        if tol < 1e-12:
            raise ParameterError(f"tolerance must be >= 1e-12 (round-off level), got {tol!r}")
        object.__setattr__(self, "tolerance", tol)
        if self.max_steps is not None:
            object.__setattr__(self, "max_steps", integer_at_least("max_steps", self.max_steps, 1))
        object.__setattr__(
            self, "expansion_every", integer_at_least("expansion_every", self.expansion_every, 0)
        )
        if self.heat_capacity_scale is not None:
            object.__setattr__(
                self,
                "heat_capacity_scale",
                positive("heat_capacity_scale", self.heat_capacity_scale),
            )
        for name in ("thermal_safety", "timestep_safety"):
            object.__setattr__(self, name, in_open_interval(name, getattr(self, name), 0.0, 1.0))
        if self.lateral_pitch is not None:
            object.__setattr__(
                self, "lateral_pitch", positive("lateral_pitch", self.lateral_pitch, "m")
            )
        closure = 2.0 * self.n_particles * (self.radius_at(self._t_min()) - self.radius) + (
            2.0 * self.n_particles * self.radius * self.strain
        )
        if not closure > 0.0:
            raise ParameterError(
                f"strain {self.strain!r} is too small: at {self._t_min()!r} K the spheres do not "
                "fill the gap (thermal contraction below t_ref); raise strain or t_ref"
            )

    def _t_min(self) -> float:
        """Temperature at which the spheres are smallest."""
        lo, hi = sorted((self.t_cold, self.t_hot))
        return lo if self.material.expansion >= 0.0 else hi

    def _t_max(self) -> float:
        """Temperature at which the spheres are largest."""
        lo, hi = sorted((self.t_cold, self.t_hot))
        return hi if self.material.expansion >= 0.0 else lo

    def radius_at(self, t: FloatArray | float) -> FloatArray:
        """R = R_ref [1 + α (T − T_ref)] (paper, Section 2.1)."""
        return thermal_radius(self.radius, self.material.expansion, t, self.t_ref)

    @property
    def n_columns(self) -> int:
        """ny × nz."""
        return self.columns[0] * self.columns[1]

    @property
    def gap(self) -> float:
        """L = 2 N R_ref (1 − ε) [m]."""
        return 2.0 * self.n_particles * self.radius * (1.0 - self.strain)

    def chain(self) -> Chain:
        """One column of the bed as a PMA chain."""
        return Chain.uniform(self.n_particles, self.radius, self.material)

    @property
    def walls(self) -> tuple[Wall, Wall]:
        """(cold, hot) wall properties under the wall model."""
        return resolve_walls(self.wall, self.chain())

    def packing(self) -> Packing:
        """The simple cubic bed with affinely compressed positions."""
        pitch = self.lateral_pitch
        if pitch is None:
            pitch = 2.0 * float(self.radius_at(self._t_max())) * (1.0 + LATERAL_CLEARANCE)
            pitch = max(pitch, 2.0 * self.radius * (1.0 + LATERAL_CLEARANCE))
        return simple_cubic(
            self.n_particles, *self.columns, radius=self.radius, strain=self.strain, pitch=pitch
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable parameters."""
        d = asdict(self)
        d["columns"] = list(self.columns)
        return d


@dataclass(frozen=True)
class ColumnState:
    """Mechanical equilibrium of one column for given radii: Eqs 3–6 with equal forces.

    Contact c joins body c − 1 and body c (the walls are bodies −1 and N).
    """

    force_N: float
    overlaps_m: FloatArray
    stiffness_N_m: FloatArray
    conductance_W_K: FloatArray


def column_state(case: DEMCase, radii: FloatArray) -> ColumnState:
    """Equal-force (Eq 1) Hertz column for radii ``radii`` (N,): closed form.

    γ_c = g_c F^{2/3} with g_c = [3/(4 E_c √R_c)]^{2/3}, Σ γ_c = 2 Σ R_m − L, so
    F = [(2 Σ R_m − L)/Σ g_c]^{3/2}; the contact stiffness is dF/dγ = 3F/(2γ_c) and the
    conductance H_c follows the case's conductance law (Eqs 7–9).
    """
    contacts = Contacts.of(case.chain(), *case.walls)
    r = np.asarray(radii, dtype=float)
    r_a, r_b = Contacts.bodies(r)
    closure = 2.0 * float(np.sum(r)) - case.gap
    if not closure > 0.0:
        raise ParameterError(
            f"the spheres do not fill the gap (2ΣR − L = {closure:.3e} m); raise the strain"
        )
    force, gamma = contacts.equal_force(r_a, r_b, closure)
    h = contacts.conductances(case.conductance, r_a, r_b, gamma)
    return ColumnState(force, gamma, 1.5 * force / gamma, h)


def _chain_extreme(coupling: FloatArray, inertia: FloatArray, largest: bool) -> float:
    """Extreme eigenvalue of M⁻¹K for a chain with wall-fixed ends (tridiagonal K).

    K_ii = c_i + c_{i+1}, K_{i,i+1} = −c_{i+1} with c the N + 1 contact couplings.
    """
    s = 1.0 / np.sqrt(inertia)
    diag = (coupling[:-1] + coupling[1:]) * s * s
    off = -coupling[1:-1] * s[:-1] * s[1:]
    n = diag.size - 1
    index = (n, n) if largest else (0, 0)
    return float(eigh_tridiagonal(diag, off, eigvals_only=True, select="i", select_range=index)[0])


def _gershgorin(coupling: FloatArray, inertia: FloatArray) -> float:
    """Upper bound of the eigenvalues of M⁻¹K: max_i 2 (c_i + c_{i+1})/m_i."""
    return float(np.max(2.0 * (coupling[:-1] + coupling[1:]) / inertia))


@dataclass(frozen=True)
class Numerics:
    """Engine settings derived from a case (all SI).

    Attributes:
        timestep_s: Δt = timestep_safety · 2/ω_max, ω_max bounded by Gershgorin's theorem.
        mass_kg: particle mass m = ρ 4/3 π R_ref³ (fixed; radii change, masses do not).
        heat_capacity_scale: factor s_c on c_p; m c_p s_c is the heat capacity used.
        heat_capacity_J_kgK: the scaled c_p handed to the engine.
        thermal_stability: Δt λ_max bound of the explicit temperature update (stable < 2).
        damping_kg_s: viscous drag coefficient γ = 2 m ω_min (force −γ v).
        omega_min_rad_s, omega_max_rad_s: lowest mode and bound of the highest mode.
        tau_thermal_s: slowest thermal relaxation time 1/λ_min with the scaled capacity.
        tau_mechanical_s: slowest mechanical relaxation time 1/ω_min.
        window_steps: steps between convergence checks (≥ half the slowest time).
        max_steps: step limit actually used (a multiple of window_steps).
        force_floor_N, heat_floor_W: absolute floors of the relative criteria.
        initial_temperature_K: initial temperatures, linear in x between the walls at the
            packing's (affine) positions.
    """

    timestep_s: float
    mass_kg: float
    heat_capacity_scale: float
    heat_capacity_J_kgK: float
    thermal_stability: float
    damping_kg_s: float
    omega_min_rad_s: float
    omega_max_rad_s: float
    tau_thermal_s: float
    tau_mechanical_s: float
    window_steps: int
    max_steps: int
    force_floor_N: float
    heat_floor_W: float
    initial_temperature_K: FloatArray = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view."""
        d = asdict(self)
        d["initial_temperature_K"] = self.initial_temperature_K.tolist()
        return d


def choose_numerics(case: DEMCase) -> Numerics:
    """Time step, heat-capacity scaling, damping, window and initial state for ``case``.

    Bounds use the stiffest and most conductive state the run can visit: the equal-force
    column with all spheres at the hottest (largest) temperature, and the initial state
    (linear temperatures, equal-force contacts). The damping and relaxation times use the
    initial state.
    """
    mat = case.material
    n = case.n_particles
    packing = case.packing()
    t_all = case.t_cold + (case.t_hot - case.t_cold) * packing.positions[:, 0] / case.gap
    t0 = t_all[:n]
    start = column_state(case, case.radius_at(t0))  # equal-force estimate of the start
    hottest = column_state(case, np.full(n, float(case.radius_at(case._t_max()))))
    mass = mat.density * 4.0 / 3.0 * math.pi * case.radius**3
    masses = np.full(n, mass)

    stiff = np.maximum(start.stiffness_N_m, hottest.stiffness_N_m)
    omega_max = math.sqrt(_gershgorin(stiff, masses))
    dt = case.timestep_safety * 2.0 / omega_max
    omega_min = math.sqrt(_chain_extreme(start.stiffness_N_m, masses, largest=False))

    cond = np.maximum(start.conductance_W_K, hottest.conductance_W_K)
    physical = mass * mat.heat_capacity
    if case.heat_capacity_scale is None:
        # dt λ_max ≤ dt · 2 max_i (H_l + H_r)/C = 2 thermal_safety
        scale = dt * float(np.max(cond[:-1] + cond[1:])) / (case.thermal_safety * physical)
    else:
        scale = case.heat_capacity_scale
    capacity = np.full(n, physical * scale)
    stability = dt * _gershgorin(cond, capacity)
    if stability >= 2.0:
        raise ParameterError(
            f"heat_capacity_scale {scale!r} makes the explicit temperature update unstable "
            f"(Δt λ_max ≤ {stability:.3g} must stay < 2); use a larger scale or the automatic one"
        )
    tau_thermal = 1.0 / _chain_extreme(start.conductance_W_K, capacity, largest=False)
    tau_mech = 1.0 / omega_min
    every = max(case.expansion_every, 1)
    window = every * max(1, math.ceil(0.5 * max(tau_thermal, tau_mech) / dt / every))
    limit = case.max_steps
    if limit is None:
        limit = math.ceil(200.0 * max(tau_thermal, tau_mech) / dt)
    window = min(window, max(every, limit - limit % every))
    limit = max(window, limit - limit % window)

    dtw = case.t_hot - case.t_cold
    heat_est = max(abs(dtw), 1.0) / float(np.sum(1.0 / start.conductance_W_K))
    return Numerics(
        timestep_s=dt,
        mass_kg=mass,
        heat_capacity_scale=scale,
        heat_capacity_J_kgK=mat.heat_capacity * scale,
        thermal_stability=stability,
        damping_kg_s=2.0 * mass * omega_min,
        omega_min_rad_s=omega_min,
        omega_max_rad_s=omega_max,
        tau_thermal_s=tau_thermal,
        tau_mechanical_s=tau_mech,
        window_steps=window,
        max_steps=limit,
        force_floor_N=1e-3 * start.force_N,
        heat_floor_W=1e-3 * heat_est,
        initial_temperature_K=t_all,
    )


def convergence_metrics(
    force_cold: float,
    force_hot: float,
    heat_cold: float,
    heat_hot: float,
    force_prev: float,
    heat_prev: float,
    force_floor: float,
    heat_floor: float,
) -> dict[str, float]:
    """The convergence criterion's four relative quantities (all must be < tolerance).

    With F = (F_cold + F_hot)/2 and Q = (Q_cold + Q_hot)/2 (Q_cold leaves the particles
    into the cold wall, Q_hot enters from the hot wall), scaled by max(|F|, floor) and
    max(|Q|, floor): the change of F and Q over one window, the wall force imbalance
    |F_cold − F_hot| (Eq 1 summed over the particles) and the heat imbalance
    |Q_hot − Q_cold| (Eq 2 summed).
    """
    force = 0.5 * (force_cold + force_hot)
    heat = 0.5 * (heat_cold + heat_hot)
    f_scale = max(abs(force), force_floor)
    q_scale = max(abs(heat), heat_floor)
    return {
        "force_change": abs(force - force_prev) / f_scale,
        "heat_change": abs(heat - heat_prev) / q_scale,
        "force_imbalance": abs(force_cold - force_hot) / f_scale,
        "heat_imbalance": abs(heat_hot - heat_cold) / q_scale,
    }


@dataclass(frozen=True)
class DEMResult:
    """Converged steady state of a DEM case (per-layer arrays are column means).

    ``force_N``/``heat_W`` are per column (the chain's values), means of the two walls.
    """

    engine: str
    force_N: float
    heat_W: float
    force_cold_N: float
    force_hot_N: float
    heat_cold_W: float
    heat_hot_W: float
    temperatures_K: FloatArray
    positions_m: FloatArray
    radii_m: FloatArray
    column_force_N: FloatArray
    column_heat_W: FloatArray
    column_spread: dict[str, float]
    steps: int
    wall_time_s: float
    converged: bool
    heat_capacity_scale: float
    timestep_s: float
    n_ranks: int
    convergence: dict[str, float]
    history: pd.DataFrame = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable view (the history is left out)."""
        return {
            "engine": self.engine,
            "force_N": self.force_N,
            "heat_W": self.heat_W,
            "temperatures_K": self.temperatures_K.tolist(),
            "positions_m": self.positions_m.tolist(),
            "radii_m": self.radii_m.tolist(),
            "steps": self.steps,
            "wall_time_s": self.wall_time_s,
            "converged": self.converged,
            "heat_capacity_scale": self.heat_capacity_scale,
            "timestep_s": self.timestep_s,
            "n_ranks": self.n_ranks,
            "force_cold_N": self.force_cold_N,
            "force_hot_N": self.force_hot_N,
            "heat_cold_W": self.heat_cold_W,
            "heat_hot_W": self.heat_hot_W,
            "column_force_N": self.column_force_N.tolist(),
            "column_heat_W": self.column_heat_W.tolist(),
            "column_spread": dict(self.column_spread),
            "convergence": dict(self.convergence),
        }


#: Run record written next to every case by the engine runners.
RUN_FILE = "run.json"


def _spread(a: FloatArray) -> float:
    """(max − min)/max|a|: the relative spread of per-column values."""
    scale = max(float(np.max(np.abs(a))), np.finfo(float).tiny)
    return float((np.max(a) - np.min(a)) / scale)


def assemble_result(
    engine: str,
    workdir: Path,
    meta: dict[str, Any],
    info: dict[str, Any],
    history: pd.DataFrame,
    layers: dict[str, FloatArray],
    column_force: FloatArray,
    column_heat: FloatArray,
) -> DEMResult:
    """A ``DEMResult`` from an engine's parsed output, after re-checking convergence.

    ``info`` is the engine's final record (wall forces and heats, steps, numerics),
    ``history`` its per-window convergence history, ``layers`` the (column, layer) grids
    of ``temperature``, ``x`` and ``radius``. The criterion of ``convergence_metrics`` is
    re-evaluated on the last two windows; a run that does not meet the case tolerance is
    refused.
    """
    if len(history) < 2:
        raise DEMError(f"{workdir}: {len(history)} convergence windows, at least 2 expected")
    last, prev = history.iloc[-1], history.iloc[-2]
    num = meta["numerics"]
    check = convergence_metrics(
        float(last["force_cold_N"]),
        float(last["force_hot_N"]),
        float(last["heat_cold_W"]),
        float(last["heat_hot_W"]),
        0.5 * float(prev["force_cold_N"] + prev["force_hot_N"]),
        0.5 * float(prev["heat_cold_W"] + prev["heat_hot_W"]),
        float(num["force_floor_N"]),
        float(num["heat_floor_W"]),
    )
    tol = float(meta["case"]["tolerance"])
    if max(check.values()) >= tol:
        raise DEMError(f"history of {workdir} does not meet the tolerance {tol:g}: {check}")
    run_path = Path(workdir) / RUN_FILE
    run = json.loads(run_path.read_text()) if run_path.exists() else {}
    n_cols = int(meta["packing"]["n_columns"])
    temps, xs, radii = layers["temperature"], layers["x"], layers["radius"]
    return DEMResult(
        engine=engine,
        force_N=0.5 * (info["force_cold_N"] + info["force_hot_N"]) / n_cols,
        heat_W=0.5 * (info["heat_cold_W"] + info["heat_hot_W"]) / n_cols,
        force_cold_N=info["force_cold_N"] / n_cols,
        force_hot_N=info["force_hot_N"] / n_cols,
        heat_cold_W=info["heat_cold_W"] / n_cols,
        heat_hot_W=info["heat_hot_W"] / n_cols,
        temperatures_K=temps.mean(axis=0),
        positions_m=xs.mean(axis=0),
        radii_m=radii.mean(axis=0),
        column_force_N=column_force,
        column_heat_W=column_heat,
        column_spread={
            "force": _spread(column_force),
            "heat": _spread(column_heat),
            "temperature_K": float(np.max(np.ptp(temps, axis=0))),
            "position_m": float(np.max(np.ptp(xs, axis=0))),
        },
        steps=int(info["steps"]),
        wall_time_s=float(run.get("wall_time_s", math.nan)),
        converged=True,
        heat_capacity_scale=float(info["heat_capacity_scale"]),
        timestep_s=float(info["timestep_s"]),
        n_ranks=int(run.get("np", 1)),
        convergence={k: float(info[k]) for k in check},
        history=history,
    )


def _backend(engine: str) -> Any:
    choice("engine", engine, ENGINES)
    try:
        return importlib.import_module(f"analysis.dem.engines.{engine}")
    except ModuleNotFoundError as exc:
        raise EngineNotFoundError(f"no backend module for engine {engine!r}: {exc}") from None


#: The function of each backend that locates its executable.
_FINDERS: dict[str, str] = {"lammps": "find_lmp", "liggghts": "find_liggghts"}


def check_engine(engine: str) -> None:
    """Raise ``EngineNotFoundError``, saying how to install it, unless ``engine`` can run."""
    getattr(_backend(engine), _FINDERS[engine])()


def check_case(case: DEMCase) -> DEMCase:
    """The case if its engine can run it, else ``ParameterError`` naming what it cannot do."""
    return _backend(case.engine).check_case(case)


def _engine_of(workdir: Path) -> str:
    path = Path(workdir) / CASE_FILE
    try:
        return str(json.loads(path.read_text())["case"]["engine"])
    except (OSError, KeyError, ValueError) as exc:
        raise DEMError(f"{path} is not a case written by write_case: {exc}") from None


def write_case(case: DEMCase, workdir: Path) -> Path:
    """Write the case directory (data file, engine input, case.json); returns the input."""
    return _backend(case.engine).write_case(case, Path(workdir))


def run_case(workdir: Path, *, np: int = 1) -> None:
    """Run the engine in ``workdir`` on ``np`` MPI ranks; raises ``DEMError`` on failure."""
    _backend(_engine_of(workdir)).run_case(Path(workdir), np=np)


def parse_case(workdir: Path) -> DEMResult:
    """Read the engine's structured output; raises ``DEMError`` unless converged."""
    return _backend(_engine_of(workdir)).parse_case(Path(workdir))


def simulate(case: DEMCase, workdir: Path | None = None, np: int = 1) -> DEMResult:
    """``write_case``, ``run_case`` and ``parse_case`` in sequence (a temp dir by default)."""
    if workdir is None:
        import tempfile

        with tempfile.TemporaryDirectory(prefix=f"alphatilde-{case.engine}-") as tmp:
            return simulate(case, Path(tmp), np)
    write_case(case, Path(workdir))
    run_case(Path(workdir), np=np)
    return parse_case(Path(workdir))
