"""Which loops go round a hole, and how wide the hole is: the empty-disc test.

A class of H1 of a sampled surface's complex is either a hole of the object or a tear, a patch
of surface sampled too sparsely for the 4 cm rule to fill. Persistence tells them apart by edge
lengths only, and no one ratio works at every size. Geometry does better: span the loop with a
disc (a fan from its centroid) and find the largest ball centred on the disc that holds no
sampled point. Across a tear the disc lies on the sampled surface, and that ball is no bigger
than the sampling's own gaps: a few times the cloud's point spacing. Across a hole it is the
hole's inradius, however sparse the sampling. So the test compares the empty radius with the
local spacing; the radius itself says whether a finger fits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .triangles import sample_triangles

#: A loop is a hole when its empty disc's radius is this many times the local point spacing
#: (median nearest-neighbour distance); tears stay below (benchmarks/hole_tests.py).
DEFAULT_HOLE_RATIO = 3.5


@dataclass(frozen=True)
class HoleEvidence:
    """What the empty-disc test found for one loop.

    Attributes:
        aperture: radius of the largest empty ball centred on the loop's spanning disc (m):
            the hole's inradius, estimated.
        spacing: the cloud's median nearest-neighbour distance around the loop (m).
        ratio: aperture / spacing.
    """

    aperture: float
    spacing: float

    @property
    def ratio(self) -> float:
        return self.aperture / self.spacing if self.spacing > 0 else float("inf")

    def is_hole(self, ratio: float = DEFAULT_HOLE_RATIO) -> bool:
        """Whether the loop goes round a hole (not a tear) at this ratio."""
        return self.ratio >= ratio

    def to_json(self) -> dict:
        return {"aperture": self.aperture, "spacing": self.spacing, "ratio": self.ratio}


def spanning_fan_samples(loop_points: np.ndarray, num: int,
                         rng: np.random.Generator) -> np.ndarray:
    """Area-uniform samples of the fan that spans a closed loop from its centroid.

    Args:
        loop_points: (k, 3) the loop's vertices in order (first not repeated).
        num: samples M.

    Returns:
        (M, 3) points on the fan.
    """
    a = np.asarray(loop_points, dtype=float)
    b = np.roll(a, -1, axis=0)
    seg = np.linalg.norm(b - a, axis=1)
    centre = ((a + b) / 2 * seg[:, None]).sum(axis=0) / seg.sum()
    if not np.linalg.norm(np.cross(a - centre, b - centre), axis=1).sum() > 0:
        return np.repeat(centre[None], num, axis=0)
    k = len(a)
    fan = np.stack([np.zeros(k, dtype=np.int64), 1 + np.arange(k), 1 + (np.arange(k) + 1) % k],
                   axis=1)
    return sample_triangles(np.vstack([centre, a]), fan, num, rng)[0]


def hole_evidence(points: np.ndarray, loops: list[np.ndarray], *, samples: int = 400,
                  neighbours: int = 32, seed: int = 0) -> list[HoleEvidence]:
    """The empty-disc test of each loop of a cloud.

    Args:
        points: (N, 3) the cloud.
        loops: each loop's (k, 3) vertices in order.
        samples: points sampled on each spanning disc.
        neighbours: cloud points around each loop vertex that define the local spacing.
        seed: the disc samples' seed.

    Returns:
        One :class:`HoleEvidence` per loop.
    """
    points = np.asarray(points, dtype=float)
    if not loops:
        return []
    tree = cKDTree(points)
    nearest = tree.query(points, k=2)[0][:, 1]
    rng = np.random.default_rng(seed)
    out = []
    k = min(neighbours, len(points))
    for loop in loops:
        disc = spanning_fan_samples(loop, samples, rng)
        aperture = float(tree.query(disc)[0].max())
        around = np.unique(tree.query(np.asarray(loop, dtype=float), k=k)[1])
        out.append(HoleEvidence(aperture, float(np.median(nearest[around]))))
    return out


def mean_spacing(points: np.ndarray) -> float:
    """The cloud's mean nearest-neighbour distance (m)."""
    points = np.asarray(points, dtype=float)
    return float(cKDTree(points).query(points, k=2)[0][:, 1].mean())
