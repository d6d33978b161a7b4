"""Jacobi-preconditioned CG (analysis.linalg): it solves a positive-definite system, and it
reports an indefinite one and an iteration limit instead of returning a wrong step."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.linalg import dot, pcg


def _laplacian(n: int, shift: float) -> sp.csr_matrix:
    """The path graph's Laplacian + shift·I: positive definite for shift > 0, its
    eigenvalues shift + 2 − 2 cos(kπ/n) (k = 0 … n − 1)."""
    main = np.full(n, 2.0)
    main[[0, -1]] = 1.0
    off = -np.ones(n - 1)
    return sp.diags([off, main + shift, off], [-1, 0, 1], format="csr")


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(2, 60),
    shift=st.floats(1e-3, 10.0),
    seed=st.integers(0, 2**31 - 1),
    rtol=st.sampled_from([1e-3, 1e-8, 1e-12]),
)
def test_solves_a_positive_definite_system_to_its_tolerance(n, shift, seed, rtol):
    rng = np.random.default_rng(seed)
    scale = np.diag(rng.uniform(0.1, 10.0, n))  # unequal diagonals: Jacobi matters
    a = sp.csr_matrix(scale @ _laplacian(n, shift).toarray() @ scale)
    b = rng.normal(size=n)
    x, indefinite = pcg(a, b, rtol)
    assert not indefinite
    assert x is not None
    assert np.linalg.norm(a @ x - b) <= rtol * np.linalg.norm(b) * (1.0 + 1e-9)


def test_an_indefinite_matrix_is_reported():
    a = _laplacian(20, 0.0) - 0.5 * sp.identity(20, format="csr")  # lowest eigenvalue −0.5
    assert pcg(a.tocsr(), np.ones(20), 1e-10) == (None, True)
    negative_diagonal = sp.diags([1.0, -1.0], format="csr")
    assert pcg(negative_diagonal, np.ones(2), 1e-10) == (None, True)


def test_the_iteration_limit_is_reported():
    """A 3000-point path Laplacian with a tiny shift (condition ≈ 4·10⁸) needs more than the
    2000 + 300 iterations allowed to 10⁻¹²."""
    n = 3000
    x, indefinite = pcg(_laplacian(n, 1e-8), np.sin(np.arange(n)), 1e-12)
    assert x is None
    assert not indefinite


def test_a_zero_right_hand_side_gives_zero():
    x, indefinite = pcg(_laplacian(5, 1.0), np.zeros(5), 1e-10)
    assert x is not None
    assert not indefinite
    assert np.all(x == 0.0)
    assert dot(np.arange(3.0), np.arange(3.0)) == 5.0
