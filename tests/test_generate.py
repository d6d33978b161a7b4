"""Random consolidated packings: reproducibility, force balance, targets, bounds, statistics."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.geometry import generate
from analysis.geometry.generate import (
    GeneratedPacking,
    PackingSpec,
    generate_packing,
    packing_statistics,
    write_packing,
)
from analysis.geometry.io import read_data
from analysis.linalg import pcg
from analysis.report.random_beds import PACKING_COLUMNS, force_bin_columns, packing_table
from analysis.validation import ParameterError

N = 30  # small beds keep the tests to seconds; the statistics of n = 10²–10⁴ are in the docs


@pytest.fixture(scope="module")
def bed() -> GeneratedPacking:
    return generate_packing(PackingSpec(n=N, seed=1, stress=1e6))


@pytest.fixture(scope="module")
def strained() -> GeneratedPacking:
    """A bidisperse bed (r = 1.4) at a strain target: both options in one generation."""
    return generate_packing(PackingSpec(n=N, seed=2, strain=2e-3, size_ratio=1.4))


def test_same_seed_same_file_bit_for_bit(bed, tmp_path):
    again = generate_packing(PackingSpec(n=N, seed=1, stress=1e6))
    a = write_packing(bed, tmp_path / "a.data").read_bytes()
    b = write_packing(again, tmp_path / "b.data").read_bytes()
    assert a == b


@pytest.fixture(scope="module")
def skipped() -> GeneratedPacking:
    """``bed``'s request without the jamming gap."""
    return generate_packing(PackingSpec(n=N, seed=1, stress=1e6, jamming="skip"))


def test_skipping_the_jamming_gap_leaves_the_packing_bit_for_bit(bed, skipped, tmp_path):
    """Under a stress target L_J comes from an unloaded copy: skipping it changes nothing else."""
    a = write_packing(bed, tmp_path / "a.data").read_bytes()
    b = write_packing(skipped, tmp_path / "b.data").read_bytes()
    assert a == b
    assert np.isnan(skipped.jamming_gap)
    assert np.isnan(skipped.strain)
    assert 0.0 < bed.strain < 0.1
    assert skipped.steps[0] < bed.steps[0]
    assert skipped.to_dict()["jamming"] == "skip"


def _failing_at_jamming(monkeypatch, times: float) -> list[float]:
    """Make the first ``times`` settlements at σ_J find no force balance (as an n = 3000
    bed's did: L-BFGS at its iteration limit); returns the stresses settled in order."""
    sigma_j = generate.JAMMING_STRESS_RATIO * PackingSpec(n=N, seed=1, stress=1e6).contact_modulus
    settle, seen, failed = generate._settle, [], []

    def at(m, state, tol, stress=None, rounds=0):
        seen.append(m.stress)
        if math.isclose(m.stress, sigma_j, rel_tol=1e-12) and len(failed) < times:
            failed.append(m.stress)
            raise RuntimeError("no force balance (injected)")
        return settle(m, state, tol, stress, rounds)

    monkeypatch.setattr(generate, "_settle", at)
    return seen


def test_an_unloading_without_force_balance_starts_again_in_two_steps(bed, monkeypatch, tmp_path):
    """The failed unloading worked on a copy and the second starts from the loaded bed
    again: the returned bed is the same bit for bit, and the two-step unloading's L_J is the
    one-step one's (n = 30 seed 1: 1.0·10⁻¹¹ apart)."""
    seen = _failing_at_jamming(monkeypatch, 1)
    starts, continued = [], generate._continue

    def continue_(m, state, stresses, tol, last_tol):
        starts.append((state.x.copy(), state.gap))
        return continued(m, state, stresses, tol, last_tol)

    monkeypatch.setattr(generate, "_continue", continue_)
    again = generate_packing(PackingSpec(n=N, seed=1, stress=1e6))
    (x1, gap1), (x2, gap2) = starts[-2:]  # the two unloadings
    assert np.array_equal(x1, x2)
    assert np.array_equal(x1, again.packing.positions)
    assert gap1 == gap2 == again.packing.gap
    assert (again.unload_steps, bed.unload_steps) == (2, 1)
    assert again.to_dict()["unload_steps"] == 2
    unloading = seen[-3:]  # σ_J (failed), then √(σ σ_J) and σ_J
    assert unloading[0] == unloading[2] < unloading[1] < 1e6
    a = write_packing(bed, tmp_path / "a.data").read_bytes()
    b = write_packing(again, tmp_path / "b.data").read_bytes()
    assert a == b
    assert again.jamming_gap == pytest.approx(bed.jamming_gap, rel=1e-10)


def test_an_unloading_that_never_balances_is_refused(monkeypatch):
    _failing_at_jamming(monkeypatch, math.inf)
    with pytest.raises(RuntimeError, match=r"no jamming gap: .* in 1, 2, 4, 8 steps"):
        generate_packing(PackingSpec(n=N, seed=1, stress=1e6))


def test_a_consolidation_still_creeping_gets_more_rounds(bed, monkeypatch):
    """With L-BFGS cut to 200 iterations the n = 30 consolidation stops short of its
    hand-over every time and Newton fails after it (as n = 10⁴, seed 4 does at 100 000):
    without further rounds the generation ends there, with ``CONSOLIDATION_ROUNDS`` of them
    it reaches the bed (measured: 1422 L-BFGS iterations, 25 Newton steps, φ to 10⁻¹⁵)."""
    monkeypatch.setattr(generate, "MAX_LBFGS", 200)
    monkeypatch.setattr(generate, "CONSOLIDATION_ROUNDS", 0)
    with pytest.raises(RuntimeError, match=r"no force balance at 1.05e\+06 Pa \(wall wall\)"):
        generate_packing(PackingSpec(n=N, seed=1, stress=1e6))
    monkeypatch.setattr(generate, "CONSOLIDATION_ROUNDS", 50)
    g = generate_packing(PackingSpec(n=N, seed=1, stress=1e6))
    assert g.stats.force_residual <= g.spec.force_tol
    assert g.stats.packing_fraction == pytest.approx(bed.stats.packing_fraction, rel=1e-9)
    assert g.stats.coordination == bed.stats.coordination


def test_a_strain_target_bed_that_unjams_at_a_fixed_gap_is_consolidated_again():
    """n = 30 seed 7 at ε = 2·10⁻³: a fixed-gap step on the way opens the bed (a
    rearrangement leaves no load; before, the generator ended with no contact and divided
    by zero in its statistics). Consolidated at σ_c and unloaded again, the final
    arrangement's L_J gives a jammed bed at the strain. Measured: one re-consolidation,
    σ = 1.31 MPa, Z = 5.50."""
    g = generate_packing(PackingSpec(n=N, seed=7, strain=2e-3))
    assert g.rejams == 1
    assert g.to_dict()["rejams"] == 1
    assert g.strain == pytest.approx(2e-3, rel=1e-9)
    assert g.stats.force_residual <= g.spec.force_tol
    assert g.stats.wall_stress_hot == pytest.approx(g.stats.wall_stress_cold, rel=1e-6)
    assert 1e5 < g.stats.wall_stress < 1e7
    assert g.stats.coordination > 4.0


def test_newton_by_conjugate_gradients_reaches_the_bed_of_the_lu(bed, monkeypatch, tmp_path):
    """The CG route of Newton (above ``CG_UNKNOWNS``; here forced on n = 30) reaches the
    LU route's bed: the same arrangement up to the free translation in y, z (measured
    2.2·10⁻⁵ R̄), L_J within 10⁻⁹ (measured 9·10⁻¹²), in force balance at the stress; and
    the same seed gives the same file bit for bit on this route too."""
    calls = []

    def counted(a, b, rtol):
        calls.append(rtol)
        return pcg(a, b, rtol)

    monkeypatch.setattr(generate, "CG_UNKNOWNS", 0)
    monkeypatch.setattr(generate, "pcg", counted)
    g = generate_packing(PackingSpec(n=N, seed=1, stress=1e6))
    assert calls
    assert max(calls) <= generate.CG_FORCING
    assert g.stats.force_residual <= g.spec.force_tol
    assert g.stats.wall_stress_hot == pytest.approx(1e6, rel=1e-9)
    assert g.jamming_gap == pytest.approx(bed.jamming_gap, rel=1e-9)
    assert g.stats.coordination == bed.stats.coordination
    d = g.packing.positions - bed.packing.positions
    width = g.packing.box_hi[1]
    d[:, 1:] -= width * np.round(d[:, 1:] / width)
    d -= d.mean(axis=0)
    assert np.abs(d).max() < 1e-6 * bed.spec.radius
    again = generate_packing(PackingSpec(n=N, seed=1, stress=1e6))
    a = write_packing(g, tmp_path / "a.data").read_bytes()
    assert write_packing(again, tmp_path / "b.data").read_bytes() == a


def test_force_balance_and_stress_target(bed):
    s = bed.stats
    assert s.force_residual <= bed.spec.force_tol
    assert s.wall_stress_hot == pytest.approx(1e6, rel=1e-9)
    assert s.wall_stress_cold == pytest.approx(1e6, rel=1e-9)


def test_geometry_inside_box_and_walls(bed):
    p = bed.packing
    assert np.all(p.positions >= np.asarray(p.box_lo))
    assert np.all(p.positions <= np.asarray(p.box_hi))
    x = p.positions[:, 0]
    assert np.all(x > 0.0)  # no wall overlap beyond a radius
    assert np.all(x < p.gap)
    r = p.radii_ref
    assert np.all(np.abs(r / 1e-3 - 1.0) <= 0.1)


def test_statistics_sane_and_round_trip(bed, tmp_path):
    s = bed.stats
    # measured (n = 30, seed 1, 1 MPa): see docs/random-packings.md; walls lower phi
    assert 4.5 < s.coordination < 7.0
    assert 0.0 <= s.rattler_fraction < 0.3
    assert 0.45 < s.packing_fraction < 0.66
    assert np.sum(np.asarray(s.force_pdf) * np.diff(s.force_bins)) == pytest.approx(1.0)
    assert 0.0 < bed.strain < 0.05
    read = read_data(write_packing(bed, tmp_path / "p.data")).packing
    assert packing_statistics(read).to_dict() == s.to_dict()


def test_strain_target_is_met_at_the_jamming_gap(strained):
    assert strained.strain == pytest.approx(2e-3, rel=1e-12)
    assert strained.packing.gap == pytest.approx(strained.jamming_gap * (1 - 2e-3), rel=1e-14)
    assert strained.stats.force_residual <= strained.spec.force_tol
    # compressed beyond jamming: both walls carry the same (positive) load
    s = strained.stats
    assert s.wall_stress > 0.0
    assert s.wall_stress_cold == pytest.approx(s.wall_stress_hot, rel=1e-8)


def test_bidisperse_radii(strained):
    r = strained.packing.radii_ref
    r_small = 2e-3 / 2.4
    large = r > 1.2 * r_small  # species spread ±10 %: 1.1 r_s < 0.9 × 1.4 r_s
    assert np.count_nonzero(large) == N // 2
    assert np.all(np.abs(r[large] / (1.4 * r_small) - 1) <= 0.1)
    assert np.all(np.abs(r[~large] / r_small - 1) <= 0.1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n": 10, "stress": 1e6}, "n must"),
        ({"n": 100, "seed": -1, "stress": 1e6}, "seed"),
        ({"n": 100, "stress": 1e6, "strain": 0.01}, "exactly one"),
        ({"n": 100}, "exactly one"),
        ({"n": 100, "stress": 1.0}, "stress must lie"),
        ({"n": 100, "strain": 0.5}, "strain must lie"),
        ({"n": 100, "stress": 1e6, "polydispersity": 0.6}, "polydispersity"),
        ({"n": 100, "stress": 1e6, "size_ratio": 0.9}, "size_ratio"),
        ({"n": 100, "stress": 1e6, "aspect": 20.0}, "aspect"),
        ({"n": 100, "stress": 1e6, "force_tol": 1.0}, "force_tol"),
        ({"n": 100, "stress": 1e6, "radius": -1.0}, "radius"),
        ({"n": 100, "stress": 1e6, "jamming": "extrapolate"}, "jamming must be one of"),
        ({"n": 100, "strain": 0.01, "jamming": "skip"}, "strain target needs the jamming gap"),
    ],
)
def test_bad_input_is_refused(kwargs, match):
    kwargs.setdefault("seed", 0)
    with pytest.raises(ParameterError, match=match):
        PackingSpec(**kwargs)


def test_affine_enthalpy_gradient_matches_finite_differences(bed):
    """The L-BFGS variables with the hot wall free are (x L₀/L, y, z, L): their gradient,
    including ∂H/∂L = σA − F_hot − Σ F_x x/L, equals central differences of H."""
    from analysis.geometry.generate import _Bed, _FlatEnergy, _Minimiser, _State

    p = bed.packing
    b = _Bed(p.radii_ref, bed.spec.contact_modulus)
    m = _Minimiser(b, "wall", 2e6, 1e-3)  # off balance: the wall has a net force
    s = _State(p.positions.copy(), p.gap * 0.9995, float(p.lengths[1]))
    flat = _FlatEnergy(m, s, 1.0, affine=True)
    z = flat.pack(s)
    _, g, _ = flat(z)
    rng = np.random.default_rng(0)
    for k in [*rng.choice(z.size - 1, 5, replace=False), z.size - 1]:
        dz = np.zeros_like(z)
        dz[k] = 1e-7
        fd = (flat(z + dz)[0] - flat(z - dz)[0]) / 2e-7
        assert fd == pytest.approx(g[k], rel=1e-5, abs=1e-6 * np.abs(g).max())
    assert g[-1] != pytest.approx(0.0, abs=1e-3 * np.abs(g).max())


def test_packing_table_has_each_packing_and_its_force_distribution(bed, strained, skipped):
    """One row per packing record (JSON round trip, as the pipeline reads them), sorted by
    n, seed, σ; the P(f/⟨f⟩) columns integrate to 1; records with other bins are refused;
    a packing without the jamming gap has no strain."""
    records = [json.loads(json.dumps({label: g.to_dict()})) for label, g in
               (("1e6", bed), ("strained", strained))]  # fmt: skip
    table = packing_table(reversed(records))
    assert list(table["seed"]) == [1, 2]
    assert list(table["jamming"]) == ["unload", "unload"]
    alone = packing_table([json.loads(json.dumps({"1e6": skipped.to_dict()}))]).iloc[0]
    assert alone["jamming"] == "skip"
    assert np.isnan(alone["strain"])
    assert np.isnan(alone["jamming_gap_m"])
    assert alone["gap_m"] == table.iloc[0]["gap_m"]
    assert list(table.columns[1 : 1 + len(PACKING_COLUMNS)]) == list(PACKING_COLUMNS.values())
    pdf = table[force_bin_columns(bed.stats.force_bins)].to_numpy()
    assert pdf.sum(axis=1) * 0.25 == pytest.approx([1.0, 1.0])
    first = table.iloc[0]
    assert first["coordination"] == bed.stats.coordination
    assert first["stress_Pa"] == 1e6
    assert np.isnan(table.iloc[1]["stress_Pa"])
    assert table.iloc[1]["strain"] == pytest.approx(2e-3)
    other = {"x": {**records[0]["1e6"], "force_bins": [0.0, 1.0, 2.0], "force_pdf": [1.0, 0.0]}}
    with pytest.raises(ValueError, match="force bins differ"):
        packing_table([records[0], other])
