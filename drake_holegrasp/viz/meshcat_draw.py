"""Drawing point clouds, complexes and loops in Meshcat, and saving static HTML.

``Meshcat.StaticHtml()`` inlines three.js, so the files open offline in any browser.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, Rgba

from ..objects.cache import write_atomically
from ..objects.shapes import tube_mesh
from ..systems.loop_extractor import to_point_cloud

# Distinct loop colours (matplotlib's tab10), as RGB in [0, 1].
LOOP_COLOURS = np.array([
    [0.12, 0.47, 0.71], [1.00, 0.50, 0.05], [0.17, 0.63, 0.17], [0.84, 0.15, 0.16],
    [0.58, 0.40, 0.74], [0.55, 0.34, 0.29], [0.89, 0.47, 0.76], [0.50, 0.50, 0.50],
    [0.74, 0.74, 0.13], [0.09, 0.75, 0.81],
])


def loop_colour(i: int, alpha: float = 1.0) -> Rgba:
    """The colour of loop ``i`` in a scene (a cycle of distinct colours)."""
    r, g, b = LOOP_COLOURS[i % len(LOOP_COLOURS)]
    return Rgba(float(r), float(g), float(b), alpha)


def draw_points(meshcat: Meshcat, path: str, points: np.ndarray, *, point_size: float = 0.004,
                rgba: Rgba | None = None) -> None:
    """Draw an (N, 3) point cloud."""
    meshcat.SetObject(path, to_point_cloud(points), point_size=point_size,
                      rgba=rgba or Rgba(0.15, 0.15, 0.15, 1.0))


def draw_triangles(meshcat: Meshcat, path: str, points: np.ndarray, triangles: np.ndarray,
                   *, rgba: Rgba, wireframe: bool = False) -> None:
    """Draw triangles (F, 3) on vertices (N, 3)."""
    if len(triangles) == 0:
        return
    used, faces = np.unique(triangles, return_inverse=True)
    meshcat.SetTriangleMesh(
        path,
        np.asfortranarray(points[used].T, dtype=np.float64),
        np.asfortranarray(faces.reshape(-1, 3).T, dtype=np.int32),
        rgba=rgba,
        wireframe=wireframe,
    )


def draw_polyline(meshcat: Meshcat, path: str, points: np.ndarray, rgba: Rgba,
                  *, closed: bool = False, line_width: float = 4.0) -> None:
    """Draw a polyline (k, 3), optionally closed."""
    pts = np.asarray(points, dtype=np.float64)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    meshcat.SetLine(path, np.asfortranarray(pts.T), line_width=line_width, rgba=rgba)


def draw_tube(meshcat: Meshcat, path: str, points: np.ndarray, radius: float, *, rgba: Rgba,
              closed: bool = True) -> None:
    """Draw a polyline as a tube mesh (WebGL ignores line widths, tubes stay visible)."""
    pts = np.asarray(points, dtype=float)
    if not closed:
        # A thin closed tube that runs out and back traces an open curve.
        pts = np.vstack([pts, pts[-2:0:-1] + 1e-6])
    mesh = tube_mesh(pts, radius, sides=8)
    meshcat.SetTriangleMesh(path, np.asfortranarray(mesh.vertices.T),
                            np.asfortranarray(mesh.faces.T.astype(np.int32)), rgba=rgba)


def look_at(meshcat: Meshcat, points: np.ndarray, distance_factor: float = 1.1,
            direction=(1.0, -1.2, 0.8)) -> None:
    """Point the default camera at a set of points from an oblique view; hide grid and axes."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    size = max(float(np.linalg.norm(hi - lo)), 0.05)
    d = np.asarray(direction, dtype=float)
    eye = centre + distance_factor * size * d / np.linalg.norm(d)
    meshcat.SetCameraPose(eye, centre)
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)


def draw_loops_scene(meshcat: Meshcat, points: np.ndarray, complex_, loops) -> None:
    """The scene of ``holegrasp loops --html``: points, the complex faintly, each loop."""
    draw_points(meshcat, "/holegrasp/points", points)
    draw_triangles(meshcat, "/holegrasp/complex", complex_.points,
                   complex_.boundary_triangles(), rgba=Rgba(0.55, 0.65, 0.8, 0.25))
    size = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    for i, lp in enumerate(loops):
        draw_tube(meshcat, f"/holegrasp/loops/{i}", lp.points, 0.006 * size, rgba=loop_colour(i))
    look_at(meshcat, points)


def write_html(meshcat: Meshcat, path) -> Path:
    """Save the current scene (and any published recording) as a self-contained HTML file,
    replaced atomically (a full disk leaves the old file, never half of the new)."""
    return write_atomically(path, meshcat.StaticHtml())
