"""Seeded polydisperse random packings for the network and DEM tests.

A jittered FCC bed squeezed along x between the walls (radii uniform in ±10 % of R),
periodic in y and z, then relaxed to force balance at T_ref with ``solve_network``, so the
packing is the jammed isothermal state the heating path starts from.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.geometry.io import read_data
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304
from analysis.models.network import solve_network

R = 1e-3

#: The generator's ``PackingSpec(n=30, seed=1, stress=1e6)`` bed, as written on one machine
#: (x86_64, AVX2, numpy 2.4.6, scipy 1.17.1). A seed gives the same packing bit for bit on
#: one machine, but not on every machine: this file's bed has a gap of 6.91143 mm and
#: (∂σ/∂T)_L = 41185 Pa/K, the bed of the same seed generated on an earlier machine had
#: 40351 Pa/K (numpy 2.3.5 and 2.4.6, scipy 1.16.3, 1.17.0 and 1.17.1 all give this file's
#: bed here). Tests that pin numbers of a generated bed read it from this file.
GENERATED_BED = Path(__file__).parent / "data" / "generated_n30_seed1_1MPa.data"
#: ``PackingSpec(n=100, seed=3, stress=1e6)`` as written on one machine (x86_64, AVX2):
#: heated at 1 MPa from 300 to 350 K it collapses (docs/assumptions.md RB8).
COLLAPSING_BED = Path(__file__).parent / "data" / "generated_n100_seed3_1MPa.data"


def generated_bed() -> Packing:
    """The stored n = 30, seed 1, 1 MPa generated bed (``GENERATED_BED``)."""
    return read_data(GENERATED_BED).packing


def jittered_fcc(
    seed: int, cells: tuple[int, int, int] = (3, 3, 3), squeeze: float = 0.03
) -> Packing:
    """4 · Πcells spheres on an FCC lattice of pitch 2√2 R, jittered by 0.05 R, x squeezed by
    ``squeeze``, radii R (1 ± 0.1) uniform; walls at the squeezed x bounds."""
    rng = np.random.default_rng(seed)
    a = 2 * np.sqrt(2) * R
    base = np.array([[0, 0, 0], [0, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 0.5, 0]])
    grid = np.array(np.meshgrid(*[np.arange(c) for c in cells], indexing="ij")).reshape(3, -1).T
    pos = ((grid[:, None, :] + base[None]) * a).reshape(-1, 3) + a / 4
    pos += rng.normal(0, 0.05 * R, pos.shape)
    pos[:, 0] *= 1 - squeeze
    gap = cells[0] * a * (1 - squeeze)
    pos[:, 0] = np.clip(pos[:, 0], 0.3 * R, gap - 0.3 * R)
    n = pos.shape[0]
    return Packing(
        pos,
        R * rng.uniform(0.9, 1.1, n),
        np.ones(n, int),
        (0, 0, 0),
        (gap, cells[1] * a, cells[2] * a),
    )


def jammed_bed(seed: int, law: str = "batchelor-obrien", t_ref: float = 300.0) -> Packing:
    """``jittered_fcc(seed)`` relaxed to force balance at ``t_ref`` (304SS, ``same`` walls)."""
    p = jittered_fcc(seed)
    relaxed = solve_network(p, STAINLESS_304, t_ref, t_ref, conductance_law=law)
    return p.with_positions(relaxed.positions_m)
