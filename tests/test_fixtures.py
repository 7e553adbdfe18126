"""The committed fixture clouds are what the generators make today.

Tests that depend on one exact cloud read it from ``tests/fixtures/`` and do not regenerate it,
so a change of the installed libraries cannot change what they test. This guard tells when the
generator's output moved (an object, the sampler, numpy's random stream): then the fixtures
are stale, and ``tests/fixtures/make_fixtures.py`` writes them anew once the change is meant.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "fixtures"))
from make_fixtures import FIXTURES, generate, load  # noqa: E402


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_fixture_cloud_is_what_the_generator_makes(name):
    committed, today = load(name), generate(name)
    assert committed.shape == today.shape, f"the mesh changed: {name} has another size"
    gap = float(np.abs(committed - today).max())
    assert gap < 1e-12, (f"the mesh changed: {name} moved by up to {gap:.3g} m; if the change "
                         "is meant, run tests/fixtures/make_fixtures.py")
