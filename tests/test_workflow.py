"""The Snakemake pipeline, run for real on config/test.yaml with both DEM engines."""

import importlib.util
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake.utils import validate

from analysis.config import config_schema, write_config_schema
from analysis.dem.engines import REGISTRY
from analysis.geometry.io import read_data
from analysis.materials import get_material
from analysis.models.alpha_tilde import alpha_tilde_eq22
from analysis.models.network import solve_network
from analysis.models.solve import solve_model
from analysis.models.validity import network_validity
from analysis.report.figures import FIGURES

pytestmark = pytest.mark.workflow

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / "config" / "test.yaml"
TABLES = (
    "model_curves",
    "ratio_map",
    "displacement_profiles",
    "alpha_tilde",
    "readings_sensitivity",
    "claims",
    "claims_by_readings",
    "claims_tdep",
    "material_effect",
    "normal_law_effect",
    "dem_cases",
    "dem_particles",
    "validation",
    "cross_engine",
    "random_packings",
    "effective_properties",
    "rearrangements",
    "claims_random",
    "friction_effect",
)


def snakemake_cmd(workdir: Path, *args: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(SNAKEFILE),
        "--directory",
        str(workdir),
        *args,
    ]


def snakemake(workdir: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        snakemake_cmd(workdir, *args),
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def run_ok(workdir: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    proc = snakemake(workdir, *args, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    return proc


def test_config_defaults_are_the_default_config(tmp_path):
    """config/config.yaml spells out the schema defaults (runs from anywhere agree), with
    the engines, their laws and the materials filled in from the package."""
    schema = write_config_schema(SCHEMA, tmp_path / "schema.yaml")
    filled: dict = {}
    validate(filled, str(schema))
    assert filled == yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    test = yaml.safe_load(TEST_CONFIG.read_text())
    validate(test, str(schema))
    assert test["dem"]["engines"] == [n for n, e in REGISTRY.items() if e.in_default_pipeline]
    filled_schema = config_schema(SCHEMA)
    laws = filled_schema["properties"]["dem"]["properties"]["conductance"]["properties"]
    assert {name: law["default"] for name, law in laws.items()} == {
        name: engine.law for name, engine in REGISTRY.items()
    }


def _walk(schema: dict, path: str):
    yield path, schema
    for name, sub in schema.get("properties", {}).items():
        yield from _walk(sub, f"{path}.{name}")
    if "items" in schema:
        yield from _walk(schema["items"], f"{path}[]")
    for i, sub in enumerate(schema.get("prefixItems", [])):
        yield from _walk(sub, f"{path}[{i}]")


def test_schema_documents_every_key():
    schema = config_schema(SCHEMA)
    for path, node in _walk(schema, "config"):
        assert node.get("description"), path
        assert "type" in node, path
        kind = node["type"]
        if kind == "object":
            assert node.get("additionalProperties") is False, path
        if kind in ("number", "integer"):
            assert {"minimum", "exclusiveMinimum"} & set(node), path
            assert {"maximum", "exclusiveMaximum"} & set(node), path
        if kind == "string":
            assert node.get("enum"), path
        if kind == "array":
            assert "minItems" in node, path
            assert "maxItems" in node, path
        is_item = path.endswith("]")
        if path != "config" and not is_item:
            assert "default" in node, path


@pytest.mark.parametrize(
    ("config", "key"),
    [
        ({"foo": 1}, "'foo' was unexpected"),
        ({"dem": {"tolerence": 1e-6}}, "'tolerence' was unexpected"),
        ({"dem": {"strains": [0.01, 1.5]}}, "['dem']['strains'][1]"),
        ({"curves": {"figure_strains": [0.005, 1.5]}}, "['curves']['figure_strains'][1]"),
        ({"t_cold": -20.0}, "['t_cold']"),
        ({"t_ref": -1.0}, "['t_ref']"),
        ({"dem": {"engines": ["gromacs"]}}, "['dem']['engines'][0]"),
        ({"curves": {"strain": {"min": 0.05, "max": 0.01, "n": 5}}}, "curves.strain: min"),
        ({"dem": {"wall": "rigid"}}, "dem (liggghts case eps0.005_dT0): LIGGGHTS walls"),
        ({"random": {"polydispersity": 0.7}}, "['random']['polydispersity']"),
        ({"random": {"sizes": [10]}}, "['random']['sizes'][0]"),
        ({"random": {"thermal_loads": [0.0]}}, "['random']['thermal_loads'][0]"),
        ({"random": {"seeds": []}}, "['random']['seeds']"),
        ({"random": {"stresses": [1e6, 5e9]}}, "random.stresses[1]: stress must lie in ["),
        ({"material": "304ss-t"}, "random: material 304ss-t is temperature-dependent"),
        ({"random": {"dem": {"seeds": [9]}}}, "random.dem.seeds: 9 is not one of random.seeds"),
        (
            {"random": {"dem": {"stress_rtol": 1e-9}}},
            "random.dem.stress_rtol: 1e-09 must be >= 10 x",
        ),
        ({"random": {"dem": {"engines": ["lammps", "fake"]}}}, "['random']['dem']['engines'][1]"),
        ({"random": {"heating_step": 0.0}}, "['random']['heating_step']"),
        ({"random": {"contact_mean": "median"}}, "['random']['contact_mean']"),
        ({"random": {"jamming": "extrapolate"}}, "['random']['jamming']"),
        ({"random": {"tangents": "heated"}}, "['random']['tangents']"),
        ({"random": {"hold": "servo"}}, "['random']['hold']"),
        ({"random": {"hold": "dead-load"}}, "random.hold: dead-load is the network solver's own"),
        ({"random": {"box_expansion": 2e-4}}, "['random']['box_expansion']"),
        ({"random": {"dem": {"heating_step": 0.0}}}, "['random']['dem']['heating_step']"),
        ({"random": {"friction": {"engine": "yade"}}}, "['random']['friction']['engine']"),
        ({"random": {"friction": {"path": "slow"}}}, "['random']['friction']['path']"),
        (
            {"random": {"friction": {"engine": "liggghts"}}},
            "random.friction.path: quasi-static is not a path liggghts follows with friction",
        ),
        (
            {"random": {"dem": {"thermal_loads": [500.0]}}},
            "random.dem.thermal_loads: 500.0 is not one of random.thermal_loads",
        ),
    ],
)
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path: Path, config, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    proc = snakemake(tmp_path, "--cores", "1", "--configfile", str(TEST_CONFIG), str(bad))
    assert proc.returncode != 0
    out = proc.stdout + proc.stderr
    assert key in out, out[-3000:]
    assert not (tmp_path / "results").exists()


def test_random_config_error_is_one_line_on_stderr(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"random": {"stresses": [1e6, 5e9]}}))
    proc = snakemake(tmp_path, "--cores", "1", "--configfile", str(TEST_CONFIG), str(bad))
    assert proc.returncode != 0
    lines = [ln for ln in proc.stderr.splitlines() if "random.stresses[1]" in ln]
    assert len(lines) == 1, proc.stderr[-3000:]
    assert "Pa (1e-7 to 1e-2 E*), got 5000000000.0" in lines[0]
    assert not (tmp_path / "results").exists()


def test_missing_engine_stops_before_any_job(tmp_path: Path, monkeypatch):
    monkeypatch.setenv("ALPHATILDE_LIGGGHTS", str(tmp_path / "no-liggghts"))
    proc = snakemake(tmp_path, "--cores", "1", "--configfile", str(TEST_CONFIG))
    assert proc.returncode != 0
    out = proc.stdout + proc.stderr
    assert "dem.engines: liggghts cannot run here" in out, out[-3000:]
    assert "apt-get install -y liggghts" in out
    assert not (tmp_path / "results").exists()


def test_lint_and_format_are_clean():
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "in a good condition" in proc.stdout + proc.stderr
    fmt = subprocess.run(
        ["snakefmt", "--check", "Snakefile", "workflow/rules"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert fmt.returncode == 0, fmt.stdout + fmt.stderr


@pytest.mark.skipif(
    importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
    reason="optional extra alphatilde[slurm] not installed",
)
def test_slurm_profile_resolves_the_dag(tmp_path: Path):
    proc = snakemake(
        tmp_path,
        "-n",
        "--profile",
        str(ROOT / "profiles" / "slurm"),
        "--configfile",
        str(TEST_CONFIG),
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    assert "rule dem_batch:" in out
    assert "Group job" not in out  # the DEM cases are batched, not grouped


def test_study_config_is_sized_for_the_slurm_profile(tmp_path: Path):
    """config/study.yaml resolves under the SLURM profile; its random jobs ask for the wall
    time of their estimate (above the profile's 30 min default for the large beds)."""
    proc = snakemake(
        tmp_path, "-n", "--profile", str(ROOT / "profiles" / "slurm"),
        "--configfile", str(ROOT / "config" / "study.yaml"),
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    blocks = {b.split(":")[0]: b for b in out.split("rule ")[1:]}
    assert "random_dem" in blocks
    assert "random_properties" in blocks
    runtimes = [int(m) for m in re.findall(r"runtime=([0-9]+)", out)]
    assert max(runtimes) > 30
    assert out.count("rule random_dem:") == 4  # 2 seeds of n = 500 x 2 engines
    assert out.count("rule random_friction:") == 5  # 5 seeds of n = 100


@pytest.fixture(scope="module")
def full_run(tmp_path_factory) -> Path:
    """One uninterrupted end-to-end run of the test config (both engines)."""
    workdir = tmp_path_factory.mktemp("full")
    start = time.perf_counter()
    run_ok(workdir, "--cores", "2", "--configfile", str(TEST_CONFIG))
    (workdir / "elapsed_s").write_text(f"{time.perf_counter() - start:.1f}")
    return workdir


def tables(workdir: Path) -> dict[str, pd.DataFrame]:
    return {n: pd.read_csv(workdir / "results" / "tables" / f"{n}.csv") for n in TABLES}


def test_every_figure_and_table_is_produced(full_run: Path):
    for name in FIGURES:
        for ext in ("png", "svg"):
            path = full_run / "results" / "figures" / f"{name}.{ext}"
            assert path.stat().st_size > 10_000, path
    for name, table in tables(full_run).items():
        assert len(table) > 0, name
    for log in (full_run / "results" / "logs").rglob("*.log"):
        assert "Traceback" not in log.read_text(), log


def test_model_curves_equal_solve_model(full_run: Path):
    config = yaml.safe_load(TEST_CONFIG.read_text())
    curves = tables(full_run)["model_curves"]
    assert set(curves["model"]) == {"pma", "cma", "icma"}
    assert len(curves) == 3 * (2 * 8 + 2 * 6)
    for row in curves.sample(15, random_state=0).itertuples():
        r = solve_model(
            row.model,
            row.strain,
            row.t_cold_K,
            row.t_hot_K,
            n_particles=config["n_particles"],
            t_ref=300.0,
        )
        assert row.force_N == pytest.approx(r.force_N, rel=1e-15)
        assert row.heat_W == pytest.approx(r.heat_W, rel=1e-15, abs=0.0)


def test_dem_cases_reproduce_the_pma(full_run: Path):
    t = tables(full_run)
    cases, validation = t["dem_cases"], t["validation"]
    assert sorted(set(cases["engine"])) == ["lammps", "liggghts"]
    assert len(cases) == 2 * 4
    assert cases["converged"].all()
    assert set(cases.groupby("engine")["conductance"].first()) == {"batchelor-obrien", "liggghts"}
    assert len(validation) == len(cases)
    for column in ("err_force", "err_temperature", "err_position"):
        assert validation[column].max() < 1e-4, column
    heated = validation[validation["delta_T_K"] > 0]
    assert heated["err_heat"].max() < 1e-4
    assert validation[validation["delta_T_K"] == 0]["err_heat"].isna().all()
    # the CMA overlay of Figs 2/3 is the CMA at the DEM loads
    row = validation.iloc[0]
    cma = solve_model("cma", row.strain, 300.0, 300.0 + row.delta_T_K, n_particles=5)
    assert row.force_cma_N == pytest.approx(cma.force_N, rel=1e-12)
    particles = t["dem_particles"]
    assert len(particles) == len(cases) * 5
    profile = particles[(particles["engine"] == "lammps") & (particles["case"] == "eps0.05_dT1000")]
    assert (np.diff(profile["displacement_m"]) < 0).all()  # compression grows from x = 0


def test_cross_engine_table_explains_the_engines_by_their_laws(full_run: Path):
    cross = tables(full_run)["cross_engine"]
    assert len(cross) == 4
    for engine in ("lammps", "liggghts"):
        assert cross[f"{engine}_force_vs_pma"].abs().max() < 1e-5
    heated = cross[cross["delta_T_K"] > 0]
    assert heated["liggghts_heat_ratio"].between(2.4, 2.51).all()  # ≈ √(2π): the area law
    assert cross["liggghts_force_ratio_unexplained"].abs().max() < 1e-5
    assert heated["liggghts_heat_ratio_unexplained"].abs().max() < 1e-5


def test_claims_table(full_run: Path):
    t = tables(full_run)
    claims = t["claims"].set_index("claim")
    assert claims.loc["eq26_to_eq16", "holds"]
    assert claims.loc["eq26_to_eq16", "found"] < 1e-12
    assert claims.loc["eq22_vs_eq23", "found"] < 0.01
    assert claims["holds"].dtype == bool
    by = t["claims_by_readings"]
    assert set(by["claim"]) == set(claims.index)
    assert (by[by["reading"] == "default"].set_index("claim")["found"] == claims["found"]).all()
    markdown = (full_run / "results" / "tables" / "claims_by_readings.md").read_text()
    assert markdown.startswith("| claim | default |")


def test_random_packings_table(full_run: Path):
    """One row per generated packing (n, seed, σ), with the φ, Z and rattlers its
    effective-properties rows carry and a contact-force distribution that integrates to 1."""
    config = yaml.safe_load(TEST_CONFIG.read_text())["random"]
    packings = tables(full_run)["random_packings"]
    assert len(packings) == len(config["sizes"]) * len(config["seeds"]) * len(config["stresses"])
    assert (packings["stress_Pa"] / packings["wall_stress_Pa"] - 1).abs().max() < 1e-6
    pdf = packings.filter(like="pdf_f").to_numpy()
    assert pdf.shape[1] == 16
    assert np.allclose(pdf.sum(axis=1) * 0.25, 1.0)
    props = tables(full_run)["effective_properties"]
    rnd = props[(props["packing"] == "random") & (props["method"] == "network")]
    keys = ["n", "seed", "stress_Pa"]
    both = rnd.merge(packings, on=keys, suffixes=("", "_packing"))
    assert len(both) == len(rnd)
    for column in ("coordination", "packing_fraction", "rattler_fraction"):
        assert (both[column] == both[f"{column}_packing"]).all(), column


def test_effective_properties_table(full_run: Path):
    """The random beds and the chain through the network solver: every state measured,
    finite and physical, the chain's α̃ equal to Eq 22 (the calibration)."""
    config = yaml.safe_load(TEST_CONFIG.read_text())["random"]
    everything = tables(full_run)["effective_properties"]
    t = everything[everything["method"] == "network"]
    columns = (
        "packing", "seed", "n", "stress_Pa", "temperature_K", "beta_per_K",
        "alpha_tilde_per_K", "alpha_tilde_eq22_per_K", "thermal_stress_coefficient_Pa_per_K",
        "stiffness_Pa", "conductivity_W_per_mK", "tangent_temperature_K", "heating_step_K",
        "coordination", "packing_fraction",
        "rattler_fraction", "contact_changes", "method",
    )  # fmt: skip
    for column in columns:
        assert column in t.columns, column
    assert set(everything["method"]) == {"network", "lammps", "liggghts"}
    assert everything["error"].isna().all(), everything["error"].dropna().tolist()
    states = len(config["stresses"]) * len(config.get("thermal_loads", [40.0]))
    sc, rnd = t[t["packing"] == "sc"], t[t["packing"] == "random"]
    assert len(sc) == states
    assert len(rnd) == states * len(config["sizes"]) * len(config["seeds"])
    assert sorted(set(rnd["seed"])) == config["seeds"]
    measured = [c for c in columns if c not in ("packing", "seed", "method")]
    assert np.isfinite(t[measured].to_numpy(dtype=float)).all()
    assert (everything["tangent_temperature_K"] == everything["t_ref_K"]).all()  # the default
    step = config.get("heating_step", 50.0)
    dem_step = config.get("dem", {}).get("heating_step") or step
    assert (t["heating_step_K"] == step).all()
    assert (everything["stress_hold"] == config.get("hold", "search")).all()
    assert (everything.loc[everything["method"] != "network", "heating_step_K"] == dem_step).all()
    boxed = everything["packing"] == "random"
    assert (everything.loc[boxed, "box_expansion_per_K"] == config.get("box_expansion", 0.0)).all()
    assert everything.loc[~boxed, "box_expansion_per_K"].isna().all()  # the chain has no box
    lateral = everything.loc[boxed, ["lateral_stress_ratio_ref", "lateral_stress_ratio"]]
    assert ((lateral > 0.0) & (lateral < 3.0)).all().all(), lateral.describe()
    assert everything.loc[~boxed, "lateral_stress_ratio"].isna().all()
    m = get_material("304ss")
    for row in t.itertuples():
        eq22 = alpha_tilde_eq22(
            row.stress_Pa, row.temperature_K, 300.0, m.expansion,
            2 * m.youngs_modulus / (1 - m.poisson_ratio**2),
            np.pi / 6 * (1 - (6 * row.stress_Pa * (1 - m.poisson_ratio**2) / (2 * m.youngs_modulus)) ** (2 / 3)),
        )  # fmt: skip
        assert row.alpha_tilde_eq22_per_K == pytest.approx(float(eq22), rel=1e-12)
    assert (sc["alpha_tilde_per_K"] / sc["alpha_tilde_eq22_per_K"] - 1).abs().max() <= 1e-6
    assert (sc["coordination"] == 6.0).all()
    # a chain at constant σ grows with its grains: β within 2 % of α (1.0009 α at 1 MPa)
    assert (sc["beta_per_K"] / sc["expansion_per_K"]).between(1.0, 1.02).all()
    assert (rnd["beta_per_K"] > 0).all()
    assert (rnd["alpha_tilde_per_K"] > 0).all()
    assert (rnd["alpha_tilde_per_K"] / rnd["expansion_per_K"]).between(0.3, 0.9).all()
    assert (t["stiffness_Pa"] > 0).all()
    assert (t["conductivity_W_per_mK"] > 0).all()
    assert (t["thermal_stress_coefficient_Pa_per_K"] > 0).all()
    assert rnd["coordination"].between(4.0, 7.0).all()
    assert rnd["packing_fraction"].between(0.5, 0.7).all()
    assert rnd["rattler_fraction"].between(0.0, 0.5).all()
    # stiffer and more conductive with σ, for the chain and on every random seed
    for _, rows in t.groupby(["packing", "seed"], dropna=False):
        rows = rows.sort_values("stress_Pa")
        assert (np.diff(rows["stiffness_Pa"]) > 0).all()
        assert (np.diff(rows["conductivity_W_per_mK"]) > 0).all()
    # rearranged states are named (the chain never rearranges)
    assert set(t["rearranged"]) <= {True, False}
    assert (t["constant_stress_changes"] >= 0).all()
    assert not sc["rearranged"].any()
    assert (sc["constant_stress_changes"] == 0).all()
    # where the numbers hold: the validity block of every state, recomputed for one row
    assert set(t["elastic"]) <= {True, False}
    assert (t["max_pressure_to_yield_ratio"] > 0).all()
    assert (t["elastic"] == (t["max_pressure_to_yield_ratio"] < 1.0)).all()
    first = rnd.iloc[0]
    path = (
        full_run
        / "results"
        / "random"
        / f"n{int(first.n)}_seed{int(first.seed)}"
        / f"sigma{first.stress_Pa:g}.data"
    )
    bed = read_data(path).packing
    state = solve_network(bed, m, 300.0, 300.0)
    block = network_validity(state, bed, m)
    assert first.max_pressure_to_yield_ratio == pytest.approx(
        block["max_pressure_to_yield_ratio"], rel=1e-9
    )
    # affine EMT beside the measured moduli (random rows only): stiffer than measured
    assert (rnd["stiffness_emt_Pa"] > rnd["stiffness_Pa"]).all()
    assert (rnd["conductivity_emt_W_per_mK"] > 0).all()
    assert sc["stiffness_emt_Pa"].isna().all()
    for n in config["sizes"]:
        for seed in config["seeds"]:
            for s in config["stresses"]:
                assert (
                    full_run / "results" / "random" / f"n{n}_seed{seed}" / f"sigma{s:g}.data"
                ).exists()


def test_rearrangements_table_counts_every_path(full_run: Path):
    """One row per (method, n, σ, T, path) of the random beds: every seed's state counted
    once, reached or failed; none of the test config's 40 K states rearranged."""
    config = yaml.safe_load(TEST_CONFIG.read_text())["random"]
    t = tables(full_run)["rearrangements"]
    network = t[t["method"] == "network"]
    assert len(network) == len(config["stresses"]) * len(config.get("thermal_loads", [40.0]))
    assert (network["states"] == len(config["seeds"])).all()
    assert (t["reached"] + t["failed"] == t["states"]).all()
    assert (t["rearranged"] == 0).all()
    assert (t["shortened"] == 0).all()
    assert (t["collapsed"] == 0).all()
    assert ((t["lateral_stress_ratio_mean"] > 0.0) & (t["lateral_stress_ratio_mean"] < 3.0)).all()


def test_dem_rows_equal_the_network_rows(full_run: Path):
    """random.dem (defaults: n = 30, seed 1, 1 MPa) in LAMMPS and LIGGGHTS: every steady
    state of the measurement run in the engine, each row within 1e-4 of the network
    solver's (LAMMPS's row beside the network row itself, both Batchelor–O'Brien), every
    case directory kept with its input."""
    t = tables(full_run)["effective_properties"]
    dem = t[t["method"] != "network"]
    assert sorted(dem["method"]) == ["lammps", "liggghts"]
    assert (dem["seed"] == 1).all()
    assert (dem["stress_Pa"] == 1e6).all()
    assert (dem["network_deviation"] > 0).all()
    assert (dem["network_deviation"] <= 1e-4).all(), dem["network_deviation"].tolist()
    assert dict(zip(dem["method"], dem["conductance_law"], strict=True)) == {
        "lammps": "batchelor-obrien",
        "liggghts": "liggghts",
    }
    lammps = dem[dem["method"] == "lammps"].iloc[0]
    net = t[(t["method"] == "network") & (t["seed"] == 1) & (t["stress_Pa"] == 1e6)].iloc[0]
    assert lammps["heating_step_K"] == net["heating_step_K"]  # the same path: comparable
    for column in ("beta_per_K", "stiffness_Pa", "conductivity_W_per_mK", "coordination"):
        assert lammps[column] == pytest.approx(net[column], rel=1e-4), column
    for engine in ("lammps", "liggghts"):
        record = json.loads((full_run / "results/random/n30_seed1" / f"{engine}.json").read_text())
        (state,) = record["cases"]
        cases = record["cases"][state]
        assert len(cases) >= 6  # T_ref, three tangents, at least two at T
        for case in cases:
            assert (
                full_run
                / "results/random/n30_seed1"
                / engine
                / state
                / case["workdir"]
                / f"in.{engine}"
            ).exists()
    claims = tables(full_run)["claims_random"].set_index("claim")
    for engine in ("lammps", "liggghts"):
        assert claims.loc[f"{engine}_equals_network", "holds"]
        assert claims.loc[f"{engine}_equals_network", "found"] <= 1e-4


def test_claims_random(full_run: Path):
    claims = tables(full_run)["claims_random"].set_index("claim")
    assert claims["holds"].dtype == bool
    assert claims.loc["sc_calibration", "holds"]
    assert claims.loc["sc_calibration", "found"] <= 1e-6
    beta = claims.loc["sc_alpha_tilde_predicts_random_beta"]
    assert np.isfinite(beta["found"])
    assert beta["holds"] == (abs(beta["found"]) <= 0.1)
    assert np.isfinite(claims.loc["random_alpha_tilde_is_eq22", "found"])
    for claim in ("sc_calibration", "sc_alpha_tilde_predicts_random_beta"):
        assert "network solver (σ held by search)" in claims.loc[claim, "judged_on"], claim


def test_friction_study_runs_and_is_judged(full_run: Path):
    """random.friction (defaults: n = 30, seed 1, 1 MPa, μ = 0.3, LAMMPS): a frictionless and
    a frictional row, the frictionless one within 1e-4 of the network solver's states, its
    claims in claims_random.csv, every case directory kept with its input."""
    f = tables(full_run)["friction_effect"]
    assert f["friction"].tolist() == [0.0, 0.3]
    assert (f["method"] == "lammps").all()
    assert f["network_deviation"].iloc[0] <= 1e-4
    assert np.isnan(f["network_deviation"].iloc[1])
    assert f["tangent_beta_ratio"].iloc[0] == 1.0
    assert np.isfinite(f["tangent_beta_ratio"].iloc[1])
    for mu in ("0", "0.3"):
        for state in ("ref", "hot", "squeezed"):
            case = full_run / "results/random/n30_seed1/friction" / f"sigma1e+06_mu{mu}" / state
            assert (case / "in.lammps").exists(), case
    claims = tables(full_run)["claims_random"].set_index("claim")
    assert claims.loc["frictionless_lammps_equals_network", "holds"]
    moved = claims.loc["friction_moves_beta"]
    assert moved["found"] == pytest.approx(f["tangent_beta_ratio"].iloc[1] - 1.0, rel=1e-9)
    assert moved["holds"] == (abs(moved["found"]) > 0.1)
    assert f["sticking_deviation"].iloc[1] <= 1e-2  # 1.5e-3 measured: no contact slides
    assert claims.loc["frictional_lammps_is_sticking_limit", "holds"]
    assert f["sticking_oedometric_beta_ratio"].iloc[1] < f["tangent_beta_ratio"].iloc[1]


def test_same_seed_same_packing_and_rows(full_run: Path, tmp_path: Path):
    """A fresh run of one seed gives byte-identical data files and the same table rows."""
    seed = yaml.safe_load(TEST_CONFIG.read_text())["random"]["seeds"][-1]
    one = tmp_path / "one.yaml"
    only = {"seeds": [seed], "dem": {"engines": []}, "friction": {"enabled": False}}
    one.write_text(yaml.safe_dump({"random": only}))
    target = "results/tables/effective_properties.csv"
    run_ok(tmp_path, "--cores", "2", "--configfile", str(TEST_CONFIG), str(one), "--", target)
    files = sorted((full_run / "results" / "random").glob(f"n*_seed{seed}/sigma*.data"))
    assert files
    for path in files:
        again = tmp_path / path.relative_to(full_run)
        assert again.read_bytes() == path.read_bytes(), path.name
    a = pd.read_csv(full_run / target)
    b = pd.read_csv(tmp_path / target)
    a = a[((a["packing"] == "sc") | (a["seed"] == seed)) & (a["method"] == "network")]
    a = a.reset_index(drop=True)
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_dem_path_alone_decides_the_dem_jobs(full_run: Path, tmp_path: Path):
    """With random.dem.heating_step holding the DEM path, a new random.heating_step re-runs
    the network states and not the DEM jobs (their parameters do not hold it)."""
    random = yaml.safe_load(SCHEMA.read_text())["properties"]["random"]["properties"]
    default = random["heating_step"]["default"]
    moved = tmp_path / "moved.yaml"
    moved.write_text(
        yaml.safe_dump({"random": {"heating_step": default / 2, "dem": {"heating_step": default}}})
    )
    dry = run_ok(full_run, "-n", "--configfile", str(TEST_CONFIG), str(moved))
    assert "rule random_properties:" in dry.stdout
    assert "rule random_dem:" not in dry.stdout


def test_report_has_every_figure_and_table(full_run: Path):
    report = full_run / "report.html"
    run_ok(full_run, "--cores", "1", "--configfile", str(TEST_CONFIG), "--report", str(report))
    html = report.read_text()
    assert report.stat().st_size > 100_000
    for name in (*FIGURES, *TABLES):
        assert name in html, name
    for caption in ("Fig 2", "Fig 8", "DEM vs the exact models", "alternative reading"):
        assert caption in html, caption


def _records(workdir: Path) -> list[Path]:
    return sorted((workdir / "results" / "dem").glob("*/*/record.json"))


def _runs(workdir: Path) -> list[Path]:
    return sorted((workdir / "results" / "dem").glob("*/*/run.json"))


def _complete(path: Path) -> bool:
    try:
        return json.loads(path.read_text())["result"]["converged"] is True
    except (OSError, ValueError, KeyError):
        return False


def _batch_logs(workdir: Path) -> str:
    return "".join(p.read_text() for p in (workdir / "results" / "logs" / "dem").glob("*/*.log"))


def test_interrupted_run_resumes_without_redoing_cases(full_run: Path, tmp_path: Path):
    total = 2 * 4
    log = (tmp_path / "interrupted.log").open("w")
    proc = subprocess.Popen(
        snakemake_cmd(tmp_path, "--cores", "2", "--configfile", str(TEST_CONFIG)),
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    deadline = time.monotonic() + 240
    while len(_records(tmp_path)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)  # a hard kill of snakemake and its running jobs
    proc.wait()
    log.close()
    assert 2 <= len(_records(tmp_path)) < total

    run_ok(tmp_path, "--unlock", "--configfile", str(TEST_CONFIG))
    done = {p: p.stat().st_mtime_ns for p in _records(tmp_path) if _complete(p)}
    runs = {p: p.stat().st_mtime_ns for p in _runs(tmp_path)}
    assert done, "no case completed before the kill"

    rerun = run_ok(tmp_path, "--cores", "2", "--configfile", str(TEST_CONFIG))
    assert "kept (its record holds this case)" in _batch_logs(tmp_path)
    for path, mtime in done.items():
        assert path.stat().st_mtime_ns == mtime, f"{path} was redone"
        run = path.parent / "run.json"
        assert run.stat().st_mtime_ns == runs[run], f"{run}: the engine ran again"
    assert rerun.returncode == 0
    assert len(_records(tmp_path)) == total
    for name in TABLES:
        a = (full_run / "results" / "tables" / f"{name}.csv").read_bytes()
        b = (tmp_path / "results" / "tables" / f"{name}.csv").read_bytes()
        assert a == b, name
    record = json.loads(next(iter(done)).read_text())
    assert record["result"]["converged"]
