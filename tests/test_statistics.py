"""Wilson score intervals against their defining equation and known values."""

from __future__ import annotations

import math

import pytest

from drake_holegrasp.experiments.statistics import Z95, wilson_interval


@pytest.mark.parametrize("k,n", [(0, 10), (3, 10), (5, 10), (10, 10), (12, 44), (290, 300)])
def test_endpoints_solve_the_score_equation(k, n):
    # The Wilson interval is {p : |k/n - p| <= z sqrt(p (1 - p) / n)}: its ends solve it.
    lo, hi = wilson_interval(k, n)
    for p in (lo, hi):
        if k in (0, n) and abs(p - k / n) < 1e-12:  # the end at the observed share
            continue
        assert abs(k / n - p) == pytest.approx(Z95 * math.sqrt(p * (1 - p) / n), abs=1e-9)
    assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_known_values():
    lo, hi = wilson_interval(5, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.2366, 0.7634)
    assert wilson_interval(0, 10)[1] == pytest.approx(0.2775, abs=1e-4)
    assert wilson_interval(0, 0) == (None, None)
    with pytest.raises(ValueError):
        wilson_interval(11, 10)
