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


#: The most points a mesh input is sampled with by default (``SamplingParams.points_cap``):
#: the resolution rule (:func:`sample_to_show_holes`) asks for more only on objects about a
#: metre across.
DENSE_POINTS_CAP = 40_000
#: The finger whose holes a mesh input is sampled to show by default: the BH8-280's (its
#: ``hand.barrett_sdf.FINGER_THICKNESS``, tested equal; a run passes its own hand's).
DEFAULT_FINGER_THICKNESS = 0.018


@dataclass(frozen=True)
class SamplingParams:
    """How a mesh input is sampled into a cloud (a cloud given as a file is used as it is).

    Attributes:
        points: how many points (N); None (the default): as many as the resolution rule
            asks (:func:`sample_to_show_holes`: enough that no hole a finger passes is
            filled at the cloud's own scale), from the paper's 2100 up to ``points_cap``.
        noise: standard deviation of the Gaussian noise per coordinate (m).
        seed: the sampling and noise seed.
        points_cap: the resolution rule's most points.
    """

    points: int | None = None
    noise: float = 0.0
    seed: int = 0
    points_cap: int = DENSE_POINTS_CAP

    def __post_init__(self):
        if self.points is not None:
            check_setting("points", self.points, minimum=1, integer=True)
        check_setting("noise", self.noise, minimum=0)
        check_setting("seed", self.seed, minimum=0, integer=True)
        check_setting("points_cap", self.points_cap, minimum=1, integer=True)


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

    Example:
        >>> from drake_holegrasp.objects import make_object
        >>> sample_surface(make_object("torus"), 500, noise=0.003, seed=1).shape
        (500, 3)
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


#: How far above the rule's estimate to sample, so one round usually suffices (the scale's
#: neighbour distance falls a little slower than 1 / sqrt(N) once noise thickens the shell).
_MARGIN = 1.1


@dataclass(frozen=True)
class DenseSample:
    """A mesh sampled densely enough to show its finger-sized holes.

    Attributes:
        points: (N, 3) the cloud.
        count: N.
        smallest_hole: the narrowest hole (m across) the cloud's own scale shows.
        shows_finger_holes: ``smallest_hole`` is at most the finger's thickness.
        why: one line: the count, and the rule or the cap that set it.
    """

    points: np.ndarray
    count: int
    smallest_hole: float
    shows_finger_holes: bool
    why: str


def sample_to_show_holes(mesh: trimesh.Trimesh, finger_thickness: float, noise: float = 0.0,
                         seed: int = 0, *, start: int = DEFAULT_POINTS,
                         cap: int = DENSE_POINTS_CAP, rounds: int = 4,
                         given: bool = False) -> DenseSample:
    """Sample ``mesh`` with enough points that its cloud's own scale (topology.scale's
    ``spacing_max_edge``) cannot fill a hole a finger of ``finger_thickness`` (m) passes:
    the smallest hole a complex at that scale shows (2 e / sqrt 3) is at most the finger.

    Starts at ``start`` points (never fewer, unless ``cap`` is lower) and grows the count
    by the scale's 1 / sqrt(N) law until the rule holds or ``cap`` is reached (at most
    ``rounds`` resamplings); each count's cloud is :func:`sample_surface`'s for that count,
    ``noise`` and ``seed``. ``given``: ``start`` points exactly (a count the user gave),
    with the same verdict on whether they show every finger-sized hole.

    A denser cloud's scale can come down to a thin wall's thickness, where the complex tears
    everywhere (thousands of classes, which the exact basis would take minutes over): a count
    whose complex has more than ``TORN_CLASSES`` classes of H1 is halved back towards
    ``start`` until it has not, and the answer says so.
    """
    from ..topology.scale import smallest_hole, spacing_max_edge

    check_setting("finger_thickness", finger_thickness, minimum=0, above=True)
    if given:
        cap = start
    start = count = min(int(start), int(cap))
    for _ in range(rounds + 1):
        points = sample_surface(mesh, count, noise, seed)
        hole = smallest_hole(spacing_max_edge(points))
        if hole <= finger_thickness or count >= cap:
            break
        count = min(int(cap), max(count + 1, int(np.ceil(
            count * _MARGIN * (hole / finger_thickness) ** 2))))
    torn = None
    if count > start:
        points, count, torn = _untorn(mesh, points, count, start, noise, seed)
        hole = smallest_hole(spacing_max_edge(points))
    shows = bool(hole <= finger_thickness)
    return DenseSample(points, count, hole, shows,
                       _why(count, start, hole, finger_thickness, given=given, torn=torn))


def sample_mesh(mesh: trimesh.Trimesh, finger_thickness: float = DEFAULT_FINGER_THICKNESS,
                *, points: int | None = None, noise: float = 0.0, seed: int = 0,
                cap: int = DENSE_POINTS_CAP) -> DenseSample:
    """``mesh`` sampled as a run asks: exactly ``points`` points, or (None) as many as the
    resolution rule asks for a finger of ``finger_thickness`` (:func:`sample_to_show_holes`,
    at most ``cap``); either way with the verdict on the finger-sized holes."""
    given = points is not None
    return sample_to_show_holes(mesh, finger_thickness, noise, seed,
                                start=points if given else DEFAULT_POINTS, cap=cap,
                                given=given)


#: A complex with more classes of H1 than this is torn everywhere, not showing holes (the
#: densest finger-sized sets have tens: a spoked wheel 25, a chair 7).
TORN_CLASSES = 200


def _untorn(mesh, points: np.ndarray, count: int, start: int, noise: float,
            seed: int) -> tuple[np.ndarray, int, tuple[int, int] | None]:
    """(the cloud, its count, (the torn count, its classes) or None): ``count`` halved back
    towards ``start`` while its complex is torn (more than TORN_CLASSES classes)."""
    from ..topology.scale import filtered_delaunay

    torn = None
    for _ in range(4):
        classes = filtered_delaunay(points).betti[1]
        if classes <= TORN_CLASSES or count <= start:
            break
        torn = torn or (count, classes)
        count = max(start, (count + start) // 2)
        points = sample_surface(mesh, count, noise, seed)
    return points, count, torn


def _why(count: int, start: int, hole: float, finger: float, *, given: bool,
         torn: tuple[int, int] | None) -> str:
    """One line: how many points a mesh was sampled with, and why."""
    if given and hole <= finger:
        why = f"{count} points (as given; they show every hole over {hole:.3f} m across)"
    elif count == start and hole <= finger and torn is None:
        why = f"{count} points (the default; they show every hole over {hole:.3f} m across)"
    elif hole <= finger:
        why = (f"{count} points: enough to show every hole a {finger:.3f} m finger passes "
               f"(holes over {hole:.3f} m across)")
    else:
        needed = int(np.ceil(count * _MARGIN * (hole / finger) ** 2))
        limit = ("as given" if given else "backed off" if torn else "the cap")
        why = (f"{count} points ({limit}): holes narrower than {hole:.3f} m across may be "
               f"filled, wider than the {finger:.3f} m finger; about {needed} points would "
               "show every one")
    if torn is not None:
        why += (f" ({torn[0]} points tore the surface into {torn[1]} classes of H1: the "
                "scale came down to a thin wall's thickness)")
    return why
