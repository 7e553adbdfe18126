"""One perturbation of a physics test, run a check at a time (the tester's unit of work).

A :class:`PerturbationRun` owns one simulator on a test diagram, started at a held grasp
with one perturbation applied. ``advance`` simulates to its next verdict check and applies
the protocol's rule there; the run is done when the rule fails (the object escaped), the
object has come to rest held (``early`` runs under a constant load), or its horizon is
reached.
"""

from __future__ import annotations

import numpy as np

from ..topology.linking import curves_linking
from .protocols import PICK_SETTLE, Perturbation, Protocol, Rule, is_settled
from .results import Outcome

CHECK_PERIOD = 0.05  # s between verdict checks
SETTLE_SAMPLES = 3  # consecutive resting checks that decide "held"
SETTLE_AFTER = 0.1  # s after the last impulse before rest can be declared


class PerturbationRun:
    """One perturbation from a held grasp, on a simulator already started there.

    Args:
        protocol: the test's protocol (its rule, horizon).
        pert: the perturbation applied.
        setup: the tester's diagram set-up (its scene and scratch context).
        simulator: this run's simulator, initialised at the held grasp.
        loop: (k, 3) the grasped loop in world coordinates at the start.
        early: stop once the object is at rest, held (constant loads only).
        duration: the horizon (s); None: the protocol's.
    """

    def __init__(self, protocol: Protocol, pert: Perturbation, setup, *, simulator,
                 loop: np.ndarray, early: bool, duration: float | None = None):
        self.protocol, self.pert, self.setup, self.simulator = protocol, pert, setup, simulator
        self.loop, self.early = loop, early
        self.horizon = protocol.duration if duration is None else duration
        plant = setup.scene.plant
        self.pc = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        self.com0 = setup.scene.object_body.default_com()
        self.steady_from = (pert.impulse_time if any(pert.impulse) else 0.0) + SETTLE_AFTER
        # A ramp's escape load is read at the check that sees it go: check it finer.
        self.check = CHECK_PERIOD / 2 if pert.ramp else CHECK_PERIOD
        self.t = 0.0
        self.escape: float | None = None
        self.settled = False
        self.min_link, self.displacement, self.to_palm, self.peak = np.inf, 0.0, 0.0, 0.0
        self._speeds: list[float] = []
        self._spins: list[float] = []
        self._watch: dict = {}  # the in-hand rule's reference, once the lift is over

    @property
    def done(self) -> bool:
        return self.escape is not None or self.settled or self.t >= self.horizon - 1e-9

    def stop_at(self, horizon: float) -> None:
        """Shorten the horizon (s): the run is done once it gets there."""
        self.horizon = min(self.horizon, horizon)

    def advance(self) -> None:
        """Simulate to the next check (or the horizon) and apply the rule there."""
        self.t = min(self.t + self.check, self.horizon)
        self.simulator.AdvanceTo(self.t)
        protocol, setup, pc = self.protocol, self.setup, self.pc
        if protocol.rule == Rule.IN_HAND:
            failed, self.displacement = _in_hand_check(protocol, self.pert, setup, pc,
                                                       self.com0, self.t, self._watch)
            self.to_palm, link = 0.0, np.inf
        else:
            failed, self.displacement, self.to_palm, link = _check(protocol, setup, pc,
                                                                   self.loop, self.com0)
        self.peak = max(self.peak, self.to_palm)
        self.min_link = min(self.min_link, link)
        if failed:
            self.escape = self.t
            return
        # Rest decides a constant load only: a ramp's load keeps rising.
        if self.early and not self.pert.moves_hand and not self.pert.ramp \
                and self.t >= self.steady_from:
            V = setup.scene.plant.EvalBodySpatialVelocityInWorld(pc, setup.scene.object_body)
            self._speeds.append(np.linalg.norm(V.translational()))
            self._spins.append(np.linalg.norm(V.rotational()))
            self.settled = (len(self._speeds) >= SETTLE_SAMPLES
                            and is_settled(self._speeds[-SETTLE_SAMPLES:],
                                           self._spins[-SETTLE_SAMPLES:]))

    def run(self) -> Outcome:
        """Advance until done; the outcome."""
        while not self.done:
            self.advance()
        return self.outcome()

    def outcome(self) -> Outcome:
        protocol = self.protocol
        return Outcome(self.pert.name, protocol.mu > 0, self.escape is None, self.escape,
                       self.displacement, self.to_palm,
                       float(self.min_link) if np.isfinite(self.min_link) else None,
                       end_time=self.t, settled=self.settled,
                       peak_loop_to_palm=self.peak if protocol.rule == Rule.CAGE else None)


def com_in_hand(plant, pc, *, hand, body, com: np.ndarray,
                palm_body: str = "bh_palm") -> np.ndarray:
    """(3,) the centre of mass ``com`` (in ``body``'s frame) of the object ``body`` in the
    base frame (``palm_body``, the BH8-280's ``bh_palm``) of the hand model instance
    ``hand`` now."""
    X_WB = plant.GetBodyByName(palm_body, hand).EvalPoseInWorld(pc)
    return X_WB.inverse().multiply(plant.EvalBodyPoseInWorld(pc, body).multiply(com))


def _in_hand_check(protocol: Protocol, pert: Perturbation, setup, pc, com0: np.ndarray,
                   t: float, watch: dict) -> tuple[bool, float]:
    """The pick test's rule at time t: (failed, the in-hand motion so far). While the hand
    lifts and the object settles in it (``PICK_SETTLE`` s more), the object must come
    along: it may lag the hand's rise by at most ``max_lag`` (a cage lets it sag until it
    rests on the fingers). From then on it may move at most ``fail_distance`` in the hand's
    frame."""
    if t < pert.lift_time + PICK_SETTLE:
        X = setup.scene.plant.EvalBodyPoseInWorld(pc, setup.scene.object_body)
        lag = pert.lift_height(t) - float(X.multiply(com0)[2] - com0[2])
        return lag > protocol.max_lag, 0.0
    scene = setup.scene
    here = com_in_hand(scene.plant, pc, hand=scene.hand.instance, body=scene.object_body,
                       palm_body=scene.hand.spec.palm_body,
                       com=com0)
    reference = watch.setdefault("reference", here)
    slip = float(np.linalg.norm(here - reference))
    return slip >= protocol.fail_distance, slip


def _check(protocol: Protocol, setup, pc, loop: np.ndarray,
           com0: np.ndarray) -> tuple[bool, float, float, float]:
    """(failed, centre-of-mass travel, loop-to-palm distance, linking) now."""
    plant, hand, body = setup.scene.plant, setup.scene.hand, setup.scene.object_body
    X = plant.EvalBodyPoseInWorld(pc, body)
    displacement = float(np.linalg.norm(X.multiply(com0) - com0))
    if protocol.rule == Rule.DISPLACEMENT:
        return displacement >= protocol.fail_distance, displacement, 0.0, np.inf
    moved = X.multiply(loop.T).T
    scratch = setup.scratch
    plant.SetPositions(scratch, plant.GetPositions(pc))
    palm = hand.palm_centre_and_normal(scratch)[0]
    to_palm = float(np.linalg.norm(moved - palm, axis=1).min())
    link = float(np.abs(curves_linking(hand.control_curves(scratch), moved)).max())
    failed = to_palm > protocol.escape_radius or link < protocol.min_linking
    return failed, displacement, to_palm, link
