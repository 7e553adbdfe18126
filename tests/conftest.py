"""Shared fixtures: small point clouds with known topology."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest


def ring(n: int, radius: float, centre=(0.0, 0.0, 0.0), normal_axis: int = 2, jitter=0.0,
         rng=None) -> np.ndarray:
    """n points on a circle in the plane orthogonal to ``normal_axis``."""
    t = 2 * np.pi * np.arange(n) / n
    pts = np.zeros((n, 3))
    axes = [a for a in range(3) if a != normal_axis]
    pts[:, axes[0]] = radius * np.cos(t)
    pts[:, axes[1]] = radius * np.sin(t)
    if jitter:
        pts += (rng or np.random.default_rng(0)).normal(0, jitter, pts.shape)
    return pts + np.asarray(centre)


def torus_points(n: int, big: float, small: float, seed: int = 0, noise: float = 0.0):
    """Points on a torus surface (area-uniform by rejection)."""
    rng = np.random.default_rng(seed)
    out = []
    while sum(len(o) for o in out) < n:
        u = rng.uniform(0, 2 * np.pi, 4 * n)
        v = rng.uniform(0, 2 * np.pi, 4 * n)
        keep = rng.uniform(0, big + small, 4 * n) < big + small * np.cos(v)
        u, v = u[keep], v[keep]
        out.append(np.stack([(big + small * np.cos(v)) * np.cos(u),
                             (big + small * np.cos(v)) * np.sin(u), small * np.sin(v)], 1))
    pts = np.concatenate(out)[:n]
    return pts + (rng.normal(0, noise, pts.shape) if noise else 0)


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(12345)


def complex_from_triangles(points: np.ndarray, triangles: np.ndarray):
    """A 2-D SimplicialComplex from explicit triangles (Betti numbers by gudhi)."""
    from oracle import gudhi_betti_of

    from drake_holegrasp.topology.complex import SimplicialComplex

    tris = np.sort(np.asarray(triangles, dtype=np.int64), axis=1)
    tris = np.unique(tris, axis=0)
    all_edges = np.concatenate([tris[:, [0, 1]], tris[:, [0, 2]], tris[:, [1, 2]]])
    edges, inverse = np.unique(all_edges, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    f = len(tris)
    tri_edges = np.stack([inverse[:f], inverse[f:2 * f], inverse[2 * f:]], axis=1)
    betti = tuple(gudhi_betti_of(len(points), edges, tris, np.zeros((0, 4), dtype=int)))
    return SimplicialComplex(points=np.asarray(points, float), edges=edges, triangles=tris,
                             tetrahedra=np.zeros((0, 4), dtype=np.int64),
                             triangle_edges=tri_edges, max_edge=float("inf"), betti=betti)


def grid_torus(nu: int, nv: int, big: float, small: float, jitter: float = 0.0, seed: int = 0):
    """A triangulated torus surface on an nu x nv grid (b = 1, 2, 1)."""
    u = 2 * np.pi * np.arange(nu) / nu
    v = 2 * np.pi * np.arange(nv) / nv
    uu, vv = np.meshgrid(u, v, indexing="ij")
    pts = np.stack([(big + small * np.cos(vv)) * np.cos(uu),
                    (big + small * np.cos(vv)) * np.sin(uu), small * np.sin(vv)], -1)
    pts = pts.reshape(-1, 3) + np.random.default_rng(seed).normal(0, jitter, (nu * nv, 3))
    idx = np.arange(nu * nv).reshape(nu, nv)
    a = idx
    b = np.roll(idx, -1, axis=0)
    c = np.roll(np.roll(idx, -1, axis=0), -1, axis=1)
    d = np.roll(idx, -1, axis=1)
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                           np.stack([a, c, d], -1).reshape(-1, 3)])
    return complex_from_triangles(pts, tris)


def assert_plot(path) -> None:
    """``path`` is a PNG picture with something drawn on it (not a blank canvas)."""
    import matplotlib.image

    image = matplotlib.image.imread(str(path))
    assert image.ndim == 3 and min(image.shape[:2]) >= 100, image.shape
    # A plot has axes, text and data: many distinct colours, not one flat fill.
    colours = np.unique(image.reshape(-1, image.shape[2]).round(2), axis=0)
    assert len(colours) >= 8, f"{path}: only {len(colours)} colours"


def assert_recording(path) -> None:
    """``path`` is a self-contained Meshcat recording: HTML with a replayable animation."""
    import base64
    import re

    html = path.read_text()
    assert "<html" in html.lower()
    blobs = re.findall(r"base64,([A-Za-z0-9+/=]+)", html)
    assert b"set_animation" in b"".join(base64.b64decode(b) for b in blobs)


FIXTURES = Path(__file__).resolve().parent / "fixtures"


def fixture_cloud(name: str) -> np.ndarray:
    """A committed fixture cloud (``tests/fixtures/make_fixtures.py`` says how it was made)."""
    return np.load(FIXTURES / name)


def assert_share(outcomes, at_least: float, what: str) -> None:
    """A count claim over seeds: at least ``at_least`` of ``outcomes`` hold (margin printed).

    Args:
        outcomes: one bool per seed (or size).
        at_least: the share claimed, in [0, 1].
        what: what was counted, for the message.
    """
    outcomes = list(outcomes)
    need = int(np.ceil(at_least * len(outcomes)))
    got = int(sum(outcomes))
    print(f"{what}: {got} of {len(outcomes)} (claimed >= {need}, margin {got - need:+d})")
    assert got >= need, f"{what}: only {got} of {len(outcomes)}, claimed >= {need}"


#: A URDF model of a ring: its collision mesh ``torus_mm.obj`` (in millimetres, the file beside
#: it) 0.1 m along x and turned a quarter about x, with a mass of 0.2 kg.
RING_URDF = """<?xml version="1.0"?>
<robot name="ring">
  <link name="base">
    <inertial><mass value="0.2"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0"
      iyz="0"/></inertial>
    <collision><origin xyz="0.1 0 0" rpy="1.5707963 0 0"/>
      <geometry><mesh filename="torus_mm.obj" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
</robot>
"""


def headless_dom(page: Path, profile: Path, timeout: float = 180) -> tuple[str, str]:
    """(the DOM headless Chromium dumps of ``page`` once its scripts have run, Chromium's
    stderr); skips the test where Chromium is not installed."""
    import shutil
    import subprocess

    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("chromium is not installed (.ci/run installs Debian's chromium)")
    proc = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={profile}", "--virtual-time-budget=3000", "--dump-dom",
         f"file://{page}"], capture_output=True, text=True, timeout=timeout)
    return proc.stdout, proc.stderr
