"""Wilson score intervals against their defining equation and known values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drake_holegrasp.reports.statistics import Z95, wilson_interval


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


def test_auroc_is_the_pairwise_share_of_positives_above_negatives():
    from scipy.stats import mannwhitneyu

    from drake_holegrasp.reports.statistics import auroc, roc_curve

    rng = np.random.default_rng(0)
    for _ in range(10):
        y = rng.random(40) < 0.4
        s = np.round(rng.normal(size=40) + y, 1)  # ties on purpose
        pairs = [(a > b) + 0.5 * (a == b) for a in s[y] for b in s[~y]]
        assert auroc(s, y) == pytest.approx(np.mean(pairs))
        u = mannwhitneyu(s[y], s[~y]).statistic
        assert auroc(s, y) == pytest.approx(u / (y.sum() * (~y).sum()))
        fpr, tpr = roc_curve(s, y)
        assert np.trapezoid(tpr, fpr) == pytest.approx(auroc(s, y))
    assert auroc([1, 2], [True, True]) is None
    assert auroc([1, 2, 3], [False, True, True]) == 1.0


def test_lexicographic_scores_order_keys_as_tuples_do():
    from drake_holegrasp.reports.statistics import auroc, lexicographic_scores

    keys = [(4.0, 0.4), (4.0, 1.2), (1.0, 1.9), (4.0, 1.2), (0.25, 0.1)]
    s = lexicographic_scores(keys)
    assert list(s) == [2, 3, 1, 3, 0]
    # A primary score that ties everything leaves the tie-break to rank alone.
    labels = [False, True, False, True, False]
    assert auroc(lexicographic_scores([(1.0, k[1]) for k in keys]), labels) == auroc(
        [k[1] for k in keys], labels)
