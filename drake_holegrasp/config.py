"""Every default of a grasp run, in one dataclass that the CLI, Procedure 1 and the
grasp diagram all read.

Each number is defined once, next to the code it belongs to (the complex's edge
cut-off in ``topology``, the clearance in ``grasping.planning``, ...); this module
gathers them so that a run is described by one value, recorded with its results.
No Drake import.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

from .grasping.hypotheses import DEFAULT_MIN_LOOP_LENGTH
from .grasping.planning import DEFAULT_CLEARANCE
from .grasping.start_pose import DEFAULT_STANDOFF
from .grasping.task_map import ControllerParams
from .topology import DEFAULT_MAX_EDGE
from .topology.holes import DEFAULT_HOLE_RATIO
from .topology.loops import DEFAULT_MAX_SEGMENT

#: The plant's discrete step (s). 10 ms gives the GLI >= 0.75 shares of 8 ms on the five
#: objects (within 3 points) and Meta-World's hoop, one hypothesis of 8 fewer on
#: pybullet's mug, at 77-92 % of the wall time; 8 ms gave those of 4 ms, and 4 ms those
#: of 2 ms (``benchmarks/tuning.py``). Two control periods fit in each step.
DEFAULT_TIME_STEP = 0.010
#: Period of the controller (s); the auto-grasp and the TorqueSwitch run at the plant step.
DEFAULT_CONTROL_PERIOD = 0.005
#: How Procedure 1 finishes a hypothesis (experiments.procedure1.Procedure1Config.finish).
FINISHES = ("best-of", "controller")


@dataclass(frozen=True)
class AutoGraspParams:
    """Settings of the auto-grasp.

    Attributes:
        approach_speed: palm speed along its normal until contact (m/s).
        max_travel: the approach gives up after this far (m).
        close_speed: motor speed while closing (rad/s); the BH8-280's motor closes a
            finger from flat to 140 deg in about a second.
        stall: motor lag (rad) that means the finger is blocked.
        period: update period (s); None: the plant's step (it acts on contacts and motor
            angles, which change only then).

    0.15 m/s and 2.4 rad/s give the outcomes of 0.05 m/s and 1.2 rad/s at half the
    simulated time (``benchmarks/tuning.py``).
    """

    approach_speed: float = 0.15
    max_travel: float = 0.12
    close_speed: float = 2.4
    stall: float = 0.3
    period: float | None = None


@dataclass(frozen=True)
class GraspConfig:
    """The settings of a grasp run, with their defaults.

    Attributes:
        max_edge: the filtered Delaunay complex keeps edges up to this long (m), or a named
            scale resolved per cloud: "spacing" (the default, 2.5 x the median 6th-neighbour
            distance) or "auto" (from persistence).
        max_segment: segment length of the refined loops (m).
        fill_voids: loops of the solid (enclosed voids filled); False: the raw complex.
        min_persistence: drop loops whose death / birth ratio is below this (None: keep).
        holes: ``"holes"`` drops the tears of a sparse surface by the empty-disc test
            (topology.holes); ``"all"`` keeps every class of H1.
        hole_ratio: the empty-disc test's threshold (aperture / local point spacing).
        min_loop_length: loops shorter than this cannot be grasped (m).
        clearance: the approach is obstructed by cloud points closer than this to the
            palm's path (m).
        standoff: start distance from the palm centre to the segment midpoint (m).
        footprint: None for the paper's single-line obstruction test, else the hand's
            half-widths (along V2, along T) for four more offset lines (m).
        approach_fallback: where the paper's approach to a segment is obstructed, take
            the freest unobstructed one turned a quarter turn either way, or reversed, in
            the segment's plane (``grasping.planning.FALLBACK_APPROACHES``); False: the
            paper's alone (the segment is rejected).
        potential_surface: what the controller's collision potential keeps the hand
            from: ``"object"``, the true mesh; ``"view"``, the cloud's filtered Delaunay
            surface (unsigned distance), all a robot has of a single view (the paper's
            Fig. 10). The obstruction test always uses the cloud's surface, and the
            physics always the true object.
        start_mode: ``"paper"``, the paper's start pose per segment; ``"sampled"``, the
            sampled power-grasp baseline's (grasping.baselines), seeded by ``start_seed``
            and the hypothesis.
        time_step: the plant's discrete step (s).
        control_period: the controller's period (s).
        motor_period: the finger motors' and clutches' (TorqueSwitch) update period (s);
            None: the plant's step.
        max_time: simulated-time limit per hypothesis (s).
        settle_time: simulated time after the last finger closed (s).
        controller: the Jacobian-transpose controller's parameters (gains, weights).
        auto_grasp: the approach and closing settings.
    """

    max_edge: float | str = DEFAULT_MAX_EDGE
    max_segment: float = DEFAULT_MAX_SEGMENT
    fill_voids: bool = True
    min_persistence: float | None = None
    holes: str = "holes"
    hole_ratio: float = DEFAULT_HOLE_RATIO
    min_loop_length: float = DEFAULT_MIN_LOOP_LENGTH
    clearance: float = DEFAULT_CLEARANCE
    standoff: float = DEFAULT_STANDOFF
    footprint: tuple[float, float] | None = None
    approach_fallback: bool = False
    potential_surface: str = "object"
    start_mode: str = "paper"
    start_seed: int = 0
    time_step: float = DEFAULT_TIME_STEP
    control_period: float = DEFAULT_CONTROL_PERIOD
    motor_period: float | None = None
    max_time: float = 25.0
    settle_time: float = 0.3
    controller: ControllerParams = field(default_factory=ControllerParams)
    auto_grasp: AutoGraspParams = field(default_factory=AutoGraspParams)

    def __post_init__(self):
        if self.start_mode not in ("paper", "sampled"):
            raise ValueError(f"GraspConfig.start_mode must be 'paper' or 'sampled', "
                             f"got {self.start_mode!r}")
        if self.potential_surface not in ("object", "view"):
            raise ValueError(f"GraspConfig.potential_surface must be 'object' or 'view', "
                             f"got {self.potential_surface!r}")

    def to_json(self) -> dict:
        """The settings as JSON-ready nested dicts (recorded beside the results)."""
        return asdict(self)


def straight_finish(config: GraspConfig) -> GraspConfig:
    """The approach-and-close finish of a config: no controller iterations (converged at
    once), the open flat hand, and an approach long enough to reach the target from the
    start pose; everything else as ``config``."""
    controller = replace(config.controller, max_iterations=0, preshape_fingers=0.0)
    auto = replace(config.auto_grasp, max_travel=config.standoff + 0.1)
    return replace(config, controller=controller, auto_grasp=auto)

