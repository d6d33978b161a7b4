"""One contract, every registered engine: real runs against the exact steady state.

Each test runs for every engine of ``analysis.dem.engines.REGISTRY`` (an engine that is
not installed is skipped with its install command, except under CI where that fails).
The reference is the PMA chain under the engine's own conductance law.
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time

import jinja2
import numpy as np
import pytest
from processes import processes_in

from analysis.dem.api import check_case, parse_case, run_case, simulate, write_case
from analysis.dem.case import HEATING_PATHS, DEMCase, Laws, Loads, PackingBed, RunControl
from analysis.dem.engines import ENGINES, REGISTRY
from analysis.dem.engines.base import CASE_FILE, OUTPUT_KEEP_BYTES, common_values, render
from analysis.dem.errors import EngineFailedError, EngineNotFoundError, UnconvergedError
from analysis.dem.numerics import choose_numerics
from analysis.dem.output import read_result
from analysis.dem.reference import reference
from analysis.dem.result import lattice_view
from analysis.geometry.generate import PackingSpec, generate_packing
from analysis.geometry.io import read_data, write_data
from analysis.geometry.lattice import SimpleCubic
from analysis.materials import STAINLESS_304, get_material
from analysis.models.network import solve_network
from analysis.models.sticking import tangent_response
from analysis.validation import ParameterError

pytestmark = pytest.mark.engine

R_REF = 1e-3
T_COLD = 300.0
PAPER_CASES = [(0.005, 40.0), (0.005, 1000.0), (0.05, 40.0), (0.05, 1000.0)]


@pytest.fixture(params=ENGINES, scope="module")
def engine(request):
    """Every registered engine that can run here (under CI every one must)."""
    name = request.param
    try:
        REGISTRY[name].find_executable()
    except EngineNotFoundError as exc:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run every engine: {exc}")
        pytest.skip(str(exc))
    return name


def _case(strain, dt, **kw):
    return DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw)


@pytest.fixture(scope="module")
def chain_run(engine, tmp_path_factory):
    case = check_case(_case(0.005, 1000.0), engine)
    workdir = tmp_path_factory.mktemp(f"{engine}_chain")
    return case, workdir, simulate(case, engine, workdir)


def _agree(res, ref, rtol=1e-5, t_tol=1e-3):
    assert abs(res.force_N / ref.force_N - 1.0) <= rtol
    if ref.heat_W != 0.0:
        assert abs(res.heat_W / ref.heat_W - 1.0) <= rtol
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= t_tol
    assert np.max(np.abs(res.positions_m[:, 0] - ref.x_m)) <= 1e-6 * R_REF


@pytest.mark.parametrize(("strain", "dt"), PAPER_CASES)
def test_chain_reaches_the_pma_under_its_own_law(engine, strain, dt, tmp_path):
    case = check_case(_case(strain, dt), engine)
    assert case.conductance == REGISTRY[engine].law
    res = simulate(case, engine, tmp_path)
    assert res.converged
    assert res.engine == engine
    _agree(res, reference(case))
    # both walls carry the same force and heat within the tolerance
    assert abs(res.force_cold_N - res.force_hot_N) <= 1e-6 * res.force_N
    assert abs(res.heat_cold_W - res.heat_hot_W) <= 1e-6 * res.heat_W
    # the test can fail: another law is far off in heat
    other = "liggghts" if case.conductance != "liggghts" else "batchelor-obrien"
    assert abs(res.heat_W / reference(case.with_conductance(other)).heat_W - 1.0) > 0.5


def test_bed_columns_equal_the_chain(engine, chain_run, tmp_path):
    _, _, chain = chain_run
    bed_case = check_case(_case(0.005, 1000.0, columns=(3, 2)), engine)
    bed = simulate(bed_case, engine, tmp_path)
    view = lattice_view(bed_case.lattice_geometry, bed)
    assert len(view["column_force_N"]) == 6
    assert np.max(np.abs(np.array(view["column_force_N"]) / chain.force_N - 1.0)) <= 1e-6
    assert np.max(np.abs(np.array(view["column_heat_W"]) / chain.heat_W - 1.0)) <= 1e-6
    assert view["force_per_column_N"] == pytest.approx(chain.force_N, rel=1e-6)
    assert np.max(np.abs(np.array(view["layer_temperatures_K"]) - chain.temperatures_K)) <= 1e-6
    _agree(bed, reference(bed_case))


def test_touching_lattice_from_a_packing_file(engine, tmp_path):
    """A 3 × 3 bed at pitch 2 R_ref written as a data file: heating closes the lateral
    contacts, lateral motion is locked, and the columns still equal the chain."""
    lattice = SimpleCubic(6, 3, 3, R_REF, 0.01, pitch=2.0 * R_REF)
    path = write_data(lattice.packing(), tmp_path / "bed.data", densities={1: 8000.0})
    bed = PackingBed(read_data(path).packing, str(path), lateral="locked")
    case = check_case(DEMCase(bed, Loads(T_COLD, T_COLD + 500.0)), engine)
    res = simulate(case, engine, tmp_path / "run")
    chain = check_case(DEMCase.lattice(strain=0.01, t_cold=T_COLD, t_hot=T_COLD + 500.0,
                                       n_particles=6), engine)  # fmt: skip
    ref = reference(chain)
    assert res.force_N / 9 == pytest.approx(ref.force_N, rel=1e-5)
    assert res.heat_W / 9 == pytest.approx(ref.heat_W, rel=1e-5)
    assert np.max(np.abs(lattice.layer_mean(res.temperatures_K) - ref.temperatures_K)) <= 1e-3
    # the hot layers have grown into their lateral neighbours
    assert np.max(res.radii_m) > R_REF
    saved = json.loads((tmp_path / "run" / CASE_FILE).read_text())["case"]["bed"]
    assert saved["kind"] == "packing"
    assert saved["lateral"] == "locked"


def test_two_mpi_ranks_match_one(engine, chain_run, tmp_path):
    _, _, one = chain_run
    bed = check_case(_case(0.005, 1000.0, columns=(2, 2)), engine)
    if not REGISTRY[engine].mpi:
        write_case(bed, tmp_path, engine)
        with pytest.raises(ParameterError, match="one process"):
            run_case(tmp_path, np=2)
        return
    two = simulate(bed, engine, tmp_path, np=2)
    assert two.n_ranks == 2
    assert abs(two.force_N / 4 / one.force_N - 1.0) <= 1e-6
    assert abs(two.heat_W / 4 / one.heat_W - 1.0) <= 1e-6
    layers = lattice_view(bed.lattice_geometry, two)["layer_temperatures_K"]
    assert np.max(np.abs(np.array(layers) - one.temperatures_K)) <= 1e-4


def _output_is_bounded(engine, workdir):
    """The screen output and the log hold at most their first and last
    ``OUTPUT_KEEP_BYTES`` and a marker line between, whatever the run's length."""
    files = REGISTRY[engine].files
    assert (workdir / files.screen).exists()
    for path in (workdir / files.screen, workdir / files.log):
        if not path.exists():  # an engine without a log of its own (YADE)
            continue
        text = path.read_text()
        assert len(text.encode()) <= 2 * OUTPUT_KEEP_BYTES + 200, (path, len(text))
        assert text.count("[alphatilde: ") <= 1


@pytest.mark.parametrize("every", [1, 25])
def test_expansion_cadence_does_not_change_the_answer(engine, chain_run, every, tmp_path):
    _, _, every10 = chain_run
    case = check_case(_case(0.005, 1000.0, expansion_every=every), engine)
    other = simulate(case, engine, tmp_path)
    assert abs(other.force_N / every10.force_N - 1.0) <= 1e-6
    assert np.max(np.abs(other.temperatures_K - every10.temperatures_K)) <= 1e-4
    _output_is_bounded(engine, tmp_path)


def test_heat_measures_have_their_own_tolerance(engine, tmp_path):
    """With heat_tolerance 1e-5 beside tolerance 1e-9 the run stops where the force measures
    are below 1e-9 and the heat imbalance is not (the chain's heat settles last: measured
    2.6e-8 to 3.9e-8 at the stop in the three engines), and the result records both."""
    case = check_case(_case(0.005, 40.0, tolerance=1e-9, heat_tolerance=1e-5), engine)
    res = simulate(case, engine, tmp_path)
    info = read_result(tmp_path / REGISTRY[engine].files.result)
    assert (info["tolerance"], info["heat_tolerance"]) == (1e-9, 1e-5)
    assert max(info["force_change"], info["force_imbalance"]) < 1e-9
    assert 1e-9 < max(info["heat_change"], info["heat_imbalance"]) < 1e-5
    one = simulate(check_case(_case(0.005, 40.0, tolerance=1e-9), engine), engine, tmp_path / "one")
    assert one.steps > res.steps
    assert abs(res.force_N / one.force_N - 1.0) < 1e-8


def test_a_terminated_run_stops_its_engine_and_cuts_its_output(engine, tmp_path):
    """SIGTERM to the Python process running a case (snakemake stopping a job, SLURM's time
    limit) while the engine runs: the process exits with 143, no process is left in the
    case directory (the PyPI ``lmp`` is a Python wrapper that starts the binary as its
    child: it used to run on), and the screen output and log are cut to their ends.
    The case: 40 spheres on a quasi-static path of 10⁴ relaxation times, minutes long."""
    case = check_case(
        _case(0.005, 1000.0, n_particles=40, path="quasi-static", ramp_times=1e4, max_steps=10**9),
        engine,
    )
    write_case(case, tmp_path, engine)
    files = REGISTRY[engine].files
    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            f"from analysis.dem.api import run_case; run_case({str(tmp_path)!r})",
        ]
    )
    history, screen = tmp_path / files.history, tmp_path / files.screen
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and child.poll() is None:
        lines = history.read_text().count("\n") if history.exists() else 0
        size = screen.stat().st_size if screen.exists() else 0
        if lines >= 2 and (engine == "yade" or size > 3 * OUTPUT_KEEP_BYTES):
            break
        time.sleep(0.2)
    assert child.poll() is None, "the run ended before it was stopped"
    assert processes_in(tmp_path)  # the engine is running
    child.send_signal(signal.SIGTERM)
    assert child.wait(timeout=60) == 128 + signal.SIGTERM
    assert processes_in(tmp_path) == []
    assert not (tmp_path / files.result).exists()
    _output_is_bounded(engine, tmp_path)


def test_case_directory_reproduces_with_the_plain_executable(engine, chain_run, tmp_path):
    _, workdir, res = chain_run
    files = REGISTRY[engine].files
    for name in (files.input, files.data):
        (tmp_path / name).write_bytes((workdir / name).read_bytes())
    subprocess.run(REGISTRY[engine].command(), cwd=tmp_path, check=True, stdout=subprocess.DEVNULL)
    again = read_result(tmp_path / files.result)
    assert again["steps"] == res.steps
    assert again["force_cold_N"] == pytest.approx(res.force_cold_N, rel=1e-12)


def test_structured_output_and_numerics_recorded(engine, chain_run):
    case, workdir, res = chain_run
    numerics = choose_numerics(case)
    assert res.heat_capacity_scale == pytest.approx(numerics.heat_capacity_scale, rel=1e-12)
    assert res.timestep_s == pytest.approx(numerics.timestep_s, rel=1e-12)
    hist = res.history
    assert (res.steps - hist["step"].iloc[0]) % numerics.window_steps == 0
    assert list(hist["step"]) == sorted(hist["step"])
    assert hist["step"].iloc[-1] == res.steps
    assert hist[["force_change", "heat_imbalance"]].iloc[-1].max() < case.control.tolerance
    d = res.to_dict()
    json.dumps(d)
    assert d["converged"] is True
    assert np.asarray(d["positions_m"]).shape == (10, 3)
    meta = json.loads((workdir / CASE_FILE).read_text())
    assert meta["engine"] == engine
    assert DEMCase.from_dict(meta["case"]).to_dict() == case.to_dict()
    text = (workdir / REGISTRY[engine].files.input).read_text()
    for mark in ("{{ ", " }}", "{%", "%}"):  # nothing of the template's syntax is left
        assert mark not in text


def test_step_limit_raises_and_yields_no_result(engine, tmp_path):
    write_case(_case(0.05, 40.0, max_steps=100), tmp_path, engine)
    with pytest.raises(UnconvergedError, match="did not converge within"):
        run_case(tmp_path)
    files = REGISTRY[engine].files
    assert not (tmp_path / files.atoms).exists()
    assert read_result(tmp_path / files.result)["converged"] is False
    with pytest.raises(UnconvergedError):
        parse_case(tmp_path)


def test_excessive_strain_loses_atoms(engine, tmp_path):
    write_case(_case(0.8, 40.0), tmp_path, engine)
    with pytest.raises(EngineFailedError, match="Lost atoms"):
        run_case(tmp_path)
    assert not (tmp_path / REGISTRY[engine].files.result).exists()


def test_missing_executable_says_how_to_install(engine, tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    for var in ("ALPHATILDE_LMP", "ALPHATILDE_LIGGGHTS", "ALPHATILDE_YADE"):
        monkeypatch.setenv(var, str(tmp_path / "missing"))
    with pytest.raises(EngineNotFoundError, match="install"):
        simulate(_case(0.05, 40.0), engine, tmp_path / "case")


def test_input_values_must_be_typed(engine):
    """A NaN or a string in the numerics never reaches an input; templates are strict."""
    case = check_case(_case(0.05, 40.0), engine)
    numerics = choose_numerics(case)
    eng = REGISTRY[engine]
    broken = dataclasses.replace(numerics, heat_capacity_J_kgK=float("nan"))
    with pytest.raises(ParameterError, match="finite"):
        eng.template_values(case, broken)
    injected = dataclasses.replace(numerics, window_steps="10\nshell rm -rf /")
    with pytest.raises(ParameterError, match="integers"):
        common_values(case, injected, eng.files)
    with pytest.raises(jinja2.UndefinedError):
        render(eng.dialect, eng.template)


def test_tabulated_thermal_strain_reaches_the_pma(engine, tmp_path):
    """The engines render the one R(T) law with a tabulated thermal strain (304ss-alpha-t):
    the PMA under the same law is met to the tolerance, and the table matters (+15 % F)."""
    material = get_material("304ss-alpha-t")
    case = check_case(_case(0.005, 1000.0, material=material), engine)
    res = simulate(case, engine, tmp_path)
    _agree(res, reference(case), rtol=1e-6)
    constant = reference(check_case(_case(0.005, 1000.0), engine))
    assert res.force_N / constant.force_N - 1.0 > 0.1


def test_temperature_dependent_moduli_are_refused(engine):
    with pytest.raises(ParameterError, match="carried by the PMA and the network solver only"):
        check_case(_case(0.005, 1000.0, material=get_material("304ss-t")), engine)


def test_friction_meets_the_sticking_limit_or_is_refused(engine, tmp_path):
    """μ = 0.3 on the generated n = 30 seed 1 bed (1 MPa) heated uniformly by 0.01 K at its
    gap: on every heating path the engine keeps the tangential history on, no contact slides
    and the run ends at the sticking limit's (∂σ/∂T)_L (measured 7.9e-5 from it in LAMMPS,
    both paths, and LIGGGHTS, sudden: the increment's curvature; LIGGGHTS's staircase, which
    erased the wall contacts' history, ended 2.3 % above LAMMPS at 1 K); on the other paths, and in an
    engine without friction, the case is refused before any file."""
    packing = generate_packing(PackingSpec(n=30, seed=1, stress=1e6)).packing
    state = solve_network(packing, STAINLESS_304, T_COLD, T_COLD, t_ref=T_COLD)
    limit = tangent_response(packing, state, STAINLESS_304, sticking=True)
    dt = 0.01
    spec = REGISTRY[engine]
    laws = Laws(STAINLESS_304, "same", spec.law, 0.3)
    for path in HEATING_PATHS:
        loads = Loads(T_COLD + dt, T_COLD + dt, t_ref=T_COLD, path=path)
        case = DEMCase(PackingBed(packing), loads, laws, RunControl(1e-9, max_steps=3_000_000))
        workdir = tmp_path / path
        if not (spec.friction and path in spec.friction_paths):
            with pytest.raises(ParameterError, match=r"friction 0\.3"):
                simulate(case, engine, workdir)
            assert not workdir.exists()
            continue
        result = simulate(case, engine, workdir)
        coefficient = (result.force_N - state.force_N) / packing.cross_section / dt
        assert coefficient == pytest.approx(limit.thermal_stress_coefficient_Pa_per_K, rel=3e-4)
