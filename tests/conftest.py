"""Shared fixtures: the paper's material and chain geometry."""

import pytest

from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain


@pytest.fixture
def steel():
    return STAINLESS_304


@pytest.fixture
def chain10(steel):
    return Chain.uniform(10, 1e-3, steel)
