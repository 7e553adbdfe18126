"""The reference cage test on the one grasp tester: a ring grasp holds without friction; a
plate escapes; the record's ``cage`` JSON reads back, old records included."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from drake_holegrasp.diagrams.grasp_run import grasp_object
from drake_holegrasp.diagrams.scene import make_hand_scene
from drake_holegrasp.evaluation.protocols import (
    SIX_DIRECTIONS,
    cage_protocol,
    reference_cage,
    standard_perturbations,
)
from drake_holegrasp.evaluation.results import CageTest
from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.topology import compute_loop_set


@pytest.fixture(scope="module")
def torus_grasp():
    mesh = make_object("torus")
    pts = sample_surface(mesh, 1500, 0.002, seed=0)
    loops = compute_loop_set(pts)
    result = grasp_object(pts, mesh, 0, 0, loops=loops)
    assert result.max_linking >= 1.0
    return result, mesh, loops.loops[0].points


def test_ring_grasp_holds_without_friction_under_six_gravity_directions(torus_grasp):
    result, mesh, loop = torus_grasp
    gravity = [p for p in standard_perturbations(1.0) if p.name.startswith("gravity")]
    assert len(gravity) == len(SIX_DIRECTIONS) == 6
    protocol = replace(cage_protocol(1.0), perturbations=tuple(gravity))
    tester = GraspTester(mesh)
    held = HeldGrasp.of(result, loop)
    cage = tester.run(protocol, held, stop_at_failure=False, early=False)
    assert cage.held, [o for o in cage.outcomes if not o.caged]
    assert all(o.min_linking > 1.0 for o in cage.outcomes)
    assert all(o.end_time == pytest.approx(protocol.duration) for o in cage.outcomes)
    again = tester.run(protocol, held, stop_at_failure=False, early=False)
    assert [(o.caged, o.escape_time, round(o.displacement, 9)) for o in again.outcomes] == \
        [(o.caged, o.escape_time, round(o.displacement, 9)) for o in cage.outcomes]


def test_full_cage_test_of_a_grasp(torus_grasp):
    result, mesh, loop = torus_grasp
    cage = GraspTester(mesh).cage_test(HeldGrasp.of(result, loop))
    doc = cage.to_json()
    assert len(doc["outcomes"]) == 2 * 10  # 6 gravity + 3 impulses + shake, x2 friction
    assert [o["friction"] for o in doc["outcomes"]] == [False] * 10 + [True] * 10
    assert doc["caged_without_friction"] and doc["caged_with_friction"]
    # every perturbation ran to its horizon: the reference takes no early verdict
    assert all(o["end_time"] == pytest.approx(0.4) for o in doc["outcomes"])
    back = CageTest.from_json(doc)
    assert back.to_json() == doc


def test_the_reference_cage_test_is_the_cage_protocol_without_and_with_friction():
    dry, wet = reference_cage(2.0, seed=3)
    assert (dry.mu, wet.mu) == (0.0, 0.6)
    assert dry.perturbations == wet.perturbations == cage_protocol(2.0, 3).perturbations
    assert (dry.fingers, dry.rule) == (wet.fingers, wet.rule) == ("locked", "cage")


def test_an_old_cage_record_reads_back_with_its_verdicts():
    # written by the engine before there was one: no end time, no peak
    old = {"caged_without_friction": False, "caged_with_friction": True, "wall_time": 3.5,
           "outcomes": [{"name": "gravity +x", "friction": False, "caged": False,
                         "escape_time": 0.2, "displacement": 0.1, "loop_to_palm": 0.2,
                         "min_linking": 0.3, "end_time": None, "settled": False,
                         "peak_loop_to_palm": None},
                        {"name": "gravity +x", "friction": True, "caged": True,
                         "escape_time": None, "displacement": 0.01, "loop_to_palm": 0.05,
                         "min_linking": 1.1, "end_time": None, "settled": False,
                         "peak_loop_to_palm": None}]}
    cage = CageTest.from_json(old)
    assert not cage.caged_without_friction and cage.caged_with_friction
    assert cage.without_friction.first_failure == "gravity +x"
    assert cage.to_json() == old


def test_plate_without_a_hole_escapes_without_friction():
    # Close the hand on a welded plate, then free the plate (genus 0: nothing to cage).
    half = np.array([0.05, 0.006, 0.04])
    plate = trimesh.creation.box(extents=2 * half)
    plate.apply_translation([0, 0, 0.14])
    scene = make_hand_scene(object_mesh=plate)
    target = np.r_[np.zeros(6), 0.0, 2.0, 2.0, 2.0]
    src = scene.builder.AddSystem(ConstantVectorSource(scene.hand.desired_state(target)))
    scene.builder.Connect(src.get_output_port(),
                          scene.plant.get_desired_state_input_port(scene.hand.instance))
    sim = Simulator(scene.builder.Build())
    sim.AdvanceTo(1.0)
    p_final = scene.hand.get_state(scene.plant.GetMyContextFromRoot(sim.get_context()))
    outline = np.array([[-0.05, 0, 0.10], [0.05, 0, 0.10], [0.05, 0, 0.18], [-0.05, 0, 0.18]])
    gravity = [p for p in standard_perturbations(1.0) if p.name.startswith("gravity")]
    protocol = replace(cage_protocol(1.0), perturbations=tuple(gravity), min_linking=-np.inf,
                       duration=0.6)
    held = HeldGrasp(RigidTransform(), p_final, None, outline)
    cage = GraspTester(plate).run(protocol, held, stop_at_failure=False, early=False)
    assert not cage.held
    escaped = [o.name for o in cage.outcomes if not o.caged]
    assert "gravity +x" in escaped or "gravity -x" in escaped
