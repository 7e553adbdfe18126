"""Procedure 1's settings: a GraspConfig (every setting of a grasp run) and the procedure's
own (its finish, scoring, physics tests and run limits). No Drake import."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

from ..config import FINISHES, GraspConfig
from ..evaluation.protocols import ValidationParams


@dataclass(frozen=True)
class Procedure1Config(GraspConfig):
    """Parameters of Procedure 1: a GraspConfig (every setting of a grasp run) and
    two of the procedure's own; all recorded in the outputs.

    Attributes:
        max_hypotheses: run an evenly spaced subset of this many accepted hypotheses
            (quick runs); None runs them all.
        cage: also run the physics cage test on every final grasp.
        hypothesis_timeout: wall-time limit per hypothesis (s); one that runs longer is
            recorded as failed (needs a process or Dask engine).
        object_mass: the object's mass for the cage test (kg), e.g. from its model file;
            None: 600 kg/m^3 times its volume.
        retry_failed: run again the hypotheses a resumed folder holds as failed (a
            timeout, a dead worker, an error); without it they stay failed.
        validate: validate every final grasp with the benchmark's two protocols (our
            frictionless cage test and DexGraspBench's, evaluation.tester), on one shared
            diagram per object and worker.
        density: the object's density (kg/m^3) for validation, when ``object_mass`` is None.
        score: give every simulated grasp its graded cage score, the escape load
            (evaluation.protocols.escape_load_protocol); hypotheses are ranked by it.
        finish: ``"best-of"`` (the default): the configured grasp (controller, then
            auto-grasp) and, unless it already holds the escape test's full load, the
            straight approach-and-close from the same start pose; the grasp with the
            higher escape load is kept (needs ``score``). ``"controller"``: the
            configured grasp alone, as the paper runs it.
        validation: the escape-load and cage-rule settings of the physics tests
            (``evaluation.protocols.ValidationParams``).
    """

    max_hypotheses: int | None = None
    cage: bool = False
    hypothesis_timeout: float | None = None
    object_mass: float | None = None
    retry_failed: bool = False
    validate: bool = False
    density: float = 600.0
    score: bool = True
    finish: str = "best-of"
    validation: ValidationParams = field(default_factory=ValidationParams)

    def __post_init__(self):
        super().__post_init__()
        if self.finish not in FINISHES:
            raise ValueError(f"Procedure1Config.finish must be one of {', '.join(FINISHES)}, "
                             f"got {self.finish!r}")
        if self.finish == "best-of" and not self.score:
            raise ValueError("Procedure1Config: finish='best-of' chooses by the escape load; "
                             "set score=True or finish='controller'")

    def procedure_settings(self) -> dict:
        """Procedure 1's own settings that its records depend on (its finish, scoring and
        physics tests), for the run set-up a resumed run is compared against."""
        return {"finish": self.finish, "score": self.score,
                "validation": asdict(self.validation)}

    @property
    def grasp(self) -> GraspConfig:
        """The grasp-run part alone (what a diagram is built with)."""
        return GraspConfig(**{f.name: getattr(self, f.name) for f in fields(GraspConfig)})
