"""Errors of DEM runs: each means no result was produced."""

from __future__ import annotations


class DEMError(RuntimeError):
    """A DEM run failed; no result is produced."""


class EngineNotFoundError(DEMError):
    """The engine executable or its MPI launcher is not installed."""


class EngineFailedError(DEMError):
    """The engine stopped with an error (lost atoms, non-numeric values, input error)."""


class UnconvergedError(DEMError):
    """The step limit was reached before the convergence criterion held."""
