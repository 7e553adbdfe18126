"""Area-uniform samples on triangles: the one sampler behind object clouds and hole discs."""

from __future__ import annotations

import numpy as np


def sample_triangles(vertices: np.ndarray, faces: np.ndarray, num: int,
                     rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Area-uniform samples on a triangle soup.

    Args:
        vertices: (V, 3) positions; faces: (F, 3) vertex indices.
        num: number of samples N.
        rng: the random generator (its stream alone decides the sample).

    Returns:
        (N, 3) points and (N,) the index of the face each lies on.
    """
    tri = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    cumulative = np.cumsum(area)
    face = np.searchsorted(cumulative, rng.random(num) * cumulative[-1], side="right")
    face = np.minimum(face, len(faces) - 1)
    uv = rng.random((num, 2))
    flip = uv.sum(axis=1) > 1.0
    uv[flip] = 1.0 - uv[flip]
    a, b, c = tri[face, 0], tri[face, 1], tri[face, 2]
    return a + uv[:, :1] * (b - a) + uv[:, 1:] * (c - a), face
