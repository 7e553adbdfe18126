"""How close an arm's path comes to the table and the object (issue 37 item 4): the arm's links
sampled on their collision meshes, carried along the path's joint angles, against the table's
plane and the object's distance field (no Drake import: the poses come from the caller's
forward kinematics).

The arm in the simulated pick has no collision geometry (its execution is planned to keep it
clear), so this is the check that makes the plan keep it clear: a place for the arm's base is
accepted only when every link stays ``ARM_CLEARANCE`` from both along the whole path,
interpolated in joint space as the arm's trajectory source executes it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

#: The arm's links must stay this far from the table and the object along the path (m).
ARM_CLEARANCE = 0.01  # below the distance field's 2 cm band, which it can resolve
#: The links checked: all but the base (link 0), which stands on the table.
ARM_LINKS = tuple(f"lbr_iiwa_link_{k}" for k in range(1, 8))
#: The joint-space step between the path's checked configurations (rad, largest joint).
PATH_STEP = 0.02


@lru_cache(maxsize=1)
def link_samples(count: int = 300) -> dict[str, np.ndarray]:
    """(count, 3) points on each checked link's collision mesh, in the link's frame (m): the
    pybullet iiwa's ``meshes/link_k.stl`` (the collision elements the simulated arm drops),
    sampled by area (seeded, so every check sees the same points), with the mesh's vertices."""
    import pybullet_data
    import trimesh

    folder = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "meshes"
    out = {}
    for name in ARM_LINKS:
        mesh = trimesh.load(folder / f"link_{name.rsplit('_', 1)[1]}.stl", force="mesh")
        points, _ = trimesh.sample.sample_surface(mesh, count, seed=0)
        out[name] = np.vstack([points, mesh.vertices[:: max(1, len(mesh.vertices) // count)]])
    return out


def joint_path(knots: np.ndarray, step: float = PATH_STEP) -> np.ndarray:
    """(m, n) the path through the (k, n) joint-angle knots, straight between each pair
    (as a first-order hold executes it), no joint moving more than ``step`` (rad) between
    consecutive rows; the knots are rows of it."""
    knots = np.asarray(knots, float)
    rows = [knots[:1]]
    for a, b in zip(knots[:-1], knots[1:]):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        rows.append(a + np.outer(np.arange(1, n + 1) / n, b - a))
    return np.vstack(rows)


@dataclass(frozen=True)
class PathClearance:
    """The closest the arm's links came along a path.

    Attributes:
        table: the lowest link point's height above the table (m).
        object: the smallest signed distance from a link point to the object (m; inf when
            there is no object to check or no link point comes within the distance field's
            band, 2 cm for ``grasping.distance.object_distance``).
        link: the link that came closest to either.
        at: where along the path it did (0: the start, 1: the end).
    """

    table: float
    object: float
    link: str
    at: float

    def clear(self, margin: float = ARM_CLEARANCE) -> bool:
        return bool(min(self.table, self.object) >= margin)

    @property
    def reason(self) -> str:
        what, gap = (("the table", self.table) if self.table <= self.object
                     else ("the object", self.object))
        return (f"the arm's {self.link.removeprefix('lbr_iiwa_')} passes {1000 * gap:.0f} mm "
                f"from {what} {100 * self.at:.0f} % along the path")

    def to_json(self) -> dict:
        return {"table_m": float(self.table), "object_m": float(self.object),
                "link": self.link, "at": float(self.at)}


def path_clearance(link_poses: list[dict[str, np.ndarray]], *, table: float,
                   distance=None) -> PathClearance:
    """How close the arm's links come to the table and the object over a path.

    Args:
        link_poses: for each configuration of the path, each checked link's (4, 4) pose in
            the world (the caller's forward kinematics).
        table: the table top's height (m).
        distance: the object's distance field in the world (``.evaluate((P, 3))`` gives the
            signed distances first), or None for no object.
    """
    samples = link_samples()
    table_gap, object_gap, closest = np.inf, np.inf, (np.inf, ARM_LINKS[0], 0.0)
    for i, poses in enumerate(link_poses):
        at = i / max(len(link_poses) - 1, 1)
        for name, X in poses.items():
            points = samples[name] @ X[:3, :3].T + X[:3, 3]
            low = float(points[:, 2].min()) - table
            near = (float(np.min(distance.evaluate(points)[0])) if distance is not None
                    else np.inf)
            if distance is not None and near >= distance.band:  # the field says only "farther"
                near = np.inf
            table_gap, object_gap = min(table_gap, low), min(object_gap, near)
            if min(low, near) < closest[0]:
                closest = (min(low, near), name, at)
    return PathClearance(table_gap, object_gap, closest[1], closest[2])
