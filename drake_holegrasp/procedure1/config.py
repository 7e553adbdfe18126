"""Procedure 1's settings: a GraspConfig (every setting of a grasp run) and the procedure's
own (its finish, its physics tests and its run limits), by composition. No Drake import."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from ..config import FINISHES, GraspConfig
from ..errors import SettingError, check_setting
from ..evaluation.protocols import ValidationParams
from ..objects.mass import DEFAULT_DENSITY


@dataclass(frozen=True)
class PhysicsTests:
    """Which physics tests judge Procedure 1's grasps, and the object they judge with.

    Attributes:
        score: give every simulated grasp its graded cage score, the escape load
            (evaluation.protocols.escape_load_protocol); hypotheses are ranked by it.
        cage: also run the physics cage test on every final grasp.
        validate: validate every final grasp with the benchmark's two protocols (our
            frictionless cage test and DexGraspBench's, evaluation.tester), on one shared
            diagram per object and worker.
        pick: run the pick test (evaluation.protocols.pick_protocol: lift 20 cm from the
            table, hold, shake) on every final grasp, as ``validation["pick"]``; needs the
            config's table (``scene.table``).
        object_mass: the object's mass for the tests (kg), e.g. from its model file;
            None: ``density`` times its volume.
        density: the object's density (kg/m^3), when ``object_mass`` is None.
        validation: the escape-load and cage-rule settings of the physics tests
            (``evaluation.protocols.ValidationParams``).
        confirm_top: the run's reference test on its top grasps by score, this many, in
            order until one passes: the cage test (``cage``'s), or on a table the pick test
            (what a robot will do with the grasp); the ranking then puts a grasp it passed
            first (0: off).
    """

    score: bool = True
    cage: bool = False
    validate: bool = False
    pick: bool = False
    object_mass: float | None = None
    density: float = DEFAULT_DENSITY
    validation: ValidationParams = field(default_factory=ValidationParams)
    confirm_top: int = 3

    def __post_init__(self):
        check_setting("confirm_top", self.confirm_top, minimum=0, integer=True)
        for name in ("score", "cage", "validate", "pick"):
            check_setting(name, getattr(self, name), flag=True)
        check_setting("object_mass", self.object_mass, minimum=0, above=True, optional=True)
        check_setting("density", self.density, minimum=0, above=True)


@dataclass(frozen=True)
class RunSettings:
    """How much of Procedure 1 runs, and what a resumed run does again.

    Attributes:
        max_hypotheses: run an evenly spaced subset of this many accepted hypotheses
            (quick runs); None runs them all.
        hypothesis_timeout: wall-time limit per hypothesis (s); one that runs longer is
            recorded as failed (needs a process or Dask engine).
        retry_failed: run again the hypotheses a resumed folder holds as failed (a
            timeout, a dead worker, an error); without it they stay failed.
    """

    max_hypotheses: int | None = None
    hypothesis_timeout: float | None = None
    retry_failed: bool = False

    def __post_init__(self):
        check_setting("max_hypotheses", self.max_hypotheses, minimum=1, integer=True,
                      optional=True)
        check_setting("hypothesis_timeout", self.hypothesis_timeout, minimum=0, above=True,
                      optional=True)
        check_setting("retry_failed", self.retry_failed, flag=True)


#: The smallest force-closure search budget that runs a grasp (simulated s): the open hand's
#: approach from its standoff and the close take about 3 s (one attempt of the search).
SMALLEST_GRIP_BUDGET = 3.0


@dataclass(frozen=True)
class GripSettings:
    """The force-closure grip: what Procedure 1 gives an object it finds no cage on.

    When the run's own tests find no cage (``procedure1.steps.found_cage``: no simulated
    grasp links a loop, max GLI below ``topology.linking.LINKED_GLI``, because there is no
    loop, none the hand-size rule keeps, every approach is obstructed or no grasp wraps;
    or the confirmation cages none, or, where the run does not confirm, none that links
    holds the escape test's full load), a GraspIt!-style search runs (``procedure1.grip``):
    sampled approaches of the open hand in each of the three Barrett pre-shapes, each closed
    by the auto-grasp and scored by the Ferrari-Canny epsilon of its contacts. Its best
    grasp is the run's ``force_closure`` record (``kind: force-closure``), ranked first in
    that run's grasps (``evaluation.ranking.ranked``), never counted as a cage.

    Attributes:
        force_closure: run the search when the run finds no cage.
        force_closure_budget: simulated seconds the search spends (split evenly over the
            pre-shapes); at least SMALLEST_GRIP_BUDGET.
        force_closure_seed: the search's seed (each attempt's generator is seeded from it).
    """

    force_closure: bool = True
    force_closure_budget: float = 30.0
    force_closure_seed: int = 0

    def __post_init__(self):
        check_setting("force_closure", self.force_closure, flag=True)
        check_setting("force_closure_budget", self.force_closure_budget, minimum=0,
                      above=True)
        if self.force_closure_budget < SMALLEST_GRIP_BUDGET:
            raise SettingError(
                f"force_closure_budget {self.force_closure_budget:g} s is too small for one "
                f"grasp: give at least {SMALLEST_GRIP_BUDGET:g} simulated seconds")
        check_setting("force_closure_seed", self.force_closure_seed, minimum=0, integer=True)


#: What turns off the steps Procedure 1 takes beyond the paper (the grasp search, the
#: confirmation of the top-ranked grasps and the force-closure grip): the paper's
#: experiments and the method comparisons run without them, so that their committed figures
#: stay the paper's pipeline's.
PAPER_STEPS_ONLY = {"grasp_search": False, "force_closure": False, "confirm_top": 0}

#: The smallest grasp-search budget that runs a grasp (simulated s): one hypothesis, the
#: controller's grasp and its escape load, takes about 10 s.
SMALLEST_SEARCH_BUDGET = 10.0


@dataclass(frozen=True)
class SearchSettings:
    """The grasp search: what Procedure 1 spends on an object none of whose hypotheses
    holds the escape test's full load (``procedure1.search``).

    The hand's free choices the paper fixes by hand, its roll about the approach, its spread
    and the approach direction in the segment's plane (-V1), are searched: the simulated
    hypotheses, best-ranked first, are tried again rolled half a turn, spread to the hand's
    widest pre-shape, and from each other quarter of the circle (V1 turned a quarter turn
    either way, or reversed) whose approach is not obstructed, a few at a time, until one
    holds the full load or the budget is spent. Each is a hypothesis like any other (key
    LxxSyyyAzzz, R rolled, Pppp spread), ranked with them.

    Attributes:
        grasp_search: run the search.
        search_budget: simulated seconds it may spend per object (every finish tried and
            its escape load count); at least SMALLEST_SEARCH_BUDGET.
    """

    grasp_search: bool = True
    search_budget: float = 120.0

    def __post_init__(self):
        check_setting("grasp_search", self.grasp_search, flag=True)
        check_setting("search_budget", self.search_budget, minimum=0, above=True)
        if self.search_budget < SMALLEST_SEARCH_BUDGET:
            raise SettingError(
                f"search_budget {self.search_budget:g} s is too small for one grasp: give at "
                f"least {SMALLEST_SEARCH_BUDGET:g} simulated seconds")


@dataclass(frozen=True)
class Procedure1Config:
    """Parameters of Procedure 1, all recorded in the outputs.

    Any setting of a group may also be named alone (``max_hypotheses``, ``max_edge``):
    ``config.override`` and config files accept both forms.

    Attributes:
        grasp: every setting of a grasp run (what a diagram is built with).
        finish: ``"best-of"`` (the default): the configured grasp (controller, then
            auto-grasp) and, unless it already holds the escape test's full load, the
            straight approach-and-close from the same start pose; the grasp with the
            higher escape load is kept (needs ``test.score``). ``"controller"``: the
            configured grasp alone, as the paper runs it.
        test: the physics tests.
        run: the run's limits.
        grip: the force-closure grip of an object the run finds no cage on.
        search: the grasp search on an object none of whose hypotheses holds.
    """

    grasp: GraspConfig = field(default_factory=GraspConfig, metadata={"group": True})
    finish: str = "best-of"
    test: PhysicsTests = field(default_factory=PhysicsTests, metadata={"group": True})
    run: RunSettings = field(default_factory=RunSettings, metadata={"group": True})
    grip: GripSettings = field(default_factory=GripSettings, metadata={"group": True})
    search: SearchSettings = field(default_factory=SearchSettings, metadata={"group": True})

    def __post_init__(self):
        if self.finish not in FINISHES:
            raise ValueError(f"Procedure1Config.finish must be one of {', '.join(FINISHES)}, "
                             f"got {self.finish!r}")
        if self.finish == "best-of" and not self.test.score:
            raise ValueError("Procedure1Config: finish='best-of' chooses by the escape load; "
                             "set score=True or finish='controller'")

    def to_json(self) -> dict:
        """The settings as JSON-ready nested dicts (recorded beside the results)."""
        return asdict(self)

    def procedure_settings(self) -> dict:
        """Procedure 1's own settings that its records depend on (its finish, scoring and
        physics tests), for the run set-up a resumed run is compared against."""
        return {"finish": self.finish, "score": self.test.score,
                "validation": asdict(self.test.validation), "pick": self.test.pick}
