"""Point cloud -> filtered Delaunay complex -> exact loops, with timings.

The one call behind ``holegrasp loops`` and the ``LoopExtractor`` system.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .complex import SimplicialComplex
from .errors import ComplexParameterError, SettingError, check_setting
from .holes import DEFAULT_HOLE_RATIO, hole_evidence
from .homology import Loop, resample_loop, shortest_homology_basis
from .persistence import persistence_ratio
from .scale import (
    DEFAULT_MAX_EDGE,
    MAX_EDGE_MODES,
    SPACING_NEIGHBOUR,
    filtered_delaunay,
    neighbour_distances,
    smallest_hole,
)

#: ``holes`` modes of compute_loops: drop the tears (the default), or keep every class.
HOLE_MODES = ("holes", "all")

DEFAULT_MAX_SEGMENT = 0.015  # m, refined loops: the Barrett finger is 18 mm thick

log = logging.getLogger(__name__)


@dataclass
class LoopResult:
    """Loops of a point cloud.

    Attributes:
        complex: the filtered Delaunay complex.
        loops: exact shortest basis of H1 (shortest first).
        refined: each loop resampled to at most ``max_segment`` per segment
            (for grasp frames); the exact loop keeps its place in ``loops``.
        max_segment: the resampling length used for ``refined``.
        timings: seconds per stage.
        min_persistence: the death / birth ratio below which loops were dropped (None:
            none were).
        dropped: how many loops that filter dropped (tears in a sparse surface).
        holes: "holes" (tears dropped by the empty-disc test) or "all" (every class).
        hole_ratio: the empty-disc test's ratio.
        tears: how many loops the empty-disc test dropped as tears.
        spacing: the cloud's median nearest-neighbour spacing (m).
        neighbour_distance: its median distance to the 6th nearest neighbour (m), which the
            default scale is a multiple of.
        local: the complex was cut at each edge's own density (the "local" scale);
            ``complex.max_edge`` is then the cut at the median density.
    """

    complex: SimplicialComplex
    loops: list[Loop]
    refined: list[np.ndarray]
    max_segment: float
    timings: dict[str, float] = field(default_factory=dict)
    min_persistence: float | None = None
    dropped: int = 0
    holes: str = "holes"
    hole_ratio: float = DEFAULT_HOLE_RATIO
    tears: int = 0
    spacing: float = float("nan")
    neighbour_distance: float = float("nan")
    local: bool = False

    @property
    def smallest_hole(self) -> float:
        """The narrowest hole (m across) the complex can show (topology.complex.smallest_hole)."""
        return smallest_hole(self.complex.max_edge)

    @property
    def message(self) -> str:
        b = self.complex.betti
        dropped = (f"; dropped {self.dropped} short-lived loop(s) (death / birth < "
                   f"{self.min_persistence:g}: tears in the sampled surface)"
                   if self.dropped else "")
        if self.tears:
            dropped += (f"; dropped {self.tears} tear(s) (an empty disc under "
                        f"{self.hole_ratio:g} x the point spacing, or one inside the solid; "
                        "--holes all keeps them)")
        if not self.loops:
            return (
                f"no loop found: the complex has Betti numbers {list(b)} (b1 = 0), so the "
                "object shows no hole at this max_edge; try a smaller --max-edge or more points"
            ) if not (self.dropped or self.tears) else (
                f"no loop kept{dropped}; Betti numbers {list(b)}")
        return f"{len(self.loops)} loop(s); Betti numbers {list(b)}{dropped}"

    @property
    def scale_note(self) -> str:
        """The scale the complex was built at, and what it cannot show."""
        factor = self.complex.max_edge / self.neighbour_distance
        if self.local:
            return (f"local scale: each edge cut at {factor:.1f} x its sparser end's distance to "
                    f"its {SPACING_NEIGHBOUR}th neighbour ({self.complex.max_edge:.4f} m at the "
                    f"median density): holes narrower than {self.smallest_hole:.3f} m across are "
                    "filled there, wider ones where the cloud is sparser")
        return (f"max edge {self.complex.max_edge:.4f} m ({factor:.1f} x the median distance "
                f"{self.neighbour_distance:.4f} m to the {SPACING_NEIGHBOUR}th neighbour): holes "
                f"narrower than {self.smallest_hole:.3f} m across are filled")

    def to_json(self) -> dict:
        return {
            "num_points": int(len(self.complex.points)),
            "max_edge": float(self.complex.max_edge),
            "local_scale": bool(self.local),
            "spacing": float(self.spacing),
            "neighbour_distance": float(self.neighbour_distance),
            "smallest_hole": float(self.smallest_hole),
            "complex": self.complex.sizes(),
            "betti": [int(x) for x in self.complex.betti],
            "betti_unfilled": [int(x) for x in (self.complex.betti_unfilled
                                                or self.complex.betti)],
            "voids_filled": int(self.complex.voids_filled),
            "min_persistence": self.min_persistence,
            "dropped_loops": int(self.dropped),
            "holes": self.holes,
            "hole_ratio": float(self.hole_ratio),
            "dropped_tears": int(self.tears),
            "loops": [lp.to_json() for lp in self.loops],
            "refined_loops": {
                "max_segment": float(self.max_segment),
                "points": [r.tolist() for r in self.refined],
            },
            "timings": {k: float(v) for k, v in self.timings.items()},
        }


def _check_filters(min_persistence, holes: str, hole_ratio: float) -> None:
    if min_persistence is not None and not (np.isfinite(min_persistence)
                                            and min_persistence >= 1.0):
        raise ComplexParameterError(
            f"min_persistence is a death / birth ratio of at least 1, got {min_persistence}")
    if holes not in HOLE_MODES:
        raise ComplexParameterError(f"holes must be one of {', '.join(HOLE_MODES)}, got "
                                    f"{holes!r}")
    if not (np.isfinite(hole_ratio) and hole_ratio > 0):
        raise ComplexParameterError(f"hole_ratio must be a positive number, got {hole_ratio}")


def _persistent(loops: list[Loop], min_persistence: float | None) -> list[Loop]:
    """The loops whose bar has death / birth >= min_persistence, the most persistent always."""
    if min_persistence is None or not loops:
        return loops
    ratio = persistence_ratio([lp.birth for lp in loops], [lp.death for lp in loops])
    keep = ratio >= min_persistence
    if not keep.any():
        log.warning("no loop reaches min_persistence %g (the largest death / birth ratio is "
                    "%.3g); the most persistent loop is kept", min_persistence, ratio.max())
    keep[np.argmax(ratio)] = True
    return [lp for lp, k in zip(loops, keep) if k]


@dataclass(frozen=True)
class LoopSettings:
    """How the loops of a cloud are computed: the one place their defaults are defined
    (``GraspConfig.loops``, the LoopExtractor and
    :func:`~drake_holegrasp.topology.loop_set.compute_loop_set` take one, and
    :func:`compute_loops`'s keyword defaults are these).

    Attributes:
        max_edge: the filtered Delaunay complex keeps edges up to this long (m), or a named
            scale resolved per cloud: "spacing" (the default, 2.5 x the median 6th-neighbour
            distance), "local" (that rule at each edge's own density, for clouds whose density
            varies: a depth view, a scan) or "auto" (from persistence).
        max_segment: segment length of the refined loops (m).
        fill_voids: loops of the solid (enclosed voids filled); False: the raw complex.
        min_persistence: drop loops whose death / birth ratio is below this (None: keep);
            the most persistent loop is always kept (with a warning if it is below).
        holes: ``"holes"`` drops the tears of a sparse surface by the empty-disc test
            (topology.holes); ``"all"`` keeps every class of H1.
        hole_ratio: the empty-disc test's threshold (aperture / local point spacing).
    """

    max_edge: float | str = DEFAULT_MAX_EDGE
    max_segment: float = DEFAULT_MAX_SEGMENT
    fill_voids: bool = True
    min_persistence: float | None = None
    holes: str = "holes"
    hole_ratio: float = DEFAULT_HOLE_RATIO

    def __post_init__(self):
        if not (isinstance(self.max_edge, str) and self.max_edge in MAX_EDGE_MODES):
            if isinstance(self.max_edge, str):
                raise SettingError(f"max_edge must be a length (m) or one of "
                                   f"{', '.join(MAX_EDGE_MODES)}, got {self.max_edge!r}")
            check_setting("max_edge", self.max_edge, minimum=0, above=True)
        check_setting("max_segment", self.max_segment, minimum=0, above=True)
        check_setting("fill_voids", self.fill_voids, flag=True)
        check_setting("min_persistence", self.min_persistence, minimum=0, above=True,
                      optional=True)
        if self.holes not in HOLE_MODES:
            raise SettingError(f"holes must be one of {', '.join(HOLE_MODES)}, "
                               f"got {self.holes!r}")
        check_setting("hole_ratio", self.hole_ratio, minimum=0, above=True)

    def options(self) -> dict:
        """The settings as :func:`compute_loops` takes them (keyword arguments)."""
        return asdict(self)



def compute_loops(
    points,
    *, max_edge: float | str = LoopSettings.max_edge,
    max_segment: float = LoopSettings.max_segment,
    compute_persistence: bool = True,
    fill_voids: bool = LoopSettings.fill_voids,
    min_persistence: float | None = LoopSettings.min_persistence,
    holes: str = LoopSettings.holes,
    hole_ratio: float = LoopSettings.hole_ratio,
) -> LoopResult:
    """Loops of a point cloud: an exact shortest basis of H1 of its filtered complex.

    Args:
        points: (N, 3) point cloud (m).
        max_edge: the complex's edge threshold (m), or "spacing" (the default:
            ``topology.scale.SPACING_FACTOR`` times the median distance to the 6th nearest
            neighbour), "local" (that rule at each edge's own density) or "auto" (from
            persistence); see topology.scale.resolve_max_edge.
        max_segment: segment length of the refined loops (m).
        compute_persistence: also compute each loop's death in the filtration.
        fill_voids: fill the voids the complex encloses first, so the loops are those
            of the solid (False: the paper's raw complex; see filtered_delaunay).
        min_persistence: drop loops whose bar lives less than this many times as long
            as it took to form (death / birth): holes in an undersampled surface, not in
            the object. The most persistent loop is always kept (a cloud that shows
            loops shows at least its clearest hole). None keeps every loop. The loops
            kept are still the shortest basis's; the dropped classes are not replaced.
        holes: "holes" keeps the loops that go round a hole by the empty-disc test
            (topology.holes: the largest empty ball on the loop's spanning disc is at least
            ``hole_ratio`` times the local point spacing, and with ``fill_voids`` not inside
            the solid) and drops the tears; "all" keeps every class (with ``Loop.hole``).
        hole_ratio: the empty-disc test's threshold.

    Raises:
        PointCloudError, ComplexParameterError: for bad input (see filtered_delaunay).

    Example:
        >>> from drake_holegrasp.objects import make_object, sample_surface
        >>> points = sample_surface(make_object("torus"), 2100, noise=0.003, seed=0)
        >>> result = compute_loops(points)
        >>> len(result.loops), round(result.loops[0].length, 1)  # the ring's hole, 0.43 m round
        (1, 0.4)
    """
    _check_filters(min_persistence, holes, hole_ratio)
    t0 = time.perf_counter()
    cx = filtered_delaunay(points, max_edge, fill_voids)
    spacing, sixth = neighbour_distances(cx.points, (1, SPACING_NEIGHBOUR))
    if len(cx.edges) == 0:
        raise ComplexParameterError(
            f"no two points are within max_edge = {cx.max_edge:.3g} m of each other (the median "
            f"nearest-neighbour spacing is {spacing:.3g} m), so the complex has no edges: "
            "use a larger --max-edge or a denser cloud, or check --units and --scale")
    t1 = time.perf_counter()
    basis = shortest_homology_basis(
        cx, compute_persistence=compute_persistence or min_persistence is not None)
    loops = _persistent(basis.loops, min_persistence)
    kept = len(loops)
    t_holes = time.perf_counter()
    evidence = hole_evidence(cx.points, [lp.points for lp in loops], solid=fill_voids)
    loops = [replace(lp, hole=e) for lp, e in zip(loops, evidence)
             if holes == "all" or e.is_hole(hole_ratio)]
    t2 = time.perf_counter()
    refined = [resample_loop(lp.points, max_segment) for lp in loops]
    timings = {"complex": t1 - t0, "loops": t2 - t1, "loops.holes": t2 - t_holes,
               **{f"loops.{k}": v for k, v in basis.timings.items()}}
    return LoopResult(cx, loops, refined, max_segment, timings, min_persistence,
                      len(basis.loops) - kept, holes, hole_ratio, kept - len(loops), spacing,
                      sixth, max_edge == "local")
