"""Which loops go round a hole, and how wide the hole is: the empty-disc test.

A class of H1 of a sampled surface's complex is either a hole of the object or a tear, a patch
of surface sampled too sparsely for the 4 cm rule to fill. Persistence tells them apart by edge
lengths only, and no one ratio works at every size. Geometry does better: span the loop with a
disc (a fan from its centroid) and find the largest ball centred on the disc that holds no
sampled point. Across a tear the disc lies on the sampled surface, and that ball is no bigger
than the sampling's own gaps: a few times the cloud's point spacing. Across a hole it is the
hole's inradius, however sparse the sampling. So the test compares the empty radius with the
local spacing; the radius itself says whether a finger fits.

A disc can also be empty because it lies inside the solid: the meridian of a thick tube whose
sampled shell did not close (a tear elsewhere lets the tube's inside count as outside). Such a
disc is capped: a line through its emptiest point, the one near the disc's normal that keeps
clearest of the cloud, meets the sampled surface on both sides, as a line through a hole does
not (it leaves the object's bounds on one side at least). Such a loop is a tear too
(``HoleEvidence.enclosed``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .triangles import sample_triangles

#: A loop is a hole when its empty disc's radius is this many times the local point spacing
#: (median nearest-neighbour distance); tears stay below (benchmarks/hole_tests.py).
DEFAULT_HOLE_RATIO = 3.5
#: The capped-disc test: a line meets the sampled surface where it passes within this many
#: local spacings of a point (a disc of 4 spacings on a surface holds about 12 points, so a
#: crossing goes unseen less than once in a thousand), and within half the disc's aperture
#: (the line starts that far from every point).
SURFACE_HIT = 4.0


@dataclass(frozen=True)
class HoleEvidence:
    """What the empty-disc test found for one loop.

    Attributes:
        aperture: radius of the largest empty ball centred on the loop's spanning disc (m):
            the hole's inradius, estimated.
        spacing: the cloud's median nearest-neighbour distance around the loop (m).
        ratio: aperture / spacing.
        enclosed: the disc is capped on both sides (see the module notes): it lies inside
            the solid, so the loop is a tear whatever its empty ball.
    """

    aperture: float
    spacing: float
    enclosed: bool = False

    @property
    def ratio(self) -> float:
        return self.aperture / self.spacing if self.spacing > 0 else float("inf")

    def is_hole(self, ratio: float = DEFAULT_HOLE_RATIO) -> bool:
        """Whether the loop goes round a hole (not a tear) at this ratio: its disc is empty
        enough and not inside the solid."""
        return self.ratio >= ratio and not self.enclosed

    def to_json(self) -> dict:
        return {"aperture": self.aperture, "spacing": self.spacing, "ratio": self.ratio,
                "enclosed": self.enclosed}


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


def disc_normal(loop_points: np.ndarray) -> np.ndarray:
    """(3,) the unit normal of a closed loop's spanning disc (its vector area's direction;
    zero for a loop that spans no area)."""
    a = np.asarray(loop_points, dtype=float)
    area = np.cross(a - a.mean(axis=0), np.roll(a, -1, axis=0) - a.mean(axis=0)).sum(axis=0)
    norm = np.linalg.norm(area)
    return area / norm if norm > 0 else np.zeros(3)


#: The capped-disc test's candidate lines: the disc's normal and these tilts from it (rad),
#: each at ``_AZIMUTHS`` azimuths. A hole's bore may be tilted from its loop's disc, so the
#: test follows the line that keeps clearest of the cloud near the disc (the bore's axis, or
#: a tube's inside).
_TILTS = (0.0, np.radians(10.0), np.radians(20.0), np.radians(30.0), np.radians(40.0))
_AZIMUTHS = 8
#: How far along each candidate (in apertures) its clearance is measured.
_CLEARANCE_REACH = 3.0


def line_directions(normal: np.ndarray) -> np.ndarray:
    """(M, 3) unit directions: ``normal`` (3,) and its tilts by ``_TILTS``, each at
    ``_AZIMUTHS`` azimuths about it."""
    n = np.asarray(normal, dtype=float)
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    out = [n]
    for tilt in _TILTS[1:]:
        phi = np.arange(_AZIMUTHS) * (2 * np.pi / _AZIMUTHS)
        side = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
        out.extend(np.cos(tilt) * n + np.sin(tilt) * side)
    return np.asarray(out)


def clearest_direction(tree: cKDTree, start: np.ndarray, normal: np.ndarray,
                       reach: float) -> np.ndarray:
    """(3,) of :func:`line_directions` of ``normal``, the line through ``start`` (3,) that
    keeps farthest from the cloud of ``tree`` within ``reach`` (m) on both sides, on average
    (a tilted line through a wide hole comes close to its rim; one through a bore, to its
    wall)."""
    directions = line_directions(normal)
    t = np.linspace(-reach, reach, 25)
    lines = start + t[None, :, None] * directions[:, None, :]
    clearance = tree.query(lines.reshape(-1, 3))[0].reshape(len(directions), -1).mean(axis=1)
    return directions[int(np.argmax(clearance))]


def capped_on_both_sides(tree: cKDTree, start: np.ndarray, direction: np.ndarray, *,
                         hit: float, bounds: np.ndarray) -> bool:
    """Whether the line through ``start`` (3,) along ``direction`` (3,) meets the cloud of
    ``tree`` on both sides: passes within ``hit`` (m) of a point before it leaves the
    cloud's ``bounds`` (2, 3) grown by ``hit``. Sampled every ``hit`` / 4."""
    bounds = np.stack([bounds[0] - hit, bounds[1] + hit])
    reach = float(np.linalg.norm(bounds[1] - bounds[0]))
    t = np.arange(1, int(np.ceil(4 * reach / hit)) + 1) * (hit / 4)
    for side in (1.0, -1.0):
        line = start + side * t[:, None] * direction
        inside = np.all((line >= bounds[0]) & (line <= bounds[1]), axis=1)
        leaves = np.argmin(inside) if not inside.all() else len(t)
        if leaves == 0 or not np.any(tree.query(line[:leaves])[0] < hit):
            return False
    return True


def hole_evidence(points: np.ndarray, loops: list[np.ndarray], *, samples: int = 400,
                  neighbours: int = 32, seed: int = 0, solid: bool = True) -> list[HoleEvidence]:
    """The empty-disc test of each loop of a cloud.

    Args:
        points: (N, 3) the cloud.
        loops: each loop's (k, 3) vertices in order.
        samples: points sampled on each spanning disc.
        neighbours: cloud points around each loop vertex that define the local spacing.
        seed: the disc samples' seed.
        solid: also the capped-disc test (the loops of the solid); False: the disc's
            emptiness alone (the raw shell's loops, whose meridians are its own).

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
    bounds = np.stack([points.min(axis=0), points.max(axis=0)])
    for loop in loops:
        disc = spanning_fan_samples(loop, samples, rng)
        empty = tree.query(disc)[0]
        aperture = float(empty.max())
        around = np.unique(tree.query(np.asarray(loop, dtype=float), k=k)[1])
        spacing = float(np.median(nearest[around]))
        start, normal = disc[np.argmax(empty)], disc_normal(loop)
        enclosed = solid and bool(np.any(normal)) and capped_on_both_sides(
            tree, start, clearest_direction(tree, start, normal, _CLEARANCE_REACH * aperture),
            hit=min(SURFACE_HIT * spacing, aperture / 2), bounds=bounds)
        out.append(HoleEvidence(aperture, spacing, enclosed))
    return out


def mean_spacing(points: np.ndarray) -> float:
    """The cloud's mean nearest-neighbour distance (m)."""
    points = np.asarray(points, dtype=float)
    return float(cKDTree(points).query(points, k=2)[0][:, 1].mean())
