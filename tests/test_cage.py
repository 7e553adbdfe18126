"""The physics cage test: a ring grasp holds without friction; a plate escapes."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from drake_holegrasp.grasping.cage import SIX_DIRECTIONS, standard_perturbations
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.sim.cage_diagram import CageTester, cage_test_of
from drake_holegrasp.sim.grasp_run import run_grasp
from drake_holegrasp.sim.scene import make_hand_scene
from drake_holegrasp.topology import compute_loop_set


@pytest.fixture(scope="module")
def torus_grasp():
    mesh = make_object("torus")
    pts = sample_surface(mesh, 1500, 0.002, seed=0)
    loops = compute_loop_set(pts)
    result = run_grasp(pts, mesh, 0, 0, loops=loops)
    assert result.max_linking >= 1.0
    return result, mesh, loops.loops[0].points


def test_ring_grasp_holds_without_friction_under_six_gravity_directions(torus_grasp):
    result, mesh, loop = torus_grasp
    gravity = [p for p in standard_perturbations(1.0) if p.name.startswith("gravity")]
    assert len(gravity) == len(SIX_DIRECTIONS) == 6
    X = np.asarray(result.start_pose)
    tester = CageTester(mesh, RigidTransform(X), np.array(list(result.final_state.values())),
                        loop)
    cage = tester.run(gravity, frictions=(False,))
    assert cage.caged_without_friction, [o for o in cage.outcomes if not o.caged]
    assert all(o.min_linking > 1.0 for o in cage.outcomes)
    again = tester.run(gravity, frictions=(False,))
    assert [(o.caged, o.escape_time, round(o.displacement, 9)) for o in again.outcomes] == \
        [(o.caged, o.escape_time, round(o.displacement, 9)) for o in cage.outcomes]


def test_full_cage_test_of_a_grasp(torus_grasp):
    result, mesh, loop = torus_grasp
    cage = cage_test_of(result, mesh, loop)
    doc = cage.to_json()
    assert len(doc["outcomes"]) == 2 * 10  # 6 gravity + 3 impulses + shake, x2 friction
    assert doc["caged_without_friction"] and doc["caged_with_friction"]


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
    tester = CageTester(plate, RigidTransform(), p_final, outline, min_linking=-np.inf,
                        duration=0.6)
    gravity = [p for p in standard_perturbations(1.0) if p.name.startswith("gravity")]
    cage = tester.run(gravity, frictions=(False,))
    assert not cage.caged_without_friction
    escaped = [o.name for o in cage.outcomes if not o.caged]
    assert "gravity +x" in escaped or "gravity -x" in escaped
