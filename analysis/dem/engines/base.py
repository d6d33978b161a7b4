"""The engine contract and what the DEM engines share.

``Engine`` is the protocol every engine satisfies (``analysis.dem.engines.REGISTRY``
holds one instance per engine); ``TemplateEngine`` implements it for engines driven by a
rendered input file: writing a case directory (data file, input, ``case.json``),
launching the executable, reading its structured output and checking it. An engine module
supplies only what differs: its executable and launcher, its template values, its
refusals and its per-particle output reader.

Every value taken from a case that reaches an engine input goes through ``input_number``
or ``input_count``, which accept only finite numbers or integers, so no configuration
string can become an engine command; the few strings in the inputs (boundary flags, file
names, variable names) are built in code. Templates are Jinja2 with ``StrictUndefined``,
read from the installed package ``analysis.lammps_inputs``: a missing value is an error,
never an empty string.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.resources
import json
import math
import os
import shutil
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, ClassVar, Protocol

import jinja2
import numpy as np
import pandas as pd
from numpy.typing import NDArray

from analysis.dem.case import DEMCase
from analysis.dem.errors import DEMError, EngineFailedError, EngineNotFoundError, UnconvergedError
from analysis.dem.numerics import Numerics, choose_numerics
from analysis.dem.output import OutputFormatError, read_history, read_result
from analysis.dem.result import (
    PARTICLE_COLUMNS,
    DEMResult,
    convergence_metrics,
    weighted_worst,
)
from analysis.geometry.io import read_data, write_data
from analysis.validation import ParameterError

FloatArray = NDArray[np.float64]

#: Parameter file every case directory holds (engine, case, numerics).
CASE_FILE = "case.json"
#: The reference packing (radii R_ref) of a packing case, beside the engine's data file.
PACKING_FILE = "packing.data"
#: Run record written next to every case by ``launch``.
RUN_FILE = "run.json"

LOST_ATOMS = (
    "particles left the box between the walls: the case is mechanically unstable "
    "(overlaps too large for the strain, or the time step too large)"
)
NON_NUMERIC = "non-numeric values (NaN/inf): the run became numerically unstable"


def input_number(x: float) -> str:
    """A finite float as the shortest text that reads back exactly (nothing else passes)."""
    if isinstance(x, bool) or not isinstance(x, int | float | np.floating | np.integer):
        raise ParameterError(f"engine input values must be numbers, got {x!r}")
    v = float(x)
    if not math.isfinite(v):
        raise ParameterError(f"engine input values must be finite, got {x!r}")
    return repr(v)


def input_count(x: int) -> str:
    """An integer (not a bool) as text."""
    if isinstance(x, bool) or not isinstance(x, int | np.integer):
        raise ParameterError(f"engine input counts must be integers, got {x!r}")
    return str(int(x))


#: The package holding the engine input templates (``lammps_inputs/`` in the source tree).
TEMPLATES = "analysis.lammps_inputs"


def _template_source(name: str) -> tuple[str, str, Callable[[], bool]]:
    """Jinja2 loader function: ``<dialect>/<template>`` read from the installed package."""
    path = importlib.resources.files(TEMPLATES).joinpath(name)
    if not path.is_file():
        raise jinja2.TemplateNotFound(name)
    return path.read_text(encoding="utf-8"), str(path), lambda: True


_ENVIRONMENT = jinja2.Environment(
    loader=jinja2.FunctionLoader(_template_source),
    undefined=jinja2.StrictUndefined,
    autoescape=False,
    keep_trailing_newline=True,
)


def render(dialect: str, template: str, **values: object) -> str:
    """Render the template ``<dialect>/<template>`` with every value required."""
    try:
        return _ENVIRONMENT.get_template(f"{dialect}/{template}").render(**values)
    except jinja2.TemplateNotFound:
        raise DEMError(
            f"engine input template {dialect}/{template} is not in the installed package "
            f"{TEMPLATES}: reinstall alphatilde"
        ) from None


@dataclass(frozen=True)
class CaseFiles:
    """File names of one engine's case directory (``in.<ext>``, ``data.<ext>``, …)."""

    extension: str
    atoms: str
    history: str = "history.jsonl"
    result: str = "result.json"
    screen: str = "screen.txt"

    @property
    def input(self) -> str:
        """The engine input."""
        return f"in.{self.extension}"

    @property
    def data(self) -> str:
        """The data file the input reads (packing at the initial radii)."""
        return f"data.{self.extension}"

    @property
    def log(self) -> str:
        """The engine's log."""
        return f"log.{self.extension}"

    @property
    def outputs(self) -> tuple[str, ...]:
        """Files a run writes (removed before a new run)."""
        return (self.history, self.result, self.atoms, RUN_FILE)


class Engine(Protocol):
    """What every DEM engine offers (one module per engine, one ``REGISTRY`` entry)."""

    #: Registry name (CLI choice, config value, wildcard).
    name: str
    #: Display name (tables, figures).
    label: str
    #: srun's PMI plugin for the engine's MPI library (ranks as the tasks of a SLURM job).
    srun_mpi: str
    #: Whether the pipeline runs this engine unless ``dem.engines`` says otherwise.
    in_default_pipeline: bool
    #: The contact-conductance law the engine computes natively (its default).
    law: str
    #: Every conductance law the engine can represent.
    laws: tuple[str, ...]
    #: Whether its input models Coulomb friction (``Laws.friction`` > 0).
    friction: bool
    #: The heating paths (``HEATING_PATHS``) on which it keeps every contact's tangential
    #: history, so that a frictional case there is followed as defined.
    friction_paths: tuple[str, ...]

    def find_executable(self) -> Path:
        """The engine executable, or ``EngineNotFoundError`` saying how to install it."""
        ...

    def check_case(self, case: DEMCase) -> DEMCase:
        """The case with the engine's law resolved, or ``ParameterError`` (before any file)."""
        ...

    def write_case(self, case: DEMCase, workdir: Path) -> Path:
        """Write the case directory; returns the input path."""
        ...

    def run_case(
        self,
        workdir: Path,
        *,
        np: int = 1,
        progress: Callable[[Progress], None] | None = None,
        interval_s: float = 5.0,
    ) -> None:
        """Run the case in ``workdir`` on ``np`` MPI ranks; ``DEMError`` on failure.
        ``progress`` gets the latest convergence window every ``interval_s`` seconds."""
        ...

    def parse_case(self, workdir: Path) -> DEMResult:
        """The converged result of ``workdir`` (``DEMError`` unless converged and valid)."""
        ...


def ramps(case: DEMCase) -> bool:
    """Whether the case ramps the wall temperatures: the quasi-static path, unless both walls
    stay at T_ref."""
    loads = case.loads
    return case.path == "quasi-static" and not loads.t_cold == loads.t_hot == case.t_ref


def ramp_windows(case: DEMCase, numerics: Numerics) -> int:
    """Convergence windows of the quasi-static wall-temperature ramp (0 without one,
    ``ramps``).

    The ramp lasts ``control.ramp_times`` slowest relaxation times, max(τ_thermal, τ_mech),
    rounded up to whole windows.
    """
    if not ramps(case):
        return 0
    slowest = max(numerics.tau_thermal_s, numerics.tau_mechanical_s)
    steps = case.control.ramp_times * slowest / numerics.timestep_s
    return max(1, math.ceil(steps / numerics.window_steps))


def initial_numerics(case: DEMCase) -> Numerics:
    """``choose_numerics`` with the initial temperatures of the heating path: the linear
    profile between T1 and T2 for ``sudden``, T_ref everywhere for ``quasi-static``."""
    numerics = choose_numerics(case)
    if case.path == "sudden":
        return numerics
    return replace(numerics, initial_temperature_K=np.full(case.packing.n, case.t_ref))


def common_values(case: DEMCase, numerics: Numerics, files: CaseFiles) -> dict[str, object]:
    """Template values every engine dialect takes: geometry, loads, numerics, criterion."""
    packing = case.packing
    window = numerics.window_steps
    lattice = case.lattice_geometry
    if lattice is None:
        description = f"packing of {input_count(packing.n)} spheres"
    else:
        description = (
            f"simple cubic bed ({input_count(lattice.n_columns)} column(s) of "
            f"{input_count(lattice.n)} spheres)"
        )
    return {
        "description": description,
        "n_atoms": input_count(packing.n),
        "n_types": input_count(packing.n_types),
        "gap": input_number(packing.gap),
        "t_cold": input_number(case.loads.t_cold),
        "t_hot": input_number(case.loads.t_hot),
        "t_ref": input_number(case.t_ref),
        "boundary": " ".join("p" if p else "f" for p in packing.periodic),
        "x_lo": input_number(packing.box_lo[0]),
        "x_hi": input_number(packing.box_hi[0]),
        "lateral_locked": case.lateral == "locked",
        "input_name": files.input,
        "data_file": files.data,
        "history_file": files.history,
        "result_file": files.result,
        "atoms_file": files.atoms,
        "skin": input_number(0.1 * float(np.max(packing.radii_ref))),
        "expansion_every": int(input_count(case.control.expansion_every)),
        "damping": input_number(numerics.damping_kg_s),
        "timestep": input_number(numerics.timestep_s),
        "force_floor": input_number(numerics.force_floor_N),
        "heat_floor": input_number(numerics.heat_floor_W),
        "tolerance": input_number(case.control.tolerance),
        "heat_tolerance": input_number(case.control.heat_limit),
        "heat_weight": input_number(case.control.heat_weight),
        "window_steps": input_count(window),
        "max_windows": input_count(numerics.max_steps // window),
        "max_steps": input_count(numerics.max_steps),
        "heat_capacity_scale": input_number(numerics.heat_capacity_scale),
        "ramp_windows": input_count(ramp_windows(case, numerics)),
        "ramp_steps": int(input_count(ramp_windows(case, numerics) * window)),
        # the hold at T_ref before the ramp (quasi-static path) ends when the packing is in
        # mechanical balance, within the step limit's windows
        "hold_windows": input_count(numerics.max_steps // window),
        "hold_min_windows": input_count(HOLD_MIN_WINDOWS),
    }


#: Fewest windows of the hold at T_ref before the quasi-static ramp (the force change is a
#: difference between windows, so the first window cannot end it).
HOLD_MIN_WINDOWS = 2


def heating_record(case: DEMCase, numerics: Numerics, ramp: str, holds: bool) -> dict[str, object]:
    """The heating path's control values as ``case.json`` records them.

    ``ramp`` is how the engine moves the walls (``linear``: a continuous ramp of the wall
    temperature; ``staircase``: one increment per window; ``none``: walls at T1, T2 from
    the first step); ``holds`` whether it holds the walls at T_ref before the ramp. The
    hold ends at the first window from ``min_windows`` on in which the wall-force change
    over the window and the wall-force imbalance are both below ``tolerance``; the run
    stops ``unrelaxed`` after ``max_windows``.
    """
    windows = ramp_windows(case, numerics)
    window = numerics.window_steps
    loads = case.loads
    record: dict[str, object] = {
        "path": case.path,
        "ramp": ramp if windows else "none",
        "ramp_times": case.control.ramp_times,
        "ramp_windows": windows,
        "ramp_steps": windows * window,
        "from_K": [case.t_ref, case.t_ref],
        "to_K": [loads.t_cold, loads.t_hot],
        "hold": None,
    }
    if windows and holds:
        record["hold"] = {
            "t_K": case.t_ref,
            "criterion": ["force_change", "force_imbalance"],
            "tolerance": case.control.tolerance,
            "min_windows": HOLD_MIN_WINDOWS,
            "max_windows": numerics.max_steps // window,
            "window_steps": window,
        }
    return record


#: The convergence measures of every history window (``convergence_metrics``'s keys).
CONVERGENCE_KEYS: tuple[str, ...] = (
    "force_change", "heat_change", "force_imbalance", "heat_imbalance",
)  # fmt: skip


@dataclass(frozen=True)
class Progress:
    """Where a running case stands: its latest convergence window.

    ``worst`` is the window's ``weighted_worst`` convergence measure (it must fall below
    ``tolerance``); ``time_left_s`` extrapolates the decay of ``worst`` over the
    later half of the windows so far to the tolerance, at the run's mean rate of steps,
    capped by the step limit (``None`` before the first window).
    """

    step: int
    max_steps: int
    worst: float
    tolerance: float
    elapsed_s: float
    time_left_s: float | None
    finished: bool = False

    def describe(self) -> str:
        """One line: step, worst measure against the tolerance and the time left."""
        if self.finished:
            left = f"finished after {self.elapsed_s:.1f} s"
        elif self.time_left_s is None:
            left = "time left unknown"
        else:
            left = f"about {self.time_left_s:.0f} s left"
        return (
            f"step {self.step}/{self.max_steps}: worst convergence measure "
            f"{self.worst:.3e} (tolerance {self.tolerance:g}), {left}"
        )


class HistoryTail:
    """Reads the windows an engine appends to its JSON-lines history while it runs."""

    def __init__(self, path: Path, heat_weight: float = 1.0) -> None:
        self.path = Path(path)
        self.heat_weight = heat_weight
        self.offset = 0
        self.partial = ""
        #: (step, worst convergence measure) of every complete window read so far.
        self.windows: list[tuple[int, float]] = []

    def poll(self) -> None:
        """Read the lines appended since the last call (an incomplete last line waits)."""
        try:
            with self.path.open("rb") as f:
                f.seek(self.offset)
                chunk = f.read()
        except FileNotFoundError:
            return
        self.offset += len(chunk)
        *lines, self.partial = (self.partial + chunk.decode(errors="replace")).split("\n")
        for line in lines:
            try:
                row = json.loads(line)
                worst = weighted_worst(
                    {k: float(row[k]) for k in CONVERGENCE_KEYS}, self.heat_weight
                )
                self.windows.append((int(row["step"]), worst))
            except (ValueError, KeyError, TypeError):
                continue

    def progress(
        self, max_steps: int, tolerance: float, elapsed: float, finished: bool = False
    ) -> Progress | None:
        """The ``Progress`` of the latest window (``None`` before the first)."""
        if not self.windows:
            return None
        step, worst = self.windows[-1]
        left = max(max_steps - step, 0)
        earlier = [w for w in self.windows if w[0] >= step / 2 and w[0] < step]
        if earlier and step > 0:
            s0, w0 = earlier[0]
            if 0.0 < worst < w0 and math.isfinite(w0):
                rate = (math.log(w0) - math.log(worst)) / (step - s0)
                left = min(left, max(math.ceil(math.log(worst / tolerance) / rate), 0))
        seconds = left * elapsed / step if step > 0 else None
        return Progress(step, max_steps, worst, tolerance, elapsed, seconds, finished)


def check_ranks(np: int) -> int:
    """MPI ranks: an integer ≥ 1."""
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise ParameterError(f"np (MPI ranks) must be an integer >= 1, got {np!r}")
    return np


def load_case(workdir: Path) -> tuple[str, DEMCase, dict[str, Any]]:
    """(engine name, case, numerics record) of a case directory ``write_case`` made."""
    path = Path(workdir) / CASE_FILE
    try:
        meta = json.loads(path.read_text())
        engine, numerics = str(meta["engine"]), dict(meta["numerics"])
        bed = meta["case"]["bed"]
    except (OSError, KeyError, TypeError, ValueError) as exc:
        raise DEMError(f"{path} is not a case written by write_case: {exc}") from None
    packing = None
    if bed.get("kind") == "packing":
        periodic = tuple(bool(p) for p in bed["periodic"])
        packing = read_data(Path(workdir) / PACKING_FILE, periodic=periodic).packing
    try:
        case = DEMCase.from_dict(meta["case"], packing)
    except ParameterError as exc:
        raise DEMError(f"{path}: {exc}") from None
    return engine, case, numerics


class TemplateEngine:
    """``Engine`` for codes driven by one rendered input file with structured output.

    Subclasses set ``name``, ``law``, ``dialect``, ``files``, ``install_hint`` and
    implement ``find_executable``, ``launcher``, ``template_values`` and
    ``read_particles``; ``refuse`` and ``data_sections`` are optional hooks.
    """

    name: ClassVar[str]
    label: ClassVar[str]
    srun_mpi: ClassVar[str]
    law: ClassVar[str]
    laws: ClassVar[tuple[str, ...]]
    dialect: ClassVar[str]
    files: ClassVar[CaseFiles]
    install_hint: ClassVar[str]
    template: ClassVar[str] = "steady_state.in.j2"
    #: Command-line options after ``-in <input> -log <log>``.
    options: ClassVar[tuple[str, ...]] = ()
    #: Exit status of the input when the step limit is reached, if it has one.
    unconverged_status: ClassVar[int | None] = None
    #: Whether the engine runs on several MPI ranks (``run_case(np > 1)``).
    mpi: ClassVar[bool] = True
    #: How the input moves the walls on the quasi-static path (``heating_record``) and
    #: whether it holds them at T_ref first.
    ramp: ClassVar[str] = "none"
    holds_at_t_ref: ClassVar[bool] = False
    in_default_pipeline: ClassVar[bool] = True
    #: Whether the input models Coulomb friction (``Laws.friction`` > 0: a tangential
    #: force with history and rotations); engines without it refuse frictional cases.
    friction: ClassVar[bool] = False
    #: The heating paths on which a frictional case keeps every contact's tangential
    #: history (``refuse`` turns the others away).
    friction_paths: ClassVar[tuple[str, ...]] = ()

    # -- hooks --------------------------------------------------------------------------

    def find_executable(self) -> Path:
        """The engine executable (``EngineNotFoundError`` with the install hint)."""
        raise NotImplementedError

    def launcher(self, np: int) -> tuple[list[str], dict[str, str]]:
        """(command prefix, environment) for a run on ``np`` ranks."""
        raise NotImplementedError

    def template_values(self, case: DEMCase, numerics: Numerics) -> dict[str, object]:
        """Engine-specific template values beyond ``common_values``."""
        raise NotImplementedError

    def read_particles(self, workdir: Path, numerics: Mapping[str, Any]) -> pd.DataFrame:
        """Per-particle output with ``PARTICLE_COLUMNS`` (any order of rows)."""
        raise NotImplementedError

    def refuse(self, case: DEMCase) -> None:
        """Raise ``ParameterError`` for what this engine cannot run."""

    def command(self) -> list[str]:
        """The engine's command line in a case directory (without the MPI launcher)."""
        files = self.files
        exe = str(self.find_executable())
        return [exe, "-in", files.input, "-log", files.log, *self.options]

    def data_sections(self, case: DEMCase, numerics: Numerics) -> dict[str, FloatArray] | None:
        """Per-atom sections the input reads from the data file."""
        return None

    def explain(self, errors: list[str]) -> str:
        """A plain reason for the engine's ERROR lines."""
        text = " ".join(errors)
        if "Lost atoms" in text or "Out of range atoms" in text:
            return LOST_ATOMS
        if "nan" in text.lower() or "Non-numeric" in text:
            return NON_NUMERIC
        return f"{self.name} stopped with an error"

    # -- the contract -------------------------------------------------------------------

    def check_case(self, case: DEMCase) -> DEMCase:
        """The case with the engine's law as default, or ``ParameterError``.

        The engines hold moduli and conductivities per atom type: a material with
        temperature-dependent k, E or ν is carried by the PMA and the network solver
        only; a tabulated thermal strain is rendered into the radius update.
        """
        mat = case.laws.material
        tabulated = [f for f in ("conductivity", "youngs_modulus", "poisson_ratio")
                     if getattr(mat, f"{f}_table") is not None]  # fmt: skip
        if tabulated:
            raise ParameterError(
                f"material {mat.name}: the DEM engines hold {', '.join(tabulated)} per atom "
                "type, so temperature-dependent values are carried by the PMA and the "
                "network solver only; use a material whose only table is its thermal strain"
            )
        if case.laws.friction > 0.0 and not self.friction:
            raise ParameterError(
                f"friction {case.laws.friction!r}: {self.label} cases here are frictionless "
                "(no tangential contact force); use friction 0 or an engine that models it"
            )
        if case.laws.conductance is None:
            case = case.with_conductance(self.law)
        self.refuse(case)
        return case

    def write_case(self, case: DEMCase, workdir: Path) -> Path:
        """Write the data file, the input and ``case.json`` into ``workdir``.

        The data file holds the packing at the initial radii (masses those of the
        reference spheres); a packing case also keeps its reference packing
        (``packing.data``). ``case.json`` records the engine, the case and the numerics.
        """
        case = self.check_case(case)
        numerics = initial_numerics(case)
        workdir = Path(workdir)
        workdir.mkdir(parents=True, exist_ok=True)
        files = self.files
        for name in (*files.outputs, files.log, files.screen, PACKING_FILE):
            (workdir / name).unlink(missing_ok=True)
        packing = case.packing
        densities = {t: case.laws.material.density for t in range(1, packing.n_types + 1)}
        write_data(
            replace(packing, ids=None),  # engine atom i + 1 is packing particle i
            workdir / files.data,
            densities=densities,
            radii=case.radius_at(numerics.initial_temperature_K),
            sections=self.data_sections(case, numerics),
            title=f"alphatilde {self.name} case",
        )
        if case.bed.kind == "packing":
            write_data(packing, workdir / PACKING_FILE, densities=densities)
        path = workdir / files.input
        values = {**common_values(case, numerics, files), **self.template_values(case, numerics)}
        path.write_text(render(self.dialect, self.template, **values))
        meta = {
            "engine": self.name,
            "case": case.to_dict(),
            "numerics": numerics.to_dict(),
            "heating": heating_record(case, numerics, self.ramp, self.holds_at_t_ref),
            "files": {"input": files.input, "data": files.data},
        }
        (workdir / CASE_FILE).write_text(json.dumps(meta, indent=1))
        return path

    def run_case(
        self,
        workdir: Path,
        *,
        np: int = 1,
        progress: Callable[[Progress], None] | None = None,
        interval_s: float = 5.0,
    ) -> None:
        """Run the input in ``workdir``: ``EngineNotFoundError`` if the engine is missing,
        ``UnconvergedError`` at the step limit, ``EngineFailedError`` on an engine error.

        With ``progress``, the history is read every ``interval_s`` seconds while the
        engine runs and once when it stops, and ``progress`` gets each new window."""
        workdir = Path(workdir)
        check_ranks(np)
        files = self.files
        if np > 1 and not self.mpi:
            raise ParameterError(f"{self.name} runs on one process only, not on np = {np} ranks")
        cmd = self.command()
        prefix, env = self.launcher(np)
        watch = None
        if progress is not None:
            _, case, numerics = load_case(workdir)
            watch = _watcher(
                HistoryTail(workdir / files.history, case.control.heat_weight),
                int(numerics["max_steps"]),
                case.control.tolerance,
                progress,
            )
        status = launch([*prefix, *cmd], workdir, files, np, env, watch, interval_s)
        result = workdir / files.result
        info = read_result(result) if result.exists() else None
        if info is not None and info.get("converged") is True and status == 0:
            return
        if (
            info is not None
            and info.get("converged") is False
            and (status == 0 or status == self.unconverged_status)
        ):
            raise UnconvergedError(
                f"{self.name} case in {workdir} did not converge within {info['steps']} steps "
                f"(max_steps {info['max_steps']}): worst relative residual "
                f"{info['worst']:.3e} > tolerance {info['tolerance']:g}; raise max_steps or "
                "check the case"
            )
        errors = error_lines(workdir, files)
        detail = "; ".join(errors) if errors else f"exit status {status}, no ERROR line"
        raise EngineFailedError(
            f"{self.name} failed in {workdir}: {self.explain(errors)} ({detail})"
        )

    def parse_case(self, workdir: Path) -> DEMResult:
        """Read a converged case's output into a ``DEMResult`` after re-checking it.

        The criterion of ``convergence_metrics`` is re-evaluated on the last two windows of
        the history; the particles must be exactly the packing's, with finite values.
        """
        workdir = Path(workdir)
        engine, case, numerics = load_case(workdir)
        if engine != self.name:
            raise DEMError(f"{workdir} is a {engine} case, not a {self.name} case")
        files = self.files
        result_path = workdir / files.result
        if not result_path.exists():
            raise DEMError(f"{result_path} missing: the case has not run (or failed)")
        run = _read_run(workdir)
        try:
            info = read_result(result_path)
        except OutputFormatError as exc:
            raise EngineFailedError(f"{exc}; run the case again") from None
        if info.get("converged") is not True:
            raise UnconvergedError(f"{self.name} case in {workdir} is not converged: {info}")
        _check_result_matches(info, case, numerics, result_path)
        try:
            history = read_history(workdir / files.history)
            atoms = self.read_particles(workdir, numerics)
        except OutputFormatError as exc:
            raise EngineFailedError(
                f"{self.name} output in {workdir} is not valid (non-numeric values such as "
                f"NaN?): {exc}"
            ) from None
        if len(history) < 2:
            raise DEMError(f"{workdir}: {len(history)} convergence windows, at least 2 expected")
        last, prev = history.iloc[-1], history.iloc[-2]
        check = convergence_metrics(
            float(last["force_cold_N"]),
            float(last["force_hot_N"]),
            float(last["heat_cold_W"]),
            float(last["heat_hot_W"]),
            0.5 * float(prev["force_cold_N"] + prev["force_hot_N"]),
            0.5 * float(prev["heat_cold_W"] + prev["heat_hot_W"]),
            float(numerics["force_floor_N"]),
            float(numerics["heat_floor_W"]),
        )
        tol, heat_tol = case.control.tolerance, case.control.heat_limit
        if not weighted_worst(check, case.control.heat_weight) < tol:
            raise DEMError(
                f"history of {workdir} does not meet the tolerance {tol:g} (heat measures "
                f"{heat_tol:g}): {check}"
            )
        atoms = _in_packing_order(atoms, np.arange(1, case.packing.n + 1), workdir / files.atoms)
        if not np.all(atoms["radius"].to_numpy() > 0.0):
            raise EngineFailedError(f"{workdir / files.atoms}: a particle radius is not > 0")
        totals = {}
        for key in ("force_cold_N", "force_hot_N", "heat_cold_W", "heat_hot_W", "steps",
                    *check):  # fmt: skip
            totals[key] = _finite_output(info.get(key), f"{result_path}: {key}")
        if not totals["steps"].is_integer() or totals["steps"] < 0:
            raise EngineFailedError(f"{result_path}: steps is not a count: {info['steps']!r}")
        return DEMResult(
            engine=self.name,
            force_N=0.5 * (totals["force_cold_N"] + totals["force_hot_N"]),
            heat_W=0.5 * (totals["heat_cold_W"] + totals["heat_hot_W"]),
            force_cold_N=totals["force_cold_N"],
            force_hot_N=totals["force_hot_N"],
            heat_cold_W=totals["heat_cold_W"],
            heat_hot_W=totals["heat_hot_W"],
            temperatures_K=atoms["temperature"].to_numpy(),
            positions_m=atoms[["x", "y", "z"]].to_numpy(),
            radii_m=atoms["radius"].to_numpy(),
            wall_forces_N=atoms[["force_cold_N", "force_hot_N"]].to_numpy(),
            wall_heats_W=atoms[["heat_cold_W", "heat_hot_W"]].to_numpy(),
            steps=int(totals["steps"]),
            wall_time_s=run["wall_time_s"],
            converged=True,
            heat_capacity_scale=float(numerics["heat_capacity_scale"]),
            timestep_s=float(numerics["timestep_s"]),
            n_ranks=int(run["np"]),
            convergence={k: totals[k] for k in check},
            history=history,
        )


def _in_packing_order(atoms: pd.DataFrame, ids: NDArray[np.int64], path: Path) -> pd.DataFrame:
    """The per-particle table in the packing's order, checked: every id once, all finite."""
    missing = [c for c in PARTICLE_COLUMNS if c not in atoms.columns]
    if missing:
        raise EngineFailedError(f"{path}: per-particle output lacks {missing}")
    table = atoms[list(PARTICLE_COLUMNS)].astype(float)
    got = np.sort(table["id"].to_numpy().astype(np.int64))
    if got.size != ids.size or not np.array_equal(got, np.sort(ids)):
        raise EngineFailedError(
            f"{path}: {got.size} particles in the output, expected the packing's {ids.size} ids"
        )
    if not np.all(np.isfinite(table.to_numpy())):
        bad = table.columns[~np.isfinite(table.to_numpy()).all(axis=0)].tolist()
        raise EngineFailedError(f"{path}: non-finite per-particle values in {bad}")
    return table.set_index(table["id"].astype(np.int64)).loc[ids].reset_index(drop=True)


def _finite_output(value: object, what: str) -> float:
    """A finite number of an engine output, else ``EngineFailedError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise EngineFailedError(f"{what} is not a finite number: {value!r}")
    return float(value)


def case_digest(workdir: Path) -> str:
    """SHA-256 of the case directory's ``case.json`` (recorded in ``run.json`` at launch)."""
    return hashlib.sha256((Path(workdir) / CASE_FILE).read_bytes()).hexdigest()


def _read_run(workdir: Path) -> dict[str, Any]:
    """``run.json`` checked: written by ``launch`` for the ``case.json`` now present."""
    path = Path(workdir) / RUN_FILE
    try:
        run = json.loads(path.read_text())
        recorded, wall, ranks = run["case_sha256"], float(run["wall_time_s"]), int(run["np"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise EngineFailedError(
            f"{path} is missing or not a run record ({exc!r}); run the case again"
        ) from None
    if recorded != case_digest(workdir):
        raise DEMError(
            f"{path}: the engine ran another case than the {CASE_FILE} now in {workdir} "
            "(the directory was rewritten during the run); run the case again"
        )
    if not (math.isfinite(wall) and wall >= 0.0 and ranks >= 1):
        raise EngineFailedError(f"{path}: wall_time_s {wall!r} or np {ranks!r} out of range")
    return {**run, "wall_time_s": wall, "np": ranks}


def _check_result_matches(
    info: Mapping[str, Any], case: DEMCase, numerics: Mapping[str, Any], path: Path
) -> None:
    """The engine's result reports this case's atom count, tolerance and numerics."""
    atoms = info.get("atoms")
    if isinstance(atoms, bool) or not isinstance(atoms, int) or atoms != case.packing.n:
        raise DEMError(f"{path}: {atoms!r} atoms, the case has {case.packing.n}")
    expected = {
        "tolerance": case.control.tolerance,
        "heat_tolerance": case.control.heat_limit,
        "timestep_s": float(numerics["timestep_s"]),
        "heat_capacity_scale": float(numerics["heat_capacity_scale"]),
    }
    if "heat_tolerance" not in info and case.control.heat_tolerance is None:
        del expected["heat_tolerance"]  # written before the heat measures had their own
    for key, want in expected.items():
        got = _finite_output(info.get(key), f"{path}: {key}")
        if not math.isclose(got, want, rel_tol=1e-9):
            raise DEMError(f"{path}: {key} {got!r} is not the case's {want!r}")


def _watcher(
    tail: HistoryTail, max_steps: int, tolerance: float, progress: Callable[[Progress], None]
) -> Callable[[float, bool], None]:
    """A ``launch`` watch calling ``progress`` with each new window of ``tail``."""
    reported = [-1]

    def watch(elapsed: float, finished: bool) -> None:
        tail.poll()
        p = tail.progress(max_steps, tolerance, elapsed, finished)
        if p is not None and (p.step != reported[0] or finished):
            reported[0] = p.step
            progress(p)

    return watch


#: Bytes of an engine's screen output and log kept from their start and from their end
#: (``compact_output``): LIGGGHTS prints ≈ 55 bytes per step into each (its per-chunk
#: ``run … every`` output), 165 MB per file at a 3·10⁶-step limit.
OUTPUT_KEEP_BYTES = 64 * 1024
#: Lines of the cut middle kept once each (with their count): the engines' diagnostics.
KEPT_PREFIXES = (b"ERROR", b"WARNING")
#: The cut output is written beside the file under this suffix, then moved over it.
COMPACT_SUFFIX = ".compact"
_CHUNK = 1 << 20


def compact_output(path: Path, keep: int = OUTPUT_KEEP_BYTES) -> int:
    """Cut the middle out of an engine's text output longer than ``2 keep`` bytes.

    Keeps the whole lines within the first and the last ``keep`` bytes and, from the
    lines between them, each distinct line starting with ERROR or WARNING once (its count
    appended, so ``error_lines`` still finds it), after a marker line giving the number
    of lines and bytes left out (every window's numbers are in the structured history).
    Returns the bytes removed; a file this would not shorten, or one without a line break
    in reach, is left as it is.
    """
    path = Path(path)
    size = path.stat().st_size
    if size <= 2 * keep:
        return 0
    with path.open("rb") as f:
        head = f.read(keep)
        f.seek(size - keep)
        tail = f.read()
        first, last = tail.find(b"\n"), head.rfind(b"\n")
        if first < 0 or last < 0:
            return 0
        head, tail = head[: last + 1], tail[first + 1 :]
        start, stop = len(head), size - len(tail)
        f.seek(start)
        lines, kept, carry, left = 0, {}, b"", stop - start  # the middle ends with a line break
        while left > 0:
            block = carry + f.read(min(_CHUNK, left))
            left = stop - f.tell()
            *whole, carry = block.split(b"\n")
            lines += len(whole)
            for line in whole:
                if line.startswith(KEPT_PREFIXES):
                    kept[line] = kept.get(line, 0) + 1
    marker = (
        f"[alphatilde: {lines} lines ({stop - start} bytes) of output left out here; "
        f"{len(kept)} distinct ERROR/WARNING lines of them follow]\n"
    ).encode()
    middle = b"".join(b"%s  [%d times]\n" % (line, count) for line, count in kept.items())
    text = head + marker + middle + tail
    if len(text) >= size:
        return 0
    out = path.with_name(path.name + COMPACT_SUFFIX)
    out.write_bytes(text)
    os.replace(out, path)
    return size - len(text)


def error_lines(workdir: Path, files: CaseFiles) -> list[str]:
    """The distinct ``ERROR`` lines of the screen output and the log, in order."""
    lines: list[str] = []
    for name in (files.screen, files.log):
        path = Path(workdir) / name
        if path.exists():
            lines += [ln.strip() for ln in path.read_text(errors="replace").splitlines()]
    return list(dict.fromkeys(ln for ln in lines if ln.startswith("ERROR")))


def find_executable(name: str, override_env: str, hint: str, beside: Sequence[Path] = ()) -> Path:
    """``$override_env`` if set, else the first executable of ``beside``, else ``name`` on PATH."""
    override = os.environ.get(override_env)
    if override is not None:
        path = Path(override)
        if path.is_file() and os.access(path, os.X_OK):
            return path
        raise EngineNotFoundError(f"{override_env}={override} is not an executable; {hint}")
    for path in beside:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    found = shutil.which(name)
    if found is None:
        raise EngineNotFoundError(f"executable `{name}` not found; {hint}")
    return Path(found)


def _compact_outputs(workdir: Path, files: CaseFiles) -> None:
    """``compact_output`` on the screen output and the log of ``workdir`` that exist."""
    for name in (files.screen, files.log):
        if (workdir / name).exists():
            compact_output(workdir / name)


class _Termination:
    """The SIGTERM handler of a launch (snakemake stopping a job, SLURM's time limit): while
    the engine is being started the signal is noted and raised once its process exists, so
    no engine starts unseen; while it runs, ``SystemExit(128 + 15)`` leaves through
    ``launch``'s clean-up."""

    def __init__(self) -> None:
        self.running = False
        self.pending = False
        self.raised = False

    def __call__(self, signum: int, frame: object) -> None:
        if self.raised:  # a second SIGTERM must not interrupt the clean-up
            return
        if not self.running:
            self.pending = True
            return
        self.raised = True
        raise SystemExit(128 + signum)

    def started(self) -> None:
        """The engine's process exists: a noted SIGTERM is raised now."""
        self.running = True
        if self.pending and not self.raised:
            self.raised = True
            raise SystemExit(128 + signal.SIGTERM)


#: Grace [s] between SIGTERM to a stopped engine's process group (``mpirun`` and ``srun``
#: pass it on to their ranks) and SIGKILL, and the longest wait after it for the group to
#: be gone (a zombie no one reaps ends the wait).
STOP_GRACE_S, STOP_WAIT_S = 2.0, 2.0


def _signal_group(pgid: int, sig: int) -> bool:
    """Send ``sig`` to the process group; False if it is gone."""
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        return False
    return True


def _stop_engine(proc: subprocess.Popen[bytes], group: bool) -> None:
    """Stop the engine's whole process group (the PyPI ``lmp`` is a Python wrapper that
    starts the binary as its child; ``mpirun`` and ``srun`` start the ranks): SIGTERM, at
    most ``STOP_GRACE_S`` for the launcher to exit, SIGKILL to what is left, and at most
    ``STOP_WAIT_S`` until no member is left. Without a group of its own (``group`` false)
    only the engine's process is signalled."""
    if not group:
        proc.terminate()
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=STOP_GRACE_S)
        proc.kill()
        proc.wait()
        return
    _signal_group(proc.pid, signal.SIGTERM)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=STOP_GRACE_S)
    _signal_group(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + STOP_WAIT_S
    while time.monotonic() < deadline and _signal_group(proc.pid, 0):
        time.sleep(0.01)


def launch(
    cmd: list[str],
    workdir: Path,
    files: CaseFiles,
    np: int,
    env: Mapping[str, str],
    watch: Callable[[float, bool], None] | None = None,
    interval_s: float = 5.0,
) -> int:
    """Run ``cmd`` in ``workdir`` with output to the screen file; returns the status.

    Old outputs are removed first; ``run.json`` records the command, status, wall time,
    MPI ranks and the SHA-256 of the ``case.json`` the run started from. ``watch``, if
    given, is called with the elapsed seconds every ``interval_s`` while the engine runs
    and once after it stops (``finished`` true), after the screen output and the log are
    cut to their first and last lines (``compact_output``). From the main thread the
    engine runs in a process group of its own and SIGTERM becomes ``SystemExit(143)``
    while it runs (once; noted while it starts); an interrupted launch (an exception,
    Ctrl-C, SIGTERM) stops that group (``_stop_engine``) and cuts the output before it
    raises, so no engine outlives its launch.
    """
    workdir = Path(workdir)
    if not (workdir / files.input).exists():
        raise DEMError(f"{workdir / files.input} does not exist; call write_case first")
    for name in files.outputs:
        (workdir / name).unlink(missing_ok=True)
    digest = case_digest(workdir)
    main = threading.current_thread() is threading.main_thread()
    termination = _Termination()
    previous = signal.signal(signal.SIGTERM, termination) if main else None
    start = time.perf_counter()
    try:
        with (workdir / files.screen).open("w") as screen:
            proc = subprocess.Popen(
                cmd,
                cwd=workdir,
                stdout=screen,
                stderr=subprocess.STDOUT,
                env=dict(env),
                start_new_session=main,  # elsewhere no handler: the caller's group
            )
            try:
                termination.started()
                while True:
                    try:
                        proc.wait(timeout=interval_s)
                        break
                    except subprocess.TimeoutExpired:
                        if watch is not None:
                            watch(time.perf_counter() - start, False)
            except BaseException:
                _stop_engine(proc, main)
                with contextlib.suppress(OSError):  # the interruption is what goes on
                    _compact_outputs(workdir, files)
                raise
    finally:
        if main:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
            if termination.pending and not termination.raised:  # noted, engine never ran
                signal.raise_signal(signal.SIGTERM)
    wall = time.perf_counter() - start
    _compact_outputs(workdir, files)
    if watch is not None:
        watch(wall, True)
    record = {
        "command": cmd,
        "returncode": proc.returncode,
        "wall_time_s": wall,
        "np": np,
        "case_sha256": digest,
    }
    (workdir / RUN_FILE).write_text(json.dumps(record))
    return proc.returncode
