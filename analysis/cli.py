"""Command-line interface: ``alphatilde solve`` (models) and ``alphatilde simulate`` (DEM).

Exit status (``EXIT_CODES``): 0 success; 2 bad input, refused before any work; 3 a file
or directory cannot be used (not a directory, foreign files, in use by another run, disk
full, permission); 4 the computation failed (an engine error, no convergence, a result
that is not the case asked for). A user error is one line on stderr; anything else is a
bug and shows its traceback (status 1).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import json
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from analysis.contact import CONDUCTANCE_LAWS, NORMAL_LAWS
from analysis.dem.case import HEATING_PATHS, LATERAL_CONSTRAINTS
from analysis.dem.engines import ENGINES
from analysis.dem.errors import DEMError
from analysis.materials import MATERIALS, get_material
from analysis.models.pma import (
    WALL_MODELS,
    ContactLostError,
    OverlapTooLargeError,
    PMAConvergenceError,
)
from analysis.models.solve import (
    MAX_PARTICLES,
    MAX_TEMPERATURE_K,
    MODELS,
    RADIUS_RANGE_M,
    check_loads,
    solve_model,
)
from analysis.readings import (
    ALPHA_TILDE_FORMS,
    CONTINUUM_LENGTHS,
    EQ18_TEMPERATURES,
    MODULI,
    PACKING_FRACTIONS,
    Readings,
)
from analysis.validation import ParameterError

#: Exit status of each outcome (documented in the README and ``--help``).
EXIT_CODES: dict[str, int] = {"ok": 0, "bug": 1, "input": 2, "file": 3, "computation": 4}

DESCRIPTION = """\
Steady state of a column of N elastic spheres compressed between two walls, the wall at
x = 0 held at T1 (--t-cold) and the wall at x = L held at T2 (--t-hot); the gap is
L = 2 N R_ref (1 - strain). Radii follow R = R_ref [1 + alpha (T - T_ref)].

Models (alphatilde solve --model):
  pma   Particle Mechanics Approach, the exact discrete steady state (Eqs 1-10): one
        Hertz force F = (4/3) E* sqrt(R*) gamma^(3/2) through every contact (Eqs 1, 3-6)
        and one heat flow Q through the contact conductances H = 2 k a, a = sqrt(R* gamma)
        in series (Eqs 2, 7-9).
  cma   Conventional Continuum Approach: an effective-medium column with the bulk
        expansion alpha (Eqs 11-16); closed-form stress
        sigma = phi Z C_n (3/(32 pi^2))^(1/2) [r strain + alpha ((T1 + T2)/2 - T_ref)]^(3/2).
  icma  Improved-CMA: the same column with the stress-dependent effective expansion
        alpha~(sigma, T) of Eq 22 (or its first-order form Eq 23) (Eqs 24-26).
A packing that is not a chain is solved by the contact-network model (Eqs 1-9 in 3D,
analysis.models.network), the reference of DEM packings.

alphatilde simulate runs the same column, a simple-cubic bed of NY x NZ columns or a
packing file in a DEM engine (LAMMPS or LIGGGHTS) to a self-checked steady state.

Forces are in N, heats in W, lengths in m, temperatures in K.
Exit status: 0 success; 2 bad input (refused before any work); 3 a file or directory
cannot be used (not a directory, foreign files, in use by another run, disk full);
4 the computation failed (engine error, no convergence, result not the case asked for).
"""


class _Once(argparse.Action):
    """Store an option's value, refusing the option a second time on the command line."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        seen: set[str] = namespace.__dict__.setdefault("_given", set())
        if self.dest in seen:
            parser.error(f"argument {option_string}: given more than once")
        seen.add(self.dest)
        value = self.const if self.nargs == 0 else values
        setattr(namespace, self.dest, value)


class _OnceFlag(_Once):
    """A ``store_true`` flag given at most once."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, const=True, default=False, **kwargs)


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the description's line breaks."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose options may each be given once."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)
        self.register("action", None, _Once)
        self.register("action", "store", _Once)
        self.register("action", "store_true", _OnceFlag)

    def error(self, message: str) -> NoReturn:
        """One line on stderr and exit status 2 (``EXIT_CODES["input"]``)."""
        self.exit(
            EXIT_CODES["input"],
            f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n",
        )


def _version() -> str:
    try:
        return importlib.metadata.version("alphatilde")
    except importlib.metadata.PackageNotFoundError:
        return "unknown (not installed)"


def _loads(p: argparse.ArgumentParser) -> None:
    r_low, r_high = RADIUS_RANGE_M
    p.add_argument(
        "--strain",
        type=float,
        default=None,
        help="compaction strain in (0, 1); the gap is L = 2 N R_ref (1 - strain) "
        "(required unless simulate --packing)",
    )
    p.add_argument(
        "--t-cold",
        type=float,
        required=True,
        help=f"T1 [K] of the wall at x = 0, in (0, {MAX_TEMPERATURE_K:g}] (required)",
    )
    p.add_argument(
        "--t-hot",
        type=float,
        required=True,
        help=f"T2 [K] of the wall at x = L, in (0, {MAX_TEMPERATURE_K:g}] (required)",
    )
    p.add_argument(
        "--t-ref",
        type=float,
        default=None,
        help="T_ref [K] at which the radii equal R_ref (default: T1)",
    )
    p.add_argument(
        "--particles",
        type=int,
        default=10,
        help=f"particles per column N, 1 to {MAX_PARTICLES} (default: %(default)s)",
    )
    p.add_argument(
        "--radius",
        type=float,
        default=1e-3,
        help=f"reference radius R_ref [m], {r_low:g} to {r_high:g} (default: %(default)s)",
    )
    p.add_argument(
        "--material",
        choices=sorted(MATERIALS),
        default="304ss",
        help="particle material preset of analysis.materials (default: %(default)s)",
    )
    p.add_argument(
        "--wall",
        choices=WALL_MODELS,
        default="same",
        help="wall model: a flat wall of the particle material (same) or rigid "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object instead of a table (default: table)",
    )


def _readings(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--conductance",
        choices=CONDUCTANCE_LAWS,
        default="batchelor-obrien",
        help="contact conductance law H of Eqs 7-9 (default: %(default)s)",
    )
    p.add_argument(
        "--packing-fraction",
        choices=PACKING_FRACTIONS,
        default="printed",
        help="reading of the packing fraction pi/6 (1 - strain) (default: %(default)s)",
    )
    p.add_argument(
        "--modulus",
        choices=MODULI,
        default="lambda+2mu",
        help="modulus multiplying the strain in the 1D continuum law (default: %(default)s)",
    )
    p.add_argument(
        "--eq18-temperature",
        choices=EQ18_TEMPERATURES,
        default="T-Tref",
        help="temperature term of Eq 18 (default: %(default)s)",
    )
    p.add_argument(
        "--alpha-tilde",
        choices=ALPHA_TILDE_FORMS,
        default="eq22",
        help="form of alpha~ of the Improved-CMA: Eq 22 or its first-order Eq 23 "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--continuum-length",
        choices=CONTINUUM_LENGTHS,
        default="initial",
        help="length over which the continuum heat flux takes the temperature drop "
        "(default: %(default)s)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The ``alphatilde`` argument parser."""
    parser = _Parser(prog="alphatilde", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"alphatilde {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    solve = sub.add_parser(
        "solve",
        help="solve PMA, CMA or Improved-CMA",
        description=DESCRIPTION,
        formatter_class=_Formatter,
    )
    solve.add_argument(
        "--model",
        choices=(*MODELS, "network"),
        required=True,
        help="pma (exact particle model, Eqs 1-10), cma (continuum, Eqs 11-16), icma "
        "(Improved-CMA with alpha~, Eqs 22-26) or network (exact steady state of any "
        "packing, Eqs 1-9 on its contact network; needs --packing) (required)",
    )
    _loads(solve)
    _readings(solve)
    solve.add_argument(
        "--packing",
        default=None,
        metavar="FILE",
        help="the packing of --model network: a LAMMPS data file (atom_style sphere; walls "
        "at its x bounds, y and z periodic, diameters 2 R_ref at T_ref) (default: none)",
    )
    solve.add_argument(
        "--normal-law",
        choices=NORMAL_LAWS,
        default="hertz",
        help="normal contact force law of pma and network: hertz (Eq 3) or thornton "
        "(elastic-perfectly-plastic on monotonic loading, Thornton 1997: Hertz up to a peak "
        "pressure p_y = 1.6 sigma_y at the contact's temperature, then "
        "F = F_y + pi p_y R* (gamma - gamma_y)) (default: %(default)s)",
    )
    _path(solve, "network")
    solve.add_argument(
        "--lateral",
        choices=LATERAL_CONSTRAINTS,
        default="free",
        help="lateral motion of a --model network packing: free (3D) or locked (x only, "
        "for simple-cubic lattices, which have no shear stiffness) (default: %(default)s)",
    )
    solve.add_argument(
        "--wall-stress",
        type=float,
        default=None,
        metavar="PA",
        help="hold the hot wall of a --model network packing under this stress [Pa] over "
        "the packing's cross-section (a dead load: the wall settles where the bed carries "
        "it, walls_m in the JSON) instead of fixing it at the packing's x bound "
        "(default: fixed)",
    )

    sim = sub.add_parser(
        "simulate",
        help="run a DEM case to steady state",
        description=DESCRIPTION,
        formatter_class=_Formatter,
    )
    sim.add_argument(
        "--engine",
        choices=ENGINES,
        default=ENGINES[0],
        help="DEM engine (default: %(default)s)",
    )
    _loads(sim)
    sim.add_argument(
        "--columns",
        type=int,
        nargs=2,
        default=(1, 1),
        metavar=("NY", "NZ"),
        help="columns of the simple-cubic bed along y and z, periodic (default: 1 1)",
    )
    sim.add_argument(
        "--lateral-pitch",
        type=float,
        default=None,
        help="column spacing of the simple-cubic bed [m] (default: columns never touch; "
        "2 R_ref makes lateral neighbours touch)",
    )
    sim.add_argument(
        "--packing",
        default=None,
        metavar="FILE",
        help="run this packing (a LAMMPS data file, atom_style sphere; walls at its x "
        "bounds, y and z periodic, diameters 2 R_ref at T_ref) instead of a simple-cubic "
        "bed (default: a simple-cubic bed)",
    )
    _path(sim, "--packing")
    sim.add_argument(
        "--lateral",
        choices=LATERAL_CONSTRAINTS,
        default="free",
        help="lateral motion of a --packing case (default: %(default)s)",
    )
    sim.add_argument(
        "--conductance",
        choices=CONDUCTANCE_LAWS,
        default=None,
        help="contact conductance law (default: the engine's own)",
    )
    sim.add_argument(
        "--friction",
        type=float,
        default=0.0,
        help="Coulomb friction coefficient μ in [0, 1] of every contact; μ > 0 needs an "
        "engine that models friction and has no exact reference (the run's record says "
        "so; docs/assumptions.md F1–F2) (default: %(default)s, frictionless)",
    )
    sim.add_argument(
        "--tolerance",
        type=float,
        default=1e-6,
        help="steady-state tolerance of the relative window changes and wall imbalances "
        "(default: %(default)s)",
    )
    sim.add_argument(
        "--max-steps",
        type=int,
        default=None,
        help="step limit (default: 200 slowest relaxation times of the case)",
    )
    sim.add_argument(
        "--np",
        type=int,
        default=1,
        help="MPI ranks (mpiexec -np K), at most the available cores (default: %(default)s)",
    )
    sim.add_argument(
        "--oversubscribe",
        action="store_true",
        help="allow more MPI ranks than available cores (default: refused)",
    )
    sim.add_argument(
        "--max-memory-mb",
        type=float,
        default=None,
        help="memory budget [MB]: a case estimated above it is refused before any work "
        "(default: the memory available now)",
    )
    sim.add_argument(
        "--max-time",
        type=float,
        default=None,
        help="time budget [s]: a case whose step limit is estimated to take longer is "
        "refused before any work (default: 3600)",
    )
    sim.add_argument(
        "--workdir",
        default=None,
        help="case directory: new, empty or an earlier alphatilde case, used by one run "
        "at a time (default: a temporary directory)",
    )
    sim.add_argument(
        "--quiet",
        action="store_true",
        help="no progress lines on stderr (default: a line every --progress-every s)",
    )
    sim.add_argument(
        "--progress-every",
        type=float,
        default=5.0,
        help="seconds between progress lines [s] (default: %(default)s)",
    )
    return parser


def _table(d: dict[str, object], indent: str = "") -> str:
    lines = []
    for key, value in d.items():
        if isinstance(value, dict):
            lines.append(f"{indent}{key:>24}")
            lines.append(_table(value, indent + "  "))
            continue
        if isinstance(value, list):
            value = "  ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in value)
        elif isinstance(value, float):
            value = f"{value:.6g}"
        lines.append(f"{indent}{key:>24}  {value}")
    return "\n".join(lines)


def _warn_validity(validity: dict[str, object]) -> None:
    """One stderr line if the case leaves the elastic / small-contact / low-Biot range."""
    if validity["elastic"] and validity["small_contact"] and validity["low_biot"]:
        return
    out = []
    if validity.get("plastic_contacts"):
        out.append(
            f"{validity['plastic_contacts']} contacts yielded under the "
            f"{validity['normal_law']} law (elastic-perfectly-plastic, monotonic loading only)"
        )
    elif not validity["elastic"]:
        out.append(
            f"not elastic (Hertz peak pressure {validity['max_contact_pressure_Pa']:.3g} Pa, "
            f"{validity['max_pressure_to_yield_ratio']:.3g} x the onset of yield)"
        )
    if not validity["small_contact"]:
        out.append(f"contact radius a/R = {validity['max_contact_radius_ratio']:.3g} > 0.1")
    if not validity["low_biot"]:
        out.append(f"Biot number {validity['biot_number']:.3g} > 0.1")
    print(
        "alphatilde: warning: the case leaves the range of the elastic, small-contact, "
        f"low-Biot model: {'; '.join(out)} (see the validity block)",
        file=sys.stderr,
    )


def _path(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--path",
        choices=HEATING_PATHS,
        default=None,
        help=f"heating path of a {what} case: quasi-static (both walls ramp from T_ref to "
        "T1, T2 together, the reference) or sudden (walls at T1, T2 from the start) "
        "(default: quasi-static for packings, sudden for simple-cubic beds)",
    )


def _solve_network(args: argparse.Namespace) -> dict[str, object]:
    from analysis.geometry.io import read_data
    from analysis.models.network import solve_network
    from analysis.models.validity import network_validity

    if args.packing is None:
        raise ParameterError("--model network needs --packing FILE (a LAMMPS data file)")
    packing = read_data(Path(args.packing)).packing
    material = get_material(args.material)
    result = solve_network(
        packing,
        material,
        args.t_cold,
        args.t_hot,
        t_ref=args.t_ref,
        wall=args.wall,
        conductance_law=args.conductance,
        path=args.path or "quasi-static",
        lateral=args.lateral,
        normal_law=args.normal_law,
        wall_stress=args.wall_stress,
    )
    validity = network_validity(
        result, packing, material, wall=args.wall, normal_law=args.normal_law
    )
    _warn_validity(validity)
    return {**result.to_dict(), "normal_law": args.normal_law, "validity": validity}


def _solve(args: argparse.Namespace) -> dict[str, object]:
    if args.model == "network":
        return _solve_network(args)
    if args.packing is not None or args.path is not None or args.wall_stress is not None:
        raise ParameterError("--packing, --path and --wall-stress belong to --model network")
    readings = Readings(
        conductance=args.conductance,
        wall=args.wall,
        packing_fraction=args.packing_fraction,
        modulus=args.modulus,
        eq18_temperature=args.eq18_temperature,
        alpha_tilde=args.alpha_tilde,
        continuum_length=args.continuum_length,
    )
    result = solve_model(
        args.model,
        _strain(args),
        args.t_cold,
        args.t_hot,
        n_particles=args.particles,
        radius=args.radius,
        material=get_material(args.material),
        t_ref=args.t_ref,
        readings=readings,
        validity=args.model == "pma",
        normal_law=args.normal_law,
    )
    if result.validity is not None:
        _warn_validity(result.validity)
    return result.to_dict()


@contextlib.contextmanager
def _terminate_as_exit() -> Iterator[None]:
    """SIGTERM raises ``SystemExit(143)`` (so the engine of a terminated run is stopped,
    never left writing into a directory whose lock is gone); restored afterwards."""

    def handler(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _simulate(args: argparse.Namespace) -> dict[str, object]:
    with _terminate_as_exit():
        return _run_simulate(args)


def _run_simulate(args: argparse.Namespace) -> dict[str, object]:
    from analysis.dem import budget
    from analysis.dem.api import check_case, prepare_workdir, progress_printer, simulate
    from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
    from analysis.dem.result import lattice_view

    budget.check_ranks(args.np, args.oversubscribe)
    memory = None if args.max_memory_mb is None else int(args.max_memory_mb * 1e6)
    if not args.progress_every > 0:
        raise ParameterError(f"--progress-every must be > 0 s, got {args.progress_every!r}")
    material = get_material(args.material)
    laws = Laws(material, args.wall, args.conductance, args.friction)
    control = RunControl(tolerance=args.tolerance, max_steps=args.max_steps)
    loads = Loads(args.t_cold, args.t_hot, args.t_ref, path=args.path)
    if args.packing is not None:
        case = DEMCase(PackingBed.from_file(Path(args.packing), args.lateral), loads, laws, control)
        budget.check_spheres(case.packing.n, memory)
    else:
        ny, nz = args.columns
        for name, n in (("NY", ny), ("NZ", nz)):
            if n < 1:
                raise ParameterError(f"--columns {name} must be an integer >= 1, got {n}")
        check_loads(
            _strain(args),
            args.t_cold,
            args.t_hot,
            args.t_ref,
            n_particles=args.particles,
            radius=args.radius,
            material=material,
            wall=args.wall,
        )
        budget.check_spheres(args.particles * ny * nz, memory)
        case = DEMCase.lattice(
            strain=_strain(args),
            t_cold=args.t_cold,
            t_hot=args.t_hot,
            t_ref=args.t_ref,
            n_particles=args.particles,
            columns=(ny, nz),
            radius=args.radius,
            lateral_pitch=args.lateral_pitch,
            material=material,
            wall=args.wall,
            conductance=args.conductance,
            friction=args.friction,
            path=args.path,
            tolerance=args.tolerance,
            max_steps=args.max_steps,
        )
    case = check_case(case, args.engine)
    estimate = budget.check_time(case, args.np, args.max_time)
    workdir = None if args.workdir is None else prepare_workdir(Path(args.workdir))
    progress = None
    if not args.quiet:
        print(f"alphatilde: {args.engine}: {estimate.describe()}", file=sys.stderr)
        progress = progress_printer(sys.stderr)
    result = simulate(case, args.engine, workdir, args.np, progress, interval_s=args.progress_every)
    out = result.to_dict()
    out["notes"] = {
        "force_N": "whole bed: the mean of the cold and hot walls' total forces",
        "heat_W": "whole bed: the mean of the heat through the cold and hot walls",
    }
    if case.lattice_geometry is not None:
        out["lattice"] = lattice_view(case.lattice_geometry, result)
        out["notes"]["lattice"] = (
            "force_per_column_N, heat_per_column_W: whole bed / columns (a column is the "
            "chain); column_force_N, column_heat_W: each column's own"
        )
    return out


def _strain(args: argparse.Namespace) -> float:
    if args.strain is None:
        raise ParameterError("--strain is required (or --packing FILE for simulate)")
    return float(args.strain)


def _error(kind: str, exc: BaseException) -> int:
    message = " ".join(str(exc).split())
    print(f"alphatilde: error: {message}", file=sys.stderr)
    return EXIT_CODES[kind]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``alphatilde`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        out = _solve(args) if args.command == "solve" else _simulate(args)
    except (ParameterError, ContactLostError, OverlapTooLargeError) as exc:
        return _error("input", exc)
    except OSError as exc:
        return _error("file", exc)
    except (DEMError, PMAConvergenceError) as exc:
        return _error("computation", exc)
    text = json.dumps(out, default=lambda o: np.asarray(o).tolist()) if args.json else _table(out)
    try:
        print(text)
        sys.stdout.flush()
    except OSError as exc:
        # stdout is gone (full disk, closed pipe): say so once, without a second failure
        # when the interpreter flushes it again at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return _error("file", OSError(f"cannot write the result to stdout: {exc.strerror}"))
    return EXIT_CODES["ok"]


if __name__ == "__main__":
    sys.exit(main())
