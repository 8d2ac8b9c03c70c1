"""Shared fixtures: a seeded random generator, deterministic property tests and a non-interactive matplotlib."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from hypothesis import settings

matplotlib.use("Agg")

# property tests draw the same examples on every run and machine (deterministic, like the seeded rng below)
settings.register_profile("busctrl", derandomize=True)
settings.load_profile("busctrl")


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator: every random test is deterministic."""
    return np.random.default_rng(20261213)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")
