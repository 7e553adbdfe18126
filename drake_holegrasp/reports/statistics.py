"""Interval estimates for shares (maths only)."""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import rankdata

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float | None, float | None]:
    """The Wilson score interval of a share of ``k`` successes in ``n`` trials (95 % by
    default); (None, None) when n = 0. Unlike the normal approximation it stays inside
    [0, 1] and is sound at k = 0 or k = n."""
    if n <= 0:
        return None, None
    if not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At k = 0 (k = n) the lower (upper) end is exactly the observed share.
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


def auroc(scores, labels) -> float | None:
    """Area under the ROC curve of ``scores`` (n,) for telling ``labels`` (n,) True from
    False: the chance that a random positive scores above a random negative, ties
    counting half (the Mann-Whitney U over the pairs). None without both classes."""
    s = np.asarray(scores, float)
    y = np.asarray(labels, bool)
    pos, neg = s[y], s[~y]
    if len(pos) == 0 or len(neg) == 0:
        return None
    # Average ranks handle ties: U = (sum of positive ranks) - n_pos (n_pos + 1) / 2.
    ranks = rankdata(np.r_[pos, neg])
    u = ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2
    return float(u / (len(pos) * len(neg)))


def lexicographic_scores(keys) -> np.ndarray:
    """(n,) scores that order ``keys`` (n tuples) as tuples compare: each key's rank among
    the distinct keys, so a ranking by (primary, tie-break) gets one ROC."""
    distinct = sorted(set(map(tuple, keys)))
    index = {k: i for i, k in enumerate(distinct)}
    return np.array([index[tuple(k)] for k in keys], float)


def roc_curve(scores, labels) -> tuple[np.ndarray, np.ndarray]:
    """(false positive rates, true positive rates), each (k,), from (0, 0) to (1, 1), one
    point per distinct score threshold (highest first)."""
    s = np.asarray(scores, float)
    y = np.asarray(labels, bool)
    thresholds = np.unique(s)[::-1]
    tpr = [0.0] + [float((s[y] >= t).mean()) if y.any() else 0.0 for t in thresholds]
    fpr = [0.0] + [float((s[~y] >= t).mean()) if (~y).any() else 0.0 for t in thresholds]
    return np.array(fpr), np.array(tpr)
