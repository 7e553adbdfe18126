"""The physics cage test of a final grasp, as a Drake diagram.

The hand is held at its final configuration (the base by its PD drives, the
fingers locked: the BH8-280's worm drives do not backdrive), the object is a free body
with its real mass, and each perturbation of grasping.cage acts on it through
the plant's applied-spatial-force port (the object's own gravity is off so
the test decides its direction). One diagram per friction setting is reused
for every perturbation.
"""

from __future__ import annotations

import time

import numpy as np
import trimesh
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator

from ..grasping.cage import CageOutcome, CageResult, Perturbation, standard_perturbations
from ..hand.plant import final_grasp
from ..topology.linking import gauss_linking
from .scene import make_hand_scene
from .validation import HoldSource

# The cage test's plant step (benchmarks/validation_speed.py compares its verdicts with finer ones).
CAGE_TIME_STEP = 0.004


class CageTester:
    """Runs the cage test of grasps on one object.

    Args:
        object_mesh: watertight mesh (world frame at its grasped pose).
        start: X_WS of the hand (the grasp's start frame).
        p_final: (10,) the grasp's final hand state.
        distal_final: (3,) its distal angles (None: a third of each proximal).
        loop: (k, 3) the grasped loop in world coordinates (moves with the object).
        density: object density (kg/m^3) for its mass.
        duration: seconds simulated per perturbation.
        escape_radius: radius of the ball around the palm centre the loop must
            stay in (m).
        time_step: the plant's step (s).
    """

    def __init__(self, object_mesh: trimesh.Trimesh, start: RigidTransform, p_final,
                 loop: np.ndarray, density: float = 600.0, duration: float = 0.4,
                 escape_radius: float = 0.15, min_linking: float = 0.5,
                 time_step: float = CAGE_TIME_STEP, distal_final=None):
        self.mesh, self.start, self.p_final = object_mesh, start, np.asarray(p_final, float)
        self.distal_final = None if distal_final is None else np.asarray(distal_final, float)
        self.loop = np.asarray(loop, float)
        self.density, self.duration = density, duration
        self.escape_radius, self.min_linking = escape_radius, min_linking
        self.time_step = time_step
        self._setups = {}

    def _setup(self, friction: bool):
        if friction in self._setups:
            return self._setups[friction]
        scene = make_hand_scene(start=self.start, object_mesh=self.mesh, object_welded=False,
                                object_density=self.density,
                                object_mu=0.6 if friction else 0.0, object_gravity=False,
                                time_step=self.time_step)
        plant, hand, body = scene.plant, scene.hand, scene.object_body
        mass = body.default_mass()
        source = scene.builder.AddSystem(HoldSource(hand, body, mass))
        scene.builder.Connect(source.GetOutputPort("spatial_forces"),
                              plant.get_applied_spatial_force_input_port())
        scene.builder.Connect(source.GetOutputPort("desired_state"),
                              plant.get_desired_state_input_port(hand.instance))
        diagram = scene.builder.Build()
        simulator = Simulator(diagram)
        self._setups[friction] = (scene, source, diagram, simulator)
        return self._setups[friction]

    def run_one(self, perturbation: Perturbation, friction: bool) -> CageOutcome:
        scene, source, diagram, simulator = self._setup(friction)
        plant, hand, body = scene.plant, scene.hand, scene.object_body
        root = simulator.get_mutable_context()
        root.SetTime(0.0)
        diagram.SetDefaultContext(root)
        source.set_hold(source.GetMyMutableContextFromRoot(root), perturbation, self.p_final,
                        self.distal_final)
        pc = plant.GetMyMutableContextFromRoot(root)
        hand.set_positions(pc, self.p_final, self.distal_final)
        hand.lock_fingers(pc)
        plant.SetFreeBodyPose(pc, body, RigidTransform())
        simulator.Initialize()
        X0 = plant.EvalBodyPoseInWorld(pc, body)
        com0 = X0.multiply(body.default_com())
        scratch = plant.CreateDefaultContext()
        min_link = np.inf
        escape_time = None
        displacement = to_palm = 0.0
        t = 0.0
        while t < self.duration - 1e-9:
            t = min(t + 0.05, self.duration)
            simulator.AdvanceTo(t)
            X = plant.EvalBodyPoseInWorld(pc, body)
            displacement = float(np.linalg.norm(X.multiply(body.default_com()) - com0))
            moved = (X @ X0.inverse()).multiply(self.loop.T).T
            plant.SetPositions(scratch, plant.GetPositions(pc))
            curves = hand.control_curves(scratch)
            palm = hand.palm_centre_and_normal(scratch)[0]
            to_palm = float(np.linalg.norm(moved - palm, axis=1).min())
            link = max(abs(gauss_linking(c, moved, False, True)) for c in curves)
            min_link = min(min_link, link)
            if to_palm > self.escape_radius or link < self.min_linking:
                escape_time = t
                break
        return CageOutcome(perturbation.name, friction, escape_time is None, escape_time,
                           displacement, to_palm, float(min_link))

    def run(self, perturbations=None, frictions=(False, True), seed: int = 0) -> CageResult:
        t0 = time.perf_counter()
        result = CageResult()
        mass = float(self.density * self.mesh.volume)
        perturbations = perturbations or standard_perturbations(mass, seed)
        for friction in frictions:
            for pert in perturbations:
                result.outcomes.append(self.run_one(pert, friction))
        result.wall_time = time.perf_counter() - t0
        return result


def cage_test_of(grasp_result, object_mesh, loop_points, **kwargs) -> CageResult:
    """The cage test of a finished :class:`GraspResult` (its start pose and final state)."""
    start, p_final, distal = final_grasp(grasp_result)
    return CageTester(object_mesh, start, p_final, loop_points, distal_final=distal,
                      **kwargs).run()
