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
