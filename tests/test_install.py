"""A non-editable install in a fresh virtual environment runs both engines.

The engine templates ship inside the wheel (``analysis.lammps_inputs``): this builds the
wheel, installs it (not editable, with its dependencies) into a new venv outside the
source tree and runs one LAMMPS and one LIGGGHTS case with its ``alphatilde`` script.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.install


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The ``alphatilde`` script of a fresh venv holding the built wheel."""
    tmp = tmp_path_factory.mktemp("install")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "-q",
            "-w",
            str(tmp / "dist"),
            str(ROOT),
        ],
        check=True,
    )
    (wheel,) = (tmp / "dist").glob("alphatilde-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "analysis/lammps_inputs/lammps/steady_state.in.j2" in names
    assert "analysis/lammps_inputs/lammps/mdr_chain.in.j2" in names
    assert "analysis/lammps_inputs/liggghts/steady_state.in.j2" in names
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run(
        [str(venv / "bin" / "python"), "-m", "pip", "install", "-q", str(wheel)], check=True
    )
    return venv / "bin" / "alphatilde"


@pytest.mark.parametrize("engine", ["lammps", "liggghts"])
def test_non_editable_install_runs_the_engine(installed, engine, tmp_path):
    if engine == "liggghts" and shutil.which("liggghts") is None and not os.environ.get("CI"):
        pytest.skip("LIGGGHTS is not installed; apt-get update && apt-get install -y liggghts")
    argv = [str(installed), "simulate", "--engine", engine, "--strain", "0.05"]
    argv += ["--t-cold", "300", "--t-hot", "340", "--particles", "4", "--json"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, env=env, check=True)
    result = json.loads(out.stdout)
    assert result["converged"] is True
    assert result["engine"] == engine
    # the installed package, not the source tree, ran the case
    where = subprocess.run(
        [str(installed.parent / "python"), "-c", "import analysis; print(analysis.__file__)"],
        cwd=tmp_path, capture_output=True, text=True, env=env, check=True,
    ).stdout  # fmt: skip
    assert str(ROOT) not in where
