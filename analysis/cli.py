"""Command-line interface: ``alphatilde solve`` (models) and ``alphatilde simulate`` (DEM)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

import numpy as np

from analysis.contact import CONDUCTANCE_LAWS
from analysis.dem.case import LATERAL_CONSTRAINTS
from analysis.dem.engines import ENGINES
from analysis.materials import MATERIALS, get_material
from analysis.models.pma import WALL_MODELS, ContactLostError, PMAConvergenceError
from analysis.models.solve import MODELS, solve_model
from analysis.readings import (
    ALPHA_TILDE_FORMS,
    CONTINUUM_LENGTHS,
    EQ18_TEMPERATURES,
    MODULI,
    PACKING_FRACTIONS,
    Readings,
)
from analysis.validation import ParameterError


def _loads(p: argparse.ArgumentParser) -> None:
    p.add_argument("--strain", type=float, default=None, help="compaction strain ε in (0, 1)")
    p.add_argument("--t-cold", type=float, required=True, help="T1 [K] of the wall at x = 0")
    p.add_argument("--t-hot", type=float, required=True, help="T2 [K] of the wall at x = L")
    p.add_argument("--t-ref", type=float, default=None, help="T_ref [K] (default: T1)")
    p.add_argument("--particles", type=int, default=10, help="particles per column N (10)")
    p.add_argument("--radius", type=float, default=1e-3, help="reference radius R_ref [m]")
    p.add_argument("--material", choices=sorted(MATERIALS), default="304ss")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def build_parser() -> argparse.ArgumentParser:
    """The ``alphatilde`` argument parser."""
    parser = argparse.ArgumentParser(prog="alphatilde", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    solve = sub.add_parser("solve", help="solve PMA, CMA or Improved-CMA")
    solve.add_argument("--model", choices=MODELS, required=True)
    _loads(solve)
    solve.add_argument("--wall", choices=WALL_MODELS, default="same")
    solve.add_argument("--conductance", choices=CONDUCTANCE_LAWS, default="batchelor-obrien")
    solve.add_argument("--packing-fraction", choices=PACKING_FRACTIONS, default="printed")
    solve.add_argument("--modulus", choices=MODULI, default="lambda+2mu")
    solve.add_argument("--eq18-temperature", choices=EQ18_TEMPERATURES, default="T-Tref")
    solve.add_argument("--alpha-tilde", choices=ALPHA_TILDE_FORMS, default="eq22")
    solve.add_argument("--continuum-length", choices=CONTINUUM_LENGTHS, default="initial")

    sim = sub.add_parser("simulate", help="run a DEM case to steady state")
    sim.add_argument(
        "--engine", choices=ENGINES, default=ENGINES[0], help=f"DEM engine ({ENGINES[0]})"
    )
    _loads(sim)
    sim.add_argument("--columns", type=int, nargs=2, default=(1, 1), metavar=("NY", "NZ"))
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
        "bounds, y and z periodic, diameters 2 R_ref at T_ref) instead of a simple-cubic bed",
    )
    sim.add_argument(
        "--lateral",
        choices=LATERAL_CONSTRAINTS,
        default="free",
        help="lateral motion of a --packing case (free)",
    )
    sim.add_argument("--wall", choices=WALL_MODELS, default="same")
    sim.add_argument(
        "--conductance",
        choices=CONDUCTANCE_LAWS,
        default=None,
        help="contact conductance law (default: the engine's own)",
    )
    sim.add_argument("--tolerance", type=float, default=1e-6, help="steady-state tolerance")
    sim.add_argument("--max-steps", type=int, default=None, help="step limit (default: auto)")
    sim.add_argument("--np", type=int, default=1, help="MPI ranks (mpiexec -np K)")
    sim.add_argument("--workdir", default=None, help="case directory (default: a temp dir)")
    return parser


def _table(d: dict[str, object]) -> str:
    lines = []
    for key, value in d.items():
        if isinstance(value, list):
            value = "  ".join(f"{v:.6g}" for v in value)
        elif isinstance(value, float):
            value = f"{value:.6g}"
        lines.append(f"{key:>22}  {value}")
    return "\n".join(lines)


def _solve(args: argparse.Namespace) -> dict[str, object]:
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
    )
    return result.to_dict()


def _simulate(args: argparse.Namespace) -> dict[str, object]:
    from pathlib import Path

    from analysis.dem.api import simulate
    from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
    from analysis.dem.result import lattice_view

    laws = Laws(get_material(args.material), args.wall, args.conductance)
    control = RunControl(tolerance=args.tolerance, max_steps=args.max_steps)
    loads = Loads(args.t_cold, args.t_hot, args.t_ref)
    if args.packing is not None:
        case = DEMCase(PackingBed.from_file(Path(args.packing), args.lateral), loads, laws, control)
    else:
        case = DEMCase.lattice(
            strain=_strain(args),
            t_cold=args.t_cold,
            t_hot=args.t_hot,
            t_ref=args.t_ref,
            n_particles=args.particles,
            columns=tuple(args.columns),
            radius=args.radius,
            lateral_pitch=args.lateral_pitch,
            material=laws.material,
            wall=args.wall,
            conductance=args.conductance,
            tolerance=args.tolerance,
            max_steps=args.max_steps,
        )
    workdir = Path(args.workdir) if args.workdir else None
    result = simulate(case, args.engine, workdir=workdir, np=args.np)
    out = result.to_dict()
    if case.lattice_geometry is not None:
        out["lattice"] = lattice_view(case.lattice_geometry, result)
    return out


def _strain(args: argparse.Namespace) -> float:
    if args.strain is None:
        raise ParameterError("--strain is required (or --packing FILE for simulate)")
    return float(args.strain)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``alphatilde`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        out = _solve(args) if args.command == "solve" else _simulate(args)
    except (ParameterError, ContactLostError, PMAConvergenceError) as exc:
        print(f"alphatilde: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # engine failures (missing engine, unconverged, lost atoms)
        print(f"alphatilde: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(out, default=lambda o: np.asarray(o).tolist()))
    else:
        print(_table(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
