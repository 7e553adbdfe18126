"""Point clouds sampled from meshes, with sensor-like Gaussian noise."""

from __future__ import annotations

import numpy as np
import trimesh

from ..errors import ObjectError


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
    pts, _ = trimesh.sample.sample_surface(mesh, num_points, seed=seed)
    pts = np.asarray(pts, dtype=np.float64)
    if noise > 0:
        pts = pts + np.random.default_rng(seed).normal(0.0, noise, pts.shape)
    return pts
