"""The object's orientation in the world the grasps are simulated in: as its file has it, one
of the poses it rests in on a table, or a rotation the user gives.

A mesh file's frame is often not the frame it stands in (a ring modelled standing on its rim,
a mug lying on its side): on a table under its lowest point such an object falls over, and
the table run warns of it (:mod:`drake_holegrasp.evaluation.rest`). ``--object-pose stable``
turns it into the pose it most likely comes to rest in when dropped on a table
(trimesh's ``compute_stable_poses``: the faces of the convex hull the centre of mass
projects inside, weighted by the solid angle that topples onto each), ``stable:K`` into the
K-th most likely, ``settled`` into the resting pose nearest the file's (the least turn: the
file's own pose where it rests, and about what the object settles into when it is put down as
its file has it), and ``R,P,Y`` by a roll, pitch and yaw in degrees (Drake's
``RollPitchYaw``: ``R = Rz(yaw) Ry(pitch) Rx(roll)``). The rotation is about the file's
origin, so the object stays where its file puts it; the run simulates the turned object and
exports its grasps in the file's frame with ``X_WO`` (:mod:`drake_holegrasp.procedure1.export`).

Plain numpy and trimesh; no Drake.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..errors import ObjectError

#: The pose a file gives its object (no rotation).
POSE_FILE = "file"
#: The most likely resting pose; ``stable:K`` the K-th (from 1).
POSE_STABLE = "stable"
#: The resting pose nearest the file's.
POSE_SETTLED = "settled"
#: A turned resting pose ``settled`` may choose catches at least this share of random drops:
#: below it are a noisy cloud's hull facets (1e-4 on a ring's) and knife-edge stands; the
#: file's own pose is kept whatever its share when it is a resting pose at all.
SETTLED_MIN_PROBABILITY = 0.01


@dataclass(frozen=True)
class ObjectPose:
    """The object's orientation in the world.

    Attributes:
        rotation: (3, 3) R_WO, the file's axes in the world (columns).
        how: what chose it, in words ("as in the file", "stable pose 1 of 4, probability
            0.52", "roll 90, pitch 0, yaw 0 deg").
    """

    rotation: np.ndarray
    how: str

    @property
    def X_WO(self) -> np.ndarray:
        """(4, 4) the object frame's pose in the world (a rotation about the origin)."""
        X = np.eye(4)
        X[:3, :3] = self.rotation
        return X

    @property
    def is_identity(self) -> bool:
        return bool(np.allclose(self.rotation, np.eye(3), atol=1e-12))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) points of the object frame, in the world."""
        return np.asarray(points, float) @ self.rotation.T

    def turn(self, mesh: trimesh.Trimesh) -> trimesh.Trimesh:
        """``mesh`` (the object frame) turned into the world, in place (untouched by the
        identity, so an unturned object keeps its exact vertices and digest)."""
        return mesh if self.is_identity else mesh.apply_transform(self.X_WO)

    def to_json(self) -> dict:
        return {"how": self.how, "X_WO": self.X_WO.tolist()}


FILE_POSE = ObjectPose(np.eye(3), "as in the file")


def rpy_rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(3, 3) ``Rz(yaw) Ry(pitch) Rx(roll)`` for angles in radians (Drake's RollPitchYaw)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def parse_object_pose(text: str) -> str | tuple[float, float, float]:
    """An ``--object-pose`` value checked: ``file``, ``stable``, ``stable:K`` (K >= 1), or
    ``R,P,Y`` in degrees (returned as a tuple).

    Raises:
        ObjectError: anything else, in one line that lists the forms.
    """
    text = str(text).strip()
    forms = ("use 'file' (as the file has it), 'settled' (the resting pose on a table nearest "
             "the file's), 'stable' (the pose it most likely rests in), 'stable:K' (the K-th "
             "most likely, from 1) or 'R,P,Y' (roll, pitch, yaw in degrees, e.g. 90,0,0)")
    if text in (POSE_FILE, POSE_STABLE, POSE_SETTLED):
        return text
    if text.startswith(POSE_STABLE + ":"):
        k = text.split(":", 1)[1]
        if k.isdigit() and int(k) >= 1:
            return f"{POSE_STABLE}:{int(k)}"
        raise ObjectError(f"object pose {text!r}: K in 'stable:K' must be a whole number from "
                          f"1; {forms}")
    parts = text.split(",")
    try:
        angles = tuple(float(p) for p in parts)
    except ValueError:
        raise ObjectError(f"object pose {text!r} is not one I read; {forms}") from None
    if len(angles) != 3 or not np.all(np.isfinite(angles)):
        raise ObjectError(f"object pose {text!r}: three finite angles are needed; {forms}")
    return angles


def tilt_to_down(down: np.ndarray) -> np.ndarray:
    """(3, 3) the least rotation that turns the unit direction ``down`` (3,) of the object's
    frame to the world's -z (no spin about the vertical: the object keeps its heading)."""
    d = np.asarray(down, float) / np.linalg.norm(down)
    target = np.array([0.0, 0.0, -1.0])
    axis, c = np.cross(d, target), float(d @ target)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:  # already down, or straight up: a half turn about x
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def stable_rotations(hull_of: trimesh.Trimesh, centre: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The resting poses of an object on a horizontal table, most likely first (equally
    likely ones by how little they turn it).

    Args:
        hull_of: the object (its convex hull is what touches a table).
        centre: (3,) its centre of mass.

    Returns:
        (rotations (n, 3, 3), probabilities (n,)): ``rotations[k]`` is the least rotation
        that puts the object's k-th resting face down (:func:`tilt_to_down`).
    """
    transforms, probs = trimesh.poses.compute_stable_poses(
        hull_of, center_mass=np.asarray(centre, float), sigma=0.0, n_samples=1)
    # trimesh's transforms also spin the object about the vertical; only the face down matters
    downs = [np.asarray(T, float)[:3, :3].T @ [0.0, 0.0, -1.0] for T in transforms]
    rotations = np.array([tilt_to_down(d) for d in downs]).reshape(-1, 3, 3)
    # a face down to rounding is the file's own pose: exactly, so nothing is turned by 1e-9
    rotations[_angles(rotations) < 1e-6] = np.eye(3)
    probs = np.asarray(probs, float)
    order = np.lexsort((_angles(rotations), -np.round(probs, 3)))
    return rotations[order], probs[order]


def _angles(rotations: np.ndarray) -> np.ndarray:
    """(n,) the angles (rad) of (n, 3, 3) rotations."""
    return np.arccos(np.clip((np.trace(rotations, axis1=1, axis2=2) - 1) / 2, -1, 1))


def object_pose(spec: str | tuple, mesh: trimesh.Trimesh | None,
                points: np.ndarray | None = None) -> ObjectPose:
    """The pose ``spec`` (as :func:`parse_object_pose` returns it) names for an object.

    Args:
        mesh: the object's mesh (a stable pose rests its convex hull on the table, its centre
            of mass from its solid; see :mod:`.mass`), or None for a cloud ...
        points: ... whose convex hull, as a uniform solid, stands for it.

    Raises:
        ObjectError: a stable pose of an object with no volume, or K past the poses found.
    """
    if isinstance(spec, str):
        spec = parse_object_pose(spec)
    if spec == POSE_FILE:
        return FILE_POSE
    if isinstance(spec, tuple):
        rotation = rpy_rotation(*np.radians(spec))
        return ObjectPose(rotation, "roll {:g}, pitch {:g}, yaw {:g} deg".format(*spec))
    rotations, probs = _stable_of(mesh, points)
    if spec == POSE_SETTLED:
        turned = _angles(rotations)
        if turned.min() > 0.0:  # the file's pose does not rest: the nearest one that does
            turned = np.where(probs >= SETTLED_MIN_PROBABILITY, turned, np.inf)
        k = int(np.argmin(turned))
        how = (f"the resting pose nearest the file's (turned "
               f"{np.degrees(_angles(rotations)[k]):.0f} deg; "
               f"stable pose {k + 1} of {len(rotations)}, probability {probs[k]:.2f})")
        return ObjectPose(rotations[k], how)
    k = int(spec.split(":", 1)[1]) if ":" in spec else 1
    if k > len(rotations):
        listed = ", ".join(f"{i + 1} (probability {p:.2f}, turned {np.degrees(a):.0f} deg)"
                           for i, (p, a) in enumerate(zip(probs, _angles(rotations))))
        raise ObjectError(f"object pose {spec!r}: the object has {len(rotations)} resting "
                          f"pose(s) on a table: {listed}; give K from 1 to {len(rotations)}")
    return ObjectPose(rotations[k - 1], f"stable pose {k} of {len(rotations)}, probability "
                      f"{probs[k - 1]:.2f}")


def _stable_of(mesh: trimesh.Trimesh | None, points: np.ndarray | None
               ) -> tuple[np.ndarray, np.ndarray]:
    from .mass import DEFAULT_DENSITY, mass_properties

    try:
        if mesh is not None:
            centre = mass_properties(mesh, DEFAULT_DENSITY).centre
            hull_of = mesh
        else:
            hull_of = trimesh.convex.convex_hull(np.asarray(points, float))
            centre = hull_of.center_mass
        if hull_of.convex_hull.volume <= 0:
            raise ValueError("no volume")
        rotations, probs = stable_rotations(hull_of, centre)
    except (ValueError, IndexError, RuntimeError) as exc:
        raise ObjectError(f"no resting pose could be found for the object ({exc}): it may be "
                          "flat; give its pose as R,P,Y degrees") from None
    if len(rotations) == 0:
        raise ObjectError("no resting pose could be found for the object (its centre of mass "
                          "is outside its convex hull); give its pose as R,P,Y degrees")
    return rotations, probs
