import json
import re
import shutil
import subprocess

import pytest

from analysis.cli import main
from analysis.models.solve import solve_model


@pytest.mark.parametrize("model", ["pma", "cma", "icma"])
def test_solve_json(model, capsys):
    assert (
        main(
            [
                "solve",
                "--model",
                model,
                "--strain",
                "0.005",
                "--t-cold",
                "300",
                "--t-hot",
                "1300",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    for key in (
        "force_N",
        "heat_W",
        "stress_Pa",
        "heat_flux_W_m2",
        "temperatures_K",
        "displacements_m",
    ):
        assert key in out
    assert len(out["temperatures_K"]) == 10
    assert (out["alpha_tilde_per_K"] is not None) == (model == "icma")
    expected = solve_model(model, 0.005, 300.0, 1300.0).to_dict()
    for key in ("force_N", "heat_W", "stress_Pa", "heat_flux_W_m2", "alpha_tilde_per_K"):
        assert out[key] == expected[key]
    assert out["displacements_m"] == expected["displacements_m"]


def test_solve_table(capsys):
    assert (
        main(
            [
                "solve",
                "--model",
                "pma",
                "--strain",
                "0.05",
                "--t-cold",
                "300",
                "--t-hot",
                "340",
                "--wall",
                "rigid",
                "--conductance",
                "eq8-printed",
            ]
        )
        == 0
    )
    assert "force_N" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--strain", "1.5"], r"strain must lie in \(0, 1\)"),
        (["--t-hot", "-1"], "t_hot must be > 0 K"),
        (["--particles", "0"], r"particles \(N\) must be an integer >= 1"),
        (["--strain", "nan"], "strain must be finite"),
    ],
)
def test_solve_rejects_bad_input(args, message, capsys):
    base = {"--strain": "0.01", "--t-cold": "300", "--t-hot": "400"}
    for flag, value in zip(args[::2], args[1::2], strict=True):
        base[flag] = value
    argv = ["solve", "--model", "pma"] + [x for kv in base.items() for x in kv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert re.search(message, err), err


def test_unknown_choice_is_argparse_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--model", "fem", "--strain", "0.1", "--t-cold", "300", "--t-hot", "400"])
    assert exc.value.code == 2
    assert "invalid choice: 'fem'" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("alphatilde") is None, reason="console script not installed")
def test_console_script_entry_point():
    out = subprocess.run(
        [
            "alphatilde",
            "solve",
            "--model",
            "icma",
            "--strain",
            "0.005",
            "--t-cold",
            "300",
            "--t-hot",
            "1300",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert json.loads(out.stdout)["alpha_tilde_per_K"] > 0


def test_simulate_rejects_bad_input_before_running(capsys):
    argv = ["simulate", "--strain", "1.5", "--t-cold", "300", "--t-hot", "400"]
    assert main(argv) == 2
    assert "strain must lie in (0, 1), got 1.5" in capsys.readouterr().err


@pytest.mark.engine
def test_simulate_json_runs_lammps(tmp_path, capsys):
    argv = ["simulate", "--engine", "lammps", "--strain", "0.05", "--t-cold", "300"]
    argv += ["--t-hot", "340", "--particles", "4", "--workdir", str(tmp_path), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("force_N", "heat_W", "temperatures_K", "positions_m", "steps", "wall_time_s"):
        assert key in out
    assert out["converged"] is True
    assert out["heat_capacity_scale"] > 0
    assert (tmp_path / "case.json").exists()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--friction", "1.5"], "friction must"),
        (["--friction", "0.3", "--engine", "yade"], "runs frictionless contacts only"),
        (
            ["--friction", "0.3", "--engine", "liggghts", "--path", "quasi-static"],
            "quasi-static path: LIGGGHTS redefines its walls",
        ),
    ],
)
def test_simulate_refuses_bad_friction_in_one_line(extra, message, capsys):
    argv = ["simulate", "--strain", "0.05", "--t-cold", "300", "--t-hot", "340", *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err


@pytest.mark.engine
def test_simulate_runs_a_frictional_lammps_case(tmp_path, capsys):
    """--friction reaches the engine: a 4-sphere chain with μ = 0.3 in LAMMPS converges and
    its case description carries μ."""
    argv = ["simulate", "--engine", "lammps", "--strain", "0.05", "--t-cold", "300"]
    argv += ["--t-hot", "340", "--particles", "4", "--friction", "0.3", "--quiet"]
    argv += ["--workdir", str(tmp_path), "--json"]
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["converged"] is True
    assert json.loads((tmp_path / "case.json").read_text())["case"]["laws"]["friction"] == 0.3
    assert "mindlin" in (tmp_path / "in.lammps").read_text()


# -- what a researcher expects at the terminal -----------------------------------------


def _subparsers():
    from analysis.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return parser, sub.choices


def test_version(capsys):
    import importlib.metadata

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert (
        capsys.readouterr().out.strip() == f"alphatilde {importlib.metadata.version('alphatilde')}"
    )


@pytest.mark.parametrize("command", ["solve", "simulate"])
def test_every_option_has_help_with_its_default_or_required(command):
    _, commands = _subparsers()
    for action in commands[command]._actions:
        if action.dest == "help":
            continue
        text = action.help or ""
        assert text, action.dest
        assert "default" in text or "required" in text, action.dest
        if action.type in (float, int) and action.dest not in (
            "particles",
            "np",
            "max_steps",
            "columns",
            "friction",  # a dimensionless coefficient
        ):
            assert re.search(r"\[(K|m|s|MB|Pa)\]|strain|tolerance", text), action.dest


@pytest.mark.parametrize("argv", [["--help"], ["solve", "--help"], ["simulate", "--help"]])
def test_help_explains_the_models_in_plain_text(argv, capsys):
    with pytest.raises(SystemExit):
        main(argv)
    text = capsys.readouterr().out
    for phrase in ("Particle Mechanics Approach", "Continuum Approach", "Improved-CMA",
                   "contact-network model", "Eqs 1-10", "Eqs 11-16", "Eq 22", "Exit status"):  # fmt: skip
        assert phrase in text, phrase
    for rst in ("``", ":math:", ":func:", ".. "):
        assert rst not in text, rst


def test_pma_json_has_the_validity_block_and_warns_outside_the_range(capsys):
    argv = ["solve", "--model", "pma", "--strain", "0.005", "--t-cold", "300"]
    assert main([*argv, "--t-hot", "1300", "--json"]) == 0
    captured = capsys.readouterr()
    block = json.loads(captured.out)["validity"]
    for key in ("max_contact_pressure_Pa", "yield_onset_pressure_Pa", "elastic",
                "max_contact_radius_ratio", "biot_number"):  # fmt: skip
        assert key in block
    assert block["elastic"] is False
    assert block["max_contact_pressure_Pa"] > block["yield_onset_pressure_Pa"]
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("alphatilde: warning: the case leaves the range")
    assert "not elastic" in lines[0]


def test_a_case_inside_the_range_does_not_warn(capsys):
    argv = ["solve", "--model", "pma", "--strain", "1e-7", "--t-cold", "300", "--t-hot", "300.1"]
    assert main([*argv, "--json"]) == 0
    captured = capsys.readouterr()
    block = json.loads(captured.out)["validity"]
    assert block["elastic"]
    assert block["small_contact"]
    assert block["low_biot"]
    assert captured.err == ""


@pytest.mark.parametrize("model", ["cma", "icma"])
def test_continuum_json_has_no_validity_block(model, capsys):
    argv = ["solve", "--model", model, "--strain", "0.005", "--t-cold", "300", "--t-hot", "1300"]
    assert main([*argv, "--json"]) == 0
    captured = capsys.readouterr()
    assert "validity" not in json.loads(captured.out)
    assert captured.err == ""


def _readme_keys() -> set[str]:
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text[text.index("## The JSON output") :]
    section = section[: section.index("\n## ", 4)]
    return set(re.findall(r"`([a-z_0-9A-Z]+)`", section))


def _keys(d: dict) -> set[str]:
    out = set()
    for k, v in d.items():
        out.add(k)
        if isinstance(v, dict):
            out |= _keys(v)
    return out


def test_readme_lists_every_solve_json_key(capsys):
    for model in ("pma", "icma"):
        argv = ["solve", "--model", model, "--strain", "0.005", "--t-cold", "300"]
        main([*argv, "--t-hot", "1300", "--json"])
        keys = _keys(json.loads(capsys.readouterr().out))
        assert keys <= _readme_keys(), keys - _readme_keys()


@pytest.mark.engine
def test_simulate_json_of_a_bed_says_what_force_is_and_gives_columns(tmp_path, capsys):
    argv = ["simulate", "--engine", "lammps", "--strain", "0.05", "--t-cold", "300", "--quiet"]
    argv += ["--t-hot", "340", "--particles", "3", "--columns", "2", "1"]
    assert main([*argv, "--workdir", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["notes"]["force_N"].startswith("whole bed")
    lattice = out["lattice"]
    assert lattice["force_per_column_N"] == pytest.approx(out["force_N"] / 2)
    assert len(lattice["column_force_N"]) == 2
    assert sum(lattice["column_force_N"]) == pytest.approx(out["force_N"], rel=1e-9)
    chain = solve_model("pma", 0.05, 300.0, 340.0, n_particles=3).force_N
    assert lattice["force_per_column_N"] == pytest.approx(chain, rel=1e-4)
    assert _keys(out) <= _readme_keys(), _keys(out) - _readme_keys()


def test_solve_network_under_a_wall_stress_settles_where_the_bed_carries_it(capsys):
    """``--wall-stress``: the stored n = 30 bed (1 MPa as generated) under 1.3 MPa ends
    shorter, its hot wall carrying 1.3 MPa over the cross-section; the option belongs to
    --model network."""
    from random_beds import GENERATED_BED, generated_bed

    bed = generated_bed()
    argv = ["solve", "--model", "network", "--packing", str(GENERATED_BED), "--t-cold", "300"]
    argv += ["--t-hot", "300", "--path", "sudden", "--wall-stress", "1.3e6", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    cold, hot = out["walls_m"]
    assert cold == 0.0 < hot < bed.gap
    assert out["force_hot_N"] / bed.cross_section == pytest.approx(1.3e6, rel=1e-9)
    pma = ["solve", "--model", "pma", "--strain", "0.005", "--t-cold", "300", "--t-hot", "340"]
    assert main([*pma, "--wall-stress", "1e6"]) == 2
    assert "--wall-stress belong to --model network" in capsys.readouterr().err


def test_solve_network_on_a_packing_file_equals_the_pma(tmp_path, capsys):
    """``solve --model network --packing FILE``: a touching 3 × 3 simple-cubic bed written as
    a data file (y, z periodic), lateral motion locked, is nine PMA chains; the JSON has the
    network model's keys."""
    from analysis.geometry.io import write_data
    from analysis.geometry.lattice import SimpleCubic
    from analysis.materials import STAINLESS_304
    from analysis.models.pma import Chain, solve_pma
    from analysis.models.validity import pma_validity

    bed = SimpleCubic(6, 3, 3, radius=1e-3, strain=0.01).packing()
    path = write_data(bed, tmp_path / "c.data", densities={1: 8000.0})
    argv = ["solve", "--model", "network", "--packing", str(path), "--t-cold", "300"]
    argv += ["--t-hot", "500", "--lateral", "locked", "--json"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    chain = Chain.uniform(6, 1e-3, STAINLESS_304)
    ref = solve_pma(chain, 0.01, 300.0, 500.0)
    assert out["force_N"] == pytest.approx(9 * ref.force_N, rel=1e-9)
    # the validity block is the chain's: the same contacts nine times over
    expected = pma_validity(ref, chain, 300.0, 500.0)
    assert not expected["elastic"]  # ε = 0.01 yields 304SS: flagged on stderr
    assert "not elastic" in captured.err
    for key in ("max_contact_pressure_Pa", "max_pressure_to_yield_ratio",
                "max_contact_radius_ratio", "biot_number"):  # fmt: skip
        assert out["validity"][key] == pytest.approx(expected[key], rel=1e-8), key
    for key in ("elastic", "small_contact", "low_biot", "normal_law", "plastic_contacts"):
        assert out["validity"][key] == expected[key], key
    assert out["heat_W"] == pytest.approx(9 * ref.heat_W, rel=1e-9)
    for key in ("force_cold_N", "heat_hot_W", "temperatures_K", "positions_m", "radii_m",
                "n_contacts", "n_wall_contacts", "rattlers", "rearrangements", "residuals"):  # fmt: skip
        assert key in out, key
    assert main(["solve", "--model", "network", "--t-cold", "300", "--t-hot", "400"]) == 2
    assert "--model network needs --packing FILE" in capsys.readouterr().err
