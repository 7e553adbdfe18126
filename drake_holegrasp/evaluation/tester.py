"""The one engine for every physics test of a finished grasp (cage, escape load,
DexGraspBench, the reference cage test): a Drake diagram per object and protocol setting,
reused for every grasp and perturbation.

The hand is held at the grasp's final configuration (the base by its PD drives, the
fingers locked or pushed by their motors as the protocol says), the object is a free body
with its real mass, and each perturbation acts on it through the plant's applied-spatial-force
port (the object's own gravity is off so the test decides its direction). The hand's start
frame is a parameter of the context (``Hand.set_start``), so one diagram serves every
grasp of an object. A run stops a perturbation as soon as it is decided (the object escaped,
or has come to rest held) when ``early``, and a protocol at its first failure when
``stop_at_failure``; the reference cage test runs everything to its horizon.

``benchmarks/validation_speed.py`` measures the cost and the verdicts of the early runs
against the full ones.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, LeafSystem

from ..config import PlantSettings
from ..diagrams.scene import make_hand_scene
from ..hand.layout import MOTOR_INDEX
from ..hand.plant import Hand, final_grasp
from ..hand.spec import DEFAULT_HAND
from ..objects.mass import DEFAULT_DENSITY, mass_properties
from .perturbation_run import PerturbationRun
from .protocols import (
    Fingers,
    Perturbation,
    Protocol,
    ValidationParams,
    escape_load_of,
    reference_cage,
)
from .results import CageTest, Outcome, ProtocolResult


@dataclass(frozen=True)
class HeldGrasp:
    """A finished grasp as the tests hold it.

    Attributes:
        start: X_WS, the hand's start frame.
        p: (10,) the hand's final state p.
        distal: (3,) its distal angles (None: a third of each proximal).
        loop: (k, 3) the grasped loop in world coordinates (it moves with the object).
        hand: the hand that holds it (``hand.spec.HANDS``).
    """

    start: RigidTransform
    p: np.ndarray
    distal: np.ndarray | None
    loop: np.ndarray
    hand: str = DEFAULT_HAND

    @classmethod
    def of(cls, grasp, loop, hand: str | None = None) -> HeldGrasp:
        """The held grasp of a ``GraspResult`` or its record, around ``loop`` (k, 3), by
        ``hand`` (None: the grasp's own, the BH8-280 for a record that names none)."""
        start, p, distal = final_grasp(grasp)
        hand = hand or getattr(grasp, "hand", None) or DEFAULT_HAND
        return cls(start, p, distal, np.asarray(loop, float), hand)


class HoldSource(LeafSystem):
    """Outputs the perturbation's wrench on the object and the hand's desired state.

    Both the perturbation and the held posture are abstract parameters of the context
    (``set_hold``), so one diagram serves every hypothesis and perturbation.

    .. pydrake_system::

        name: HoldSource
        output_ports:
        - spatial_forces
        - desired_state

    Output ports:
        spatial_forces: the perturbation's wrench on the object.
        desired_state: the hand held at ``p_hold`` (the base shaken by the perturbation).
    """

    def __init__(self, hand: Hand, body, mass: float):
        super().__init__()
        self._hand, self._body, self._mass = hand, body, mass
        self._hold = self.DeclareAbstractParameter(
            AbstractValue.Make((Perturbation("none"), np.zeros(10), None, np.zeros(3))))
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_forces)
        self.DeclareVectorOutputPort("desired_state", 2 * len(hand.actuator_order),
                                     self._calc_desired)

    def set_hold(self, context, perturbation: Perturbation, p_hold: np.ndarray,
                 distal_hold: np.ndarray | None, *, up: np.ndarray | None = None) -> None:
        """Apply ``perturbation`` with the hand driven to ``p_hold`` (in this system's
        context); ``up``: the world's z in the hand's start frame (a lift's direction)."""
        up = np.array([0.0, 0.0, 1.0]) if up is None else np.asarray(up, float)
        context.get_mutable_abstract_parameter(self._hold).set_value(
            (perturbation, np.asarray(p_hold, float), distal_hold, up))

    def _calc_forces(self, context, output) -> None:
        perturbation = context.get_abstract_parameter(self._hold).get_value()[0]
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body.index()
        f.p_BoBq_B = self._body.default_com()
        w = perturbation.wrench(context.get_time(), self._mass)
        f.F_Bq_W = SpatialForce(w[:3], w[3:])
        output.set_value([f])

    def _calc_desired(self, context, output: BasicVector) -> None:
        perturbation, p_hold, distal, up = \
            context.get_abstract_parameter(self._hold).get_value()
        p = p_hold.copy()
        t = context.get_time()
        p[:3] += perturbation.shake(t) + perturbation.lift_height(t) * up
        output.SetFromVector(self._hand.desired_state(p, distal=distal))


@dataclass
class _Setup:
    scene: object
    source: HoldSource
    diagram: object
    simulator: Simulator
    scratch: object  # a plant context for the hand's curves at the object's pose


class GraspTester:
    """Runs physics tests (:class:`~.protocols.Protocol`) on finished grasps of one object.

    Args:
        object_mesh: the object's contact mesh at its pose in the world.
        density: kg/m^3 of its solid (objects.mass.mass_properties), for its mass and
            inertia.
        mass: the object's own mass (kg), e.g. from its model file; None: from ``density``.
            A protocol with a mass of its own (DexGraspBench's) overrides it.
        time_step: the plant's step (s) for every protocol; None: each protocol's own.
        contact_approximation: the plant's discrete contact approximation (Drake's name;
            None: ``PlantSettings``'s, SAP), for comparing the verdicts under another.

    Example:
        >>> from drake_holegrasp.diagrams.grasp_run import grasp_object
        >>> from drake_holegrasp.evaluation.protocols import escape_load_protocol
        >>> from drake_holegrasp.objects import make_object, sample_surface
        >>> from drake_holegrasp.topology import compute_loops
        >>> mesh = make_object("torus")
        >>> points = sample_surface(mesh, 2100, noise=0.003, seed=0)
        >>> grasp = grasp_object(points, mesh, loop=0, segment=0)
        >>> held = HeldGrasp.of(grasp, compute_loops(points).loops[0].points)
        >>> load, runs = GraspTester(mesh).escape_load(escape_load_protocol(), held)
        >>> load  # in multiples of g: held to the ramps' full load
        4.0
    """

    def __init__(self, object_mesh: trimesh.Trimesh, *, density: float = DEFAULT_DENSITY,
                 mass: float | None = None, time_step: float | None = None,
                 contact_approximation: str | None = None):
        self.mesh, self.density, self.time_step = object_mesh, density, time_step
        self.plant_settings = PlantSettings() if contact_approximation is None else \
            PlantSettings(discrete_contact_approximation=contact_approximation)
        self._setups: dict[tuple, _Setup] = {}
        self._solid_mass = mass_properties(object_mesh, density).mass
        self.mass = self._solid_mass if mass is None else float(mass)

    def _density(self, protocol: Protocol) -> float:
        """The density that gives the object the protocol's mass (or its own)."""
        mass = self.mass if protocol.mass is None else protocol.mass
        return self.density * mass / self._solid_mass

    def _setup(self, protocol: Protocol, hand: str = DEFAULT_HAND) -> _Setup:
        key = (protocol.mu, self.time_step or protocol.time_step, self._density(protocol),
               protocol.table, hand)
        if key not in self._setups:
            scene = make_hand_scene(start=RigidTransform(), object_mesh=self.mesh,
                                    object_welded=False, object_density=key[2],
                                    object_mu=protocol.mu, object_gravity=False,
                                    floor_height=protocol.table,
                                    plant=replace(self.plant_settings, time_step=key[1]),
                                    hand=hand)
            body = scene.object_body
            source = scene.builder.AddSystem(HoldSource(scene.hand, body, body.default_mass()))
            scene.builder.Connect(source.GetOutputPort("spatial_forces"),
                                  scene.plant.get_applied_spatial_force_input_port())
            scene.builder.Connect(source.GetOutputPort("desired_state"),
                                  scene.plant.get_desired_state_input_port(scene.hand.instance))
            diagram = scene.builder.Build()
            self._setups[key] = _Setup(scene, source, diagram, Simulator(diagram),
                                       scene.plant.CreateDefaultContext())
        return self._setups[key]

    def run(self, protocol: Protocol, grasp: HeldGrasp, *, stop_at_failure: bool = True,
            early: bool = True) -> ProtocolResult:
        """One protocol on one grasp.

        Args:
            stop_at_failure: skip the perturbations after the first failing one.
            early: stop a perturbation once it is decided (False: run every horizon).
        """
        t0 = time.perf_counter()
        result = ProtocolResult(protocol.name)
        for k, pert in enumerate(protocol.perturbations):
            outcome = self._run_one(protocol, pert, grasp, early)
            result.outcomes.append(outcome)
            result.simulated_time += outcome.end_time
            if not outcome.caged and stop_at_failure:
                result.skipped = [p.name for p in protocol.perturbations[k + 1:]]
                break
        result.wall_time = time.perf_counter() - t0
        return result

    def run_all(self, protocols, grasp: HeldGrasp, **options) -> dict[str, ProtocolResult]:
        """Every protocol on one grasp, by name (``options`` as :meth:`run`'s)."""
        return {p.name: self.run(p, grasp, **options) for p in protocols}

    def cage_test(self, grasp: HeldGrasp, *, seed: int = 0, duration: float = 0.4,
                  params: ValidationParams | None = None) -> CageTest:
        """The reference cage test (:func:`~.protocols.reference_cage`): every perturbation to
        its horizon, without friction (the verdict) and with it.

        Args:
            seed: the impulses' seed.
            duration: seconds per perturbation.
            params: the cage rule's escape radius, linking threshold and time step; None:
                the defaults.
        """
        halves = reference_cage(self.mass, seed, duration)
        if params is not None:
            halves = tuple(params.rule(h) for h in halves)
        dry, wet = (self.run(h, grasp, stop_at_failure=False, early=False) for h in halves)
        return CageTest(dry, wet)

    def escape_load(self, protocol: Protocol, grasp: HeldGrasp) -> tuple[float, ProtocolResult]:
        """The graded cage score: the load (in multiples of g) at which the object first
        escapes under ``protocol``'s ramps (protocols.escape_load_protocol), and the runs.

        Only the smallest escape load counts, so each direction runs only until the
        earliest escape so far: a grasp that lets go early costs little. (Running the
        ramps in turns, all stopped at the first escape, was measured: on 111 benchmark
        grasps the ramp that releases first is already the first to run.)
        """
        t0 = time.perf_counter()
        result = ProtocolResult(protocol.name)
        horizon = protocol.duration
        for pert in protocol.perturbations:
            outcome = self._run_one(protocol, pert, grasp, early=False, duration=horizon)
            result.outcomes.append(outcome)
            result.simulated_time += outcome.end_time
            if outcome.escape_time is not None:
                horizon = min(horizon, outcome.escape_time)
        result.wall_time = time.perf_counter() - t0
        return escape_load_of(result, protocol), result

    def _run_one(self, protocol: Protocol, pert: Perturbation, grasp: HeldGrasp,
                 early: bool, duration: float | None = None) -> Outcome:
        """One perturbation for ``duration`` s at most (None: the protocol's)."""
        setup, _ = self._start(protocol, pert, grasp)
        return PerturbationRun(protocol, pert, setup, simulator=setup.simulator,
                               loop=grasp.loop, early=early, duration=duration).run()

    def _start(self, protocol: Protocol, pert: Perturbation, grasp: HeldGrasp):
        """Reset the protocol's simulator to the grasp, held as the protocol says, with
        ``pert`` applied; returns (its set-up, the plant's context)."""
        setup = self._setup(protocol, grasp.hand)
        plant, hand = setup.scene.plant, setup.scene.hand
        simulator = setup.simulator
        root = simulator.get_mutable_context()
        root.SetTime(0.0)
        setup.diagram.SetDefaultContext(root)
        pc = plant.GetMyMutableContextFromRoot(root)
        hand.set_start(pc, grasp.start)
        hand.set_start(setup.scratch, grasp.start)
        hand.set_positions(pc, grasp.p, grasp.distal)
        p_hold, distal_hold = grasp.p, grasp.distal
        if protocol.fingers == Fingers.LOCKED:
            hand.lock_fingers(pc)
        else:  # the motors keep closing: drive each proximal (and its distal) past the grasp
            p_hold = grasp.p.copy()
            p_hold[MOTOR_INDEX] += protocol.squeeze
            if grasp.distal is not None:
                distal_hold = grasp.distal + protocol.squeeze / 3.0
        setup.source.set_hold(setup.source.GetMyMutableContextFromRoot(root), pert, p_hold,
                              distal_hold,
                              up=grasp.start.rotation().inverse() @ [0.0, 0.0, 1.0])
        plant.SetFreeBodyPose(pc, setup.scene.object_body, RigidTransform())
        simulator.Initialize()
        return setup, pc
