"""Point clouds sampled from meshes, with sensor-like Gaussian noise.

The sample is our own (numpy's generator, area-weighted faces), not a mesh library's, so the
same mesh and seed give the same cloud whatever trimesh version is installed. A built-in
object's mesh carries its :class:`~.solid.Solid`, and its cloud is drawn from the solid's parts,
so it does not depend on how the boolean engine triangulated the mesh either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..errors import ObjectError, check_setting
from ..topology.triangles import sample_triangles
from .solid import Solid

#: Points sampled from a mesh by default: the paper's clouds (Section V).
DEFAULT_POINTS = 2100
#: The sensor noise of the paper's experiments (m, per coordinate).
PAPER_NOISE = 0.003


@dataclass(frozen=True)
class SamplingParams:
    """How a mesh input is sampled into a cloud (a cloud given as a file is used as it is).

    Attributes:
        points: how many points (N).
        noise: standard deviation of the Gaussian noise per coordinate (m).
        seed: the sampling and noise seed.
    """

    points: int = DEFAULT_POINTS
    noise: float = 0.0
    seed: int = 0

    def __post_init__(self):
        check_setting("points", self.points, minimum=1, integer=True)
        check_setting("noise", self.noise, minimum=0)
        check_setting("seed", self.seed, minimum=0, integer=True)


#: A noise above this fraction of the object's size leaves nothing of its shape to sample.
MAX_NOISE_FRACTION = 0.25


def sample_surface(
    mesh: trimesh.Trimesh, num_points: int, noise: float = 0.0, seed: int = 0
) -> np.ndarray:
    """Uniform (area-weighted) surface samples with isotropic Gaussian noise.

    Args:
        mesh: the surface to sample.
        num_points: number of points N (> 0).
        noise: standard deviation of the noise per coordinate (m); the paper uses 0.003.
        seed: random seed; the same seed gives the same cloud.

    Returns:
        (N, 3) float64 points.
    """
    num_points = int(num_points)
    if num_points <= 0:
        raise ObjectError(f"num_points must be positive, got {num_points}")
    if noise < 0 or not np.isfinite(noise):
        raise ObjectError(f"noise must be a non-negative standard deviation, got {noise}")
    size = float(np.max(mesh.extents))
    if noise > MAX_NOISE_FRACTION * size:
        raise ObjectError(
            f"noise {noise:g} m is more than {MAX_NOISE_FRACTION:g} x the object's size "
            f"({size:.3g} m across): the cloud would show nothing of its shape; give the noise in "
            "metres (the paper's is 0.003), or check --scale and --units")
    rng = np.random.default_rng(seed)
    solid = _solid_of(mesh)
    if solid is not None:
        pts = solid.sample_surface(num_points, rng)
    else:
        pts, _ = sample_triangles(np.asarray(mesh.vertices, dtype=np.float64),
                                  np.asarray(mesh.faces), num_points, rng)
    if noise > 0:
        # Its own stream: the same seed with another noise moves the same points.
        pts = pts + np.random.default_rng(seed).normal(0.0, noise, pts.shape)
    return pts


def _solid_of(mesh: trimesh.Trimesh) -> Solid | None:
    """The solid a built-in mesh was made from, if the mesh has not moved since."""
    solid, bounds = mesh.metadata.get("solid"), mesh.metadata.get("solid_bounds")
    if isinstance(solid, Solid) and bounds is not None and np.allclose(mesh.bounds, bounds,
                                                                        rtol=0, atol=1e-9):
        return solid
    return None
