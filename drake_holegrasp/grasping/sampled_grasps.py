"""Start poses of the baselines that a user would try instead of topology coordinates
(no Drake import).

- approach-and-close: the paper's start pose, no controller: the open hand goes straight
  along its palm normal to the segment's midpoint, then auto-grasp (a configuration, see
  experiments.baselines).
- sampled power grasps, in the spirit of GraspIt!'s planner: an approach direction drawn
  over the hemisphere outside the surface point nearest the segment's midpoint, a random
  roll, the open hand ``standoff`` away, then the same approach and auto-grasp.
"""

from __future__ import annotations

import numpy as np

from .start_pose import StartPose


def sampled_direction(outward: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """(3,) a unit direction uniform over the hemisphere around ``outward`` (3,)."""
    n = np.asarray(outward, float)
    n = n / np.linalg.norm(n)
    while True:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        if d @ n > 0:
            return d


def sampled_start_pose(surface_point: np.ndarray, outward: np.ndarray, palm_height: float,
                       standoff: float, *, rng: np.random.Generator) -> StartPose:
    """A power-grasp start: the palm centre ``standoff`` out along a sampled direction
    from ``surface_point``, facing it, rolled at random about its normal.

    Args:
        surface_point: (3,) the target on the surface; outward: (3,) its outward normal.
        palm_height: z of the palm centre in the hand's base frame.
        standoff: palm-to-target distance (m).
        rng: the attempt's generator (seed it per attempt).
    """
    d = sampled_direction(outward, rng)
    z = -d  # the palm normal points at the target
    helper = np.eye(3)[np.argmin(np.abs(z))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    roll = rng.uniform(0, 2 * np.pi)
    x = np.cos(roll) * x + np.sin(roll) * np.cross(z, x)
    R = np.stack([x, np.cross(z, x), z], axis=1)
    palm = np.asarray(surface_point, float) + standoff * d
    return StartPose(R, palm - palm_height * z, palm, 1, np.zeros(2))
