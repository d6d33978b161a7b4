"""Sparse linear algebra shared by the solvers: a BLAS-free dot product and
Jacobi-preconditioned conjugate gradients."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def dot(u: FloatArray, v: FloatArray) -> float:
    """uᵀv by numpy's own loop (no BLAS call: threaded BLAS on short vectors costs more than
    it saves on a loaded machine)."""
    return float(np.einsum("i,i->", u, v))


def pcg(a: sp.csr_matrix, b: FloatArray, rtol: float) -> tuple[FloatArray | None, bool]:
    """Jacobi-preconditioned conjugate gradients for A x = b, |A x − b| ≤ rtol |b|.

    Returns (x, False), or (None, True) when A shows a direction of non-positive curvature
    (pᵀ A p ≤ 0: A is not positive definite), (None, False) when the iteration limit
    (2000 + size/10) is reached.
    """
    d = a.diagonal()
    x = np.zeros(b.size)
    goal = rtol**2 * dot(b, b)
    if goal == 0.0:
        return x, False
    if np.any(d <= 0.0):
        return None, True
    m_inv = 1.0 / d
    res = b.copy()
    z = m_inv * res
    p = z.copy()
    rz = dot(res, z)
    for _ in range(2000 + b.size // 10):
        ap = a @ p
        curvature = dot(p, ap)
        if curvature <= 0.0:
            return None, True
        step = rz / curvature
        x += step * p
        res -= step * ap
        if dot(res, res) <= goal:
            return x, False
        z = m_inv * res
        rz_next = dot(res, z)
        p = z + (rz_next / rz) * p
        rz = rz_next
    return None, False
