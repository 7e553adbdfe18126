"""Grasp quality of a set of contacts: Ferrari and Canny's epsilon (L1) measure, the one
GraspIt! ranks its planner's grasps by (no Drake import).

Each contact is a point with friction: its force may lie anywhere in a Coulomb cone
of half-angle atan(mu) about the inward normal, approximated by ``edges`` generators of
unit normal component. A generator f at point p gives the wrench (f, (p - c) x f / rho)
about the object's centre c, torques divided by the radius rho so that forces and
torques are commensurate. Epsilon is the radius of the largest ball about the origin
inside the convex hull of all generators' wrenches: the smallest wrench, over all
directions, that the grasp can resist with unit total normal force. Zero if the hull
does not contain the origin in its interior (the grasp cannot resist every wrench).

Ferrari, C. and Canny, J. (1992), "Planning optimal grasps", ICRA; Miller, A. and Allen,
P. (2004), "GraspIt!: a versatile simulator for robotic grasping", IEEE RAM.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..objects.shell import contact_solid

#: Friction of the GraspIt!-style baseline's quality (the benchmark's, DexGraspBench's).
DEFAULT_FRICTION = 0.6
#: Generators per friction cone (GraspIt! uses 8).
DEFAULT_CONE_EDGES = 8


def tangent_basis(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents per unit normal.

    Args:
        normals: (k, 3) unit vectors.
    Returns:
        t1, t2: (k, 3) each, with (t1, t2, normal) right-handed and orthonormal.
    """
    n = np.asarray(normals, float)
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(n, t1)


def contact_wrenches(points: np.ndarray, normals: np.ndarray, centre: np.ndarray,
                     *, mu: float = DEFAULT_FRICTION, edges: int = DEFAULT_CONE_EDGES,
                     torque_radius: float | None = None) -> np.ndarray:
    """The friction cones' generator wrenches.

    Args:
        points: (k, 3) contact points; normals: (k, 3) unit normals into the object.
        centre: (3,) the point torques are taken about (the object's centre of mass).
        mu: Coulomb friction; 0 gives one generator per contact, the normal.
        edges: generators per cone.
        torque_radius: rho (m); None: the largest distance from the centre to a contact.
    Returns:
        (k * edges, 6) wrenches (force, torque / rho); (k, 6) when mu is 0.
    """
    p = np.asarray(points, float).reshape(-1, 3)
    n = np.asarray(normals, float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    r = p - np.asarray(centre, float)
    rho = torque_radius or float(np.linalg.norm(r, axis=1).max()) or 1.0
    if mu == 0:
        forces, arms = n, r
    else:
        t1, t2 = tangent_basis(n)
        a = 2 * np.pi * np.arange(edges) / edges
        forces = (n[:, None] + mu * (np.cos(a)[None, :, None] * t1[:, None]
                                     + np.sin(a)[None, :, None] * t2[:, None])).reshape(-1, 3)
        arms = np.repeat(r, edges, axis=0)
    return np.hstack([forces, np.cross(arms, forces) / rho])


def epsilon_from_wrenches(wrenches: np.ndarray) -> float:
    """Radius of the largest origin-centred ball inside the hull of ``wrenches`` (m, 6);
    0 when the origin is not interior (too few, flat or one-sided wrenches)."""
    w = np.asarray(wrenches, float)
    if len(w) < 7 or np.linalg.matrix_rank(w - w.mean(axis=0), tol=1e-9) < 6:
        return 0.0
    try:
        hull = ConvexHull(w)
    except QhullError:
        return 0.0
    # Facets: normal . x + offset <= 0 inside; the origin's distance to each is -offset.
    return float(max(0.0, (-hull.equations[:, -1]).min()))


def epsilon_quality(points: np.ndarray, normals: np.ndarray, centre: np.ndarray,
                    *, mu: float = DEFAULT_FRICTION, edges: int = DEFAULT_CONE_EDGES,
                    torque_radius: float | None = None) -> float:
    """Ferrari-Canny epsilon of point contacts with friction (see the module docstring).

    Args: as :func:`contact_wrenches`. Returns: epsilon >= 0 (0: not force closure).
    """
    if len(np.asarray(points).reshape(-1, 3)) == 0:
        return 0.0
    return epsilon_from_wrenches(contact_wrenches(points, normals, centre, mu=mu, edges=edges,
                                                  torque_radius=torque_radius))


def contact_normals_from_mesh(mesh, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The nearest surface points of a mesh and its inward face normals there.

    Args:
        mesh: a trimesh.Trimesh (outward normals); points: (k, 3) contact points.
    Returns:
        (k, 3) surface points, (k, 3) unit inward normals.
    """
    from trimesh.proximity import closest_point

    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) == 0:
        return p, p.copy()
    surface, _, faces = closest_point(mesh, p)
    return surface, -np.asarray(mesh.face_normals)[faces]


def object_centre_and_radius(mesh) -> tuple[np.ndarray, float]:
    """The point torques are taken about (the centre of mass of a closed mesh, else the
    area centroid) and the largest distance from it to the mesh (epsilon's torque
    scale, GraspIt!'s object radius)."""
    centre = np.asarray(mesh.center_mass if mesh.is_volume else mesh.centroid, float)
    return centre, float(np.linalg.norm(mesh.vertices - centre, axis=1).max())


def grasp_epsilon(mesh, contact_points, mu: float = DEFAULT_FRICTION,
                  centre_and_radius: tuple[np.ndarray, float] | None = None) -> float:
    """The epsilon quality of a grasp's contacts on a mesh: each contact moved to the
    nearest surface point of the mesh's contact solid (``objects.shell.contact_solid``: an
    open mesh's sheet, whose back has its own normals) with its inward face normal, torques
    about the object's centre over its radius.

    Args:
        mesh: the object (trimesh.Trimesh); contact_points: (k, 3) contact points.
        centre_and_radius: :func:`object_centre_and_radius` of ``mesh``, if already known.
    """
    centre, radius = centre_and_radius or object_centre_and_radius(mesh)
    surface, normals = contact_normals_from_mesh(contact_solid(mesh),
                                                 np.reshape(contact_points, (-1, 3)))
    return epsilon_quality(surface, normals, centre, mu=mu, torque_radius=radius)

