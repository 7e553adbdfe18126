"""Top-down starts of the force-closure grip search on a table (``procedure1.grip``): what a
robot tries first on an object lying there (a sampled approach from the side cannot get under
a flat ring).

The hand goes straight down (tilted at most ``TOP_DOWN_TILT``) over the object's centre, any
roll, or, where the object seen from above is wider than the gap between the open fingertips
(:func:`footprint_width`, :func:`hand_aperture`), over a point of its upward surface, turned
so that the fingers close across its band there (:func:`band_point`: a burner rim pinched, not
spanned); its fingers curled to ``TOP_DOWN_CURLS`` of their deepest reach
(:func:`deepest_reach`: the curl at which the fingertips are farthest along the palm normal,
where closing stops driving them down), the hand ``TOP_DOWN_CLEARANCE`` above the object's
top. The guarded approach descends to the first contact with the object, or until the hand's
reach is ``TOP_DOWN_HOVER`` above the table, and every finger closes at once while the palm
follows the fingertips so that they stay that high (:func:`top_down_auto_grasp`:
``AutoGraspParams.close_together`` and ``level_tips``; the BH8-280's closing lifts the tips
past its deepest reach, and closed one by one, or lifting, the fingers pushed a washer away
or rode over its top).
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import trimesh

from ..grasping.closing import AutoGraspParams
from ..grasping.start_pose import StartPose
from ..hand.spec import hand_spec

MAX_REDRAWS = 50  # per attempt, for a start whose open hand is clear of the object
#: The top-down attempts' finger curls, as fractions of the deepest reach: from a curl whose
#: fingertips start outside a hand-wide object to the deepest (set by trying four flat
#: objects of the benchmark: see the docs).
TOP_DOWN_CURLS = (0.8, 0.9, 1.0)
TOP_DOWN_TILT = np.deg2rad(10.0)  # the approach's largest tilt off straight down
TOP_DOWN_JITTER = 0.01  # m: the palm axis within this of the object's centre
TOP_DOWN_CLEARANCE = 0.02  # m: the hand's lowest point above the object's top at the start
TOP_DOWN_HOVER = 0.003  # m: the fingertips above the table while they close
#: How the top-down attempts close (kept in a grip's record: a stored grip searched otherwise
#: is searched again).
TOP_DOWN_CLOSE = "together, tips level; across the band where the object is wider"


def top_down_auto_grasp(auto: AutoGraspParams, mesh: trimesh.Trimesh,
                        table: float) -> AutoGraspParams:
    """``auto`` for a top-down attempt on ``mesh`` resting on a table at ``table`` (m): the
    approach stops ``TOP_DOWN_HOVER`` above the table (the start puts the hand's lowest point
    ``TOP_DOWN_CLEARANCE`` above the object's top), the fingers close together, kept level."""
    top = float(np.asarray(mesh.vertices)[:, 2].max())
    return replace(auto, max_travel=top + TOP_DOWN_CLEARANCE - table - TOP_DOWN_HOVER,
                   close_together=True, level_tips=True)


def deepest_reach(hand, scratch, *, steps: int = 141) -> float:
    """The finger motors' angle (rad) at which the fingertips reach farthest along the palm
    normal (the mean of the three tips; the hand's ``hand.plant.Hand``, ``scratch`` a plant
    context of it, its start and positions overwritten): from there on closing lifts them."""
    from pydrake.math import RigidTransform

    hand.set_start(scratch, RigidTransform())
    angles = np.linspace(0.0, float(min(hand.spec.proximal_upper)), steps)
    depth = []
    for angle in angles:
        p = np.zeros(10)
        p[7:] = angle
        hand.set_positions(scratch, p)
        curves = hand.control_curves(scratch)
        tips = np.vstack([curves[0][0], curves[1][0], curves[0][-1]])
        depth.append(float(tips[:, 2].mean()))
    return float(angles[int(np.argmax(depth))])


@functools.cache
def hand_deepest_reach(hand_name: str) -> float:
    """:func:`deepest_reach` of a hand (``hand.spec.HANDS``), on a scene of the hand alone:
    it is the model's, the same for every object, so found once per process."""
    from ..diagrams.scene import make_hand_scene

    scene = make_hand_scene(hand=hand_name)
    return deepest_reach(scene.hand, scene.plant.CreateDefaultContext())


def clear_start(g, X_WS, p0: np.ndarray, scratch) -> bool:
    """Whether the open hand (state ``p0``) at start pose ``X_WS`` is clear of the object,
    and above the table where the diagram's scene has one (a start through the table is
    drawn again, as the planner rejects one)."""
    hand = g.scene.hand
    hand.set_start(scratch, X_WS)
    hand.set_positions(scratch, p0)
    kin = hand.kinematics(scratch)
    dist, _ = g.distance.evaluate(kin.samples)
    table = g.config.scene.table
    if table is not None and float((kin.samples[:, 2] - kin.sample_radius).min()) <= table:
        return False
    return bool((dist - kin.sample_radius).min() > 0.0)


def footprint_width(mesh: trimesh.Trimesh, directions: int = 90) -> float:
    """The object's narrowest width seen from above (m): the least extent of its vertices
    along horizontal directions ``directions`` apart over half a turn."""
    xy = np.asarray(mesh.vertices, float)[:, :2]
    t = np.linspace(0.0, np.pi, directions, endpoint=False)
    return float(np.ptp(xy @ np.stack([np.cos(t), np.sin(t)]), axis=0).min())


def hand_aperture(hand, scratch, p0: np.ndarray) -> tuple[float, np.ndarray]:
    """(gap, axis) of the open hand in state ``p0``: the distance between F3's fingertip and
    the midpoint of F1's and F2's less one finger's width (m), and the unit direction from
    the one to the other in the palm frame (3,), along which the fingers close on an object
    below the palm. ``scratch``: a plant context (its start and positions overwritten)."""
    from pydrake.math import RigidTransform

    hand.set_start(scratch, RigidTransform())
    hand.set_positions(scratch, p0)
    curves = hand.control_curves(scratch)
    across = 0.5 * (curves[0][0] + curves[1][0]) - curves[0][-1]
    across[2] = 0.0
    gap = float(np.linalg.norm(across))
    return gap - 2.0 * hand.spec.finger_radius, across / gap


def band_point(mesh: trimesh.Trimesh, rng: np.random.Generator, *, samples: int = 2000,
               patch: float = 0.03, least: int = 12):
    """A point of the object's upward-facing surface (area-uniform) and the horizontal
    direction across its band there (the minor axis of the upward surface within ``patch``
    of it, seen from above, or of its ``least`` samples nearest it where fewer are that near:
    a wide top is sampled thinly): where a hand too narrow for the whole object pinches it.
    None if no face looks up."""
    up = np.clip(mesh.face_normals[:, 2], 0.0, None)
    up[up < 0.5] = 0.0
    if not (up * mesh.area_faces).sum() > 0:
        return None
    cloud, _ = trimesh.sample.sample_surface(mesh, samples, face_weight=up * mesh.area_faces,
                                             seed=rng)
    point = cloud[rng.integers(len(cloud))]
    distance = np.linalg.norm(cloud[:, :2] - point[:2], axis=1)
    near = cloud[distance < max(patch, float(np.sort(distance)[min(least, len(cloud)) - 1])),
                 :2]
    _, vectors = np.linalg.eigh(np.cov((near - near.mean(axis=0)).T))
    return point, np.r_[vectors[:, 0], 0.0]


def _top_down_rotation(rng: np.random.Generator, across: np.ndarray | None,
                       axis_palm: np.ndarray) -> np.ndarray:
    """A palm rotation facing down within TOP_DOWN_TILT: about the vertical at random, or
    (``across`` given) turned so that the fingers close along ``across``."""
    tilt, azimuth = TOP_DOWN_TILT * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
    z = -np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth),
                   np.cos(tilt)])
    if across is None:
        x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross([1.0, 0, 0], z)
        roll = rng.uniform(0, 2 * np.pi)
    else:  # x turned back by the closing axis's angle in the palm maps that axis on across
        x = across - (across @ z) * z
        roll = -np.arctan2(axis_palm[1], axis_palm[0]) + np.pi * rng.integers(2)
    x /= np.linalg.norm(x)
    x = np.cos(roll) * x + np.sin(roll) * np.cross(z, x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def top_down_start(g, mesh: trimesh.Trimesh, rng: np.random.Generator, *, p0: np.ndarray,
                   scratch):
    """A top-down start (see the module), its open hand clear of the object and the table,
    or None after MAX_REDRAWS draws: over the object's centre where its footprint fits
    between the open fingertips (:func:`footprint_width`, :func:`hand_aperture`), else over
    a point of its upward surface, the fingers closing across the band there
    (:func:`band_point`)."""
    from pydrake.math import RigidTransform, RotationMatrix

    hand = g.scene.hand
    centre = np.asarray(mesh.vertices, float).mean(axis=0)
    top = float(np.asarray(mesh.vertices)[:, 2].max())
    palm_height = hand_spec(g.config.scene.hand).palm_height
    gap, axis_palm = hand_aperture(hand, scratch, p0)
    pinch = footprint_width(mesh) > gap
    for _ in range(MAX_REDRAWS):
        band = band_point(mesh, rng) if pinch else None
        R = _top_down_rotation(rng, None if band is None else band[1], axis_palm)
        if band is None:
            r, a = TOP_DOWN_JITTER * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
            palm = centre + [r * np.cos(a), r * np.sin(a), 0.0]
        else:
            palm = np.array(band[0], float)
        z = R[:, 2]
        palm[2] = top + 0.5  # far above, then lowered to the clearance
        hand.set_start(scratch, RigidTransform(RotationMatrix(R), palm - palm_height * z))
        hand.set_positions(scratch, p0)
        kin = hand.kinematics(scratch)
        palm[2] -= float((kin.samples[:, 2] - kin.sample_radius).min()) - top \
            - TOP_DOWN_CLEARANCE
        X = RigidTransform(RotationMatrix(R), palm - palm_height * z)
        if clear_start(g, X, p0, scratch):
            return StartPose(R, palm - palm_height * z, palm, 1, np.zeros(2))
    return None
