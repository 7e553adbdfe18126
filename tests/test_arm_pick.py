"""An arm executes an exported grasp (issue 37 item 4; tutorial 5 runs it on the cup): the path
it plans reaches every pose, a grasp no place on the table reaches is refused in one line, and
(slow) a benchmark object on its table is picked by the arm with a grasp the pick test passed."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from drake_holegrasp.evaluation.arm_clearance import ARM_CLEARANCE, joint_path, path_clearance
from drake_holegrasp.evaluation.arm_model import ReachError
from drake_holegrasp.evaluation.arm_pick import execute_grasp
from drake_holegrasp.evaluation.arm_planning import (
    PRE_GRASP,
    SQUEEZE,
    ArmKinematics,
    grasp_path,
    place_arm,
    replayed_waypoints,
)
from drake_holegrasp.evaluation.protocols import PICK_HOLD, PICK_SHAKE, PICK_SHAKE_AMPLITUDE
from drake_holegrasp.hand.grasp_export import pose_doc
from drake_holegrasp.hand.layout import DISTAL_JOINTS, HAND_JOINTS

OPEN = {**dict.fromkeys(HAND_JOINTS, 0.0), **dict.fromkeys(HAND_JOINTS[1:], 0.785),
        **dict.fromkeys(DISTAL_JOINTS, 0.26), "f2_spread": 0.0}


def _grasp(base: RigidTransform) -> dict:
    """A grasp as exported: the base reached from 0.4 m back along its z, fingers open."""
    back = RigidTransform(base.rotation(), base.translation() - 0.4 * base.rotation().col(2))
    return {"grasp": {"base": pose_doc(base), "joints": OPEN},
            "pre_grasp": {"base": pose_doc(back), "joints": OPEN}}


def test_the_path_is_reached_pose_by_pose_and_the_pre_grasp_is_back_along_the_approach():
    down = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, 0.3])  # from above
    doc = _grasp(down)
    path = grasp_path(doc, RigidTransform(), lift=0.2)
    assert np.allclose(path[0].translation(), [0.0, 0.0, 0.3 + PRE_GRASP])
    lifted = np.array([0.0, 0.0, 0.5])
    assert np.allclose(path[-3].translation(), lifted)  # then the shake's two extremes
    assert np.allclose(path[-2].translation(), lifted + PICK_SHAKE_AMPLITUDE)
    assert np.allclose(path[-1].translation(), lifted - np.asarray(PICK_SHAKE_AMPLITUDE))
    base, qs, clearance = place_arm(doc, RigidTransform(), 0.0, lift=0.2)
    assert clearance.clear() and clearance.object == np.inf  # no object given: the table only
    kinematics = ArmKinematics(base)
    for X, q in zip(path, qs):  # forward kinematics of each solution: the pose asked for
        kinematics.plant.SetPositions(kinematics.context, np.r_[q, np.zeros(
            kinematics.plant.num_positions() - 7)])
        reached = kinematics.base.CalcPoseInWorld(kinematics.context)
        assert np.linalg.norm(reached.translation() - X.translation()) < 2e-3
        assert reached.rotation().InvertAndCompose(X.rotation()).ToAngleAxis().angle() < 0.02


def test_the_arm_stands_behind_the_approach_whatever_the_lift_and_shake():
    """The base's first place faces the approach's horizontal direction, taken from the
    pre-grasp to the grasp, not to the lifted or shaken poses after it."""
    from drake_holegrasp.evaluation.arm_planning import BASE_RADII

    side = RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2), [0.0, 0.0, 0.3])  # along +x
    base, _, _ = place_arm(_grasp(side), RigidTransform(), 0.0, lift=0.2)
    x, y, _ = base.translation()
    assert abs(y) < 1e-9 and any(np.isclose(-x, r) for r in BASE_RADII)  # behind, at -x


def test_a_grasp_no_place_on_the_table_reaches_is_refused_in_one_line():
    deep = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, -2.0])
    with pytest.raises(ReachError, match="lets the arm follow the grasp's approach") as error:
        execute_grasp(_grasp(deep), None, table=0.0)
    assert "\n" not in str(error.value)


def test_the_clearance_sees_a_link_through_the_table_and_one_inside_the_object():
    """Forward kinematics of the arm at its base: upright, every link is well above the
    table; bent over at the shoulder, the elbow's links go below it; a box put where the
    upright forearm is holds link points inside it (a negative distance)."""
    import trimesh

    from drake_holegrasp.grasping.distance import object_distance

    kinematics = ArmKinematics(RigidTransform())
    upright = path_clearance([kinematics.link_poses(np.zeros(7))], table=0.0)
    assert upright.table > 0.1 and upright.clear()
    bent = path_clearance([kinematics.link_poses(np.array([0, 2.0, 0, 0.0, 0, 0, 0]))],
                          table=0.3)
    assert bent.table < 0.0 and not bent.clear() and "from the table" in bent.reason
    forearm = kinematics.link_poses(np.zeros(7))["lbr_iiwa_link_4"][:3, 3]
    box = trimesh.creation.box((0.3, 0.3, 0.1), trimesh.transformations.translation_matrix(
        forearm))
    inside = path_clearance([kinematics.link_poses(np.zeros(7))], table=0.0,
                            distance=object_distance(box))
    assert inside.object < 0.0 and inside.link in ("lbr_iiwa_link_3", "lbr_iiwa_link_4",
                                                   "lbr_iiwa_link_5")
    assert "from the object" in inside.reason


def test_the_joint_path_steps_between_its_knots_straight_and_small():
    knots = np.array([[0.0, 0.0], [0.5, -0.1], [0.5, -0.1], [0.0, 1.0]])
    path = joint_path(knots, step=0.02)
    assert np.abs(np.diff(path, axis=0)).max() <= 0.02 + 1e-12
    for knot in knots:  # every knot is a row
        assert np.min(np.linalg.norm(path - knot, axis=1)) < 1e-12
    first = path[: 1 + 25]  # 0.5 rad in 0.02 steps: straight from the first knot to the next
    np.testing.assert_allclose(np.cross(np.c_[first - knots[0], np.zeros(len(first))],
                                        [0.5, -0.1, 0.0])[:, 2], 0.0, atol=1e-12)


def test_a_place_whose_path_would_hit_the_object_is_passed_over():
    """A wall beside the approach, where the first place's arm would pass through it: the
    arm is placed elsewhere, and its path keeps the clearance from the wall."""
    import trimesh

    from drake_holegrasp.grasping.distance import object_distance

    down = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, 0.3])
    doc = _grasp(down)
    base, qs, _ = place_arm(doc, RigidTransform(), 0.0, lift=0.2)
    kinematics = ArmKinematics(base)
    elbow = kinematics.link_poses(qs[0])["lbr_iiwa_link_4"][:3, 3]
    wall = trimesh.creation.box((0.12, 0.12, 0.12),
                                trimesh.transformations.translation_matrix(elbow))
    moved, _, clearance = place_arm(doc, RigidTransform(), 0.0, lift=0.2,
                                    distance=object_distance(wall))
    assert not np.allclose(moved.translation(), base.translation())
    assert clearance.clear() and clearance.object >= ARM_CLEARANCE  # inf: beyond the 2 cm band


def test_the_plan_lifts_holds_and_shakes_as_the_pick_test_does():
    """After the lift the arm holds PICK_HOLD, then its knots swing the hand through the
    shake's sine (SHAKE_KNOTS a period) for PICK_SHAKE: at its quarter periods the hand is
    at the extremes and back at the lifted pose."""
    from drake_holegrasp.evaluation.arm_planning import SHAKE_FREQUENCY, SHAKE_KNOTS, arm_plan

    down = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, 0.3])
    plan = arm_plan(_grasp(down), RigidTransform(), 0.0, lift=0.2)
    times = np.asarray(plan.times)
    t_shake = plan.t_lift + PICK_HOLD
    shake = times > t_shake + 1e-9
    assert plan.t_end == pytest.approx(t_shake + PICK_SHAKE)
    assert np.diff(times[shake]) == pytest.approx(1 / (SHAKE_KNOTS * SHAKE_FREQUENCY))
    assert len(times) == plan.arm.shape[1]
    kinematics = ArmKinematics(plan.arm_base)
    rest = kinematics.plant.num_positions() - 7

    def hand_at(q):
        kinematics.plant.SetPositions(kinematics.context, np.r_[q, np.zeros(rest)])
        return kinematics.base.CalcPoseInWorld(kinematics.context).translation()

    quarters = np.flatnonzero(shake)[SHAKE_KNOTS // 4 - 1::SHAKE_KNOTS // 4][:4]
    offsets = np.array([hand_at(q) for q in plan.arm.T[quarters]]) - hand_at(
        plan.arm[:, int(np.argmax(times >= t_shake - 1e-9))])
    # each pose solved to 1 mm a side: two of them differ by up to 2 sqrt(3) mm
    amplitude, tolerance = np.linalg.norm(PICK_SHAKE_AMPLITUDE), 2e-3 * np.sqrt(3)
    assert np.linalg.norm(offsets, axis=1)[[0, 2]] == pytest.approx(amplitude, abs=tolerance)
    assert np.linalg.norm(offsets, axis=1)[[1, 3]] == pytest.approx(0.0, abs=tolerance)
    assert offsets[0] @ offsets[2] < 0  # + then -


def test_a_simulated_path_is_replayed_from_near_the_grasp_with_the_fingers_along_it():
    """Told to follow an export's simulated path, the arm's knots are its waypoints from the
    first one within REPLAY_REACH of the grasp, at their own times after a 1 s hold, the
    fingers' targets the waypoints' joints; an export without a path is refused for it, and
    the straight approach stays the default."""
    from drake_holegrasp.evaluation.arm_planning import REPLAY_REACH, arm_plan

    down = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, 0.3])
    doc = _grasp(down)
    straight = arm_plan(doc, RigidTransform(), 0.0, lift=0.2)
    assert straight.finger_knots is None and replayed_waypoints(doc, "straight") == []
    with pytest.raises(ValueError, match="without its simulated path"):
        arm_plan(doc, RigidTransform(), 0.0, lift=0.2, follow="simulated")
    # straight down onto the grasp, from twice REPLAY_REACH; the fifth is the first within it
    heights = 0.3 + REPLAY_REACH * np.array([2.0, 1.6, 1.3, 1.1, 0.8, 0.6, 0.4, 0.2, 0.0])
    doc["approach"] = {"waypoints": [
        {**pose_doc(RigidTransform(down.rotation(), [0.0, 0.0, z])), "t": 0.5 * k,
         "joints": {**OPEN, "f1_proximal": 0.1 * k}} for k, z in enumerate(heights)]}
    kept = replayed_waypoints(doc)  # "simulated" unless told
    assert [w["t"] for w in kept] == [w["t"] for w in doc["approach"]["waypoints"][4:]]
    assert arm_plan(doc, RigidTransform(), 0.0, lift=0.2).finger_knots is None  # the default
    plan = arm_plan(doc, RigidTransform(), 0.0, lift=0.2, follow="simulated")
    assert plan.times[:len(kept) + 1] == pytest.approx([0.0, *(1.0 + 0.5 * k for k in
                                                               range(len(kept)))])
    assert plan.t_arrive == pytest.approx(1.0 + 0.5 * (len(kept) - 1))
    assert len(plan.finger_times) == len(plan.finger_knots)
    assert [k["f1_proximal"] for k in plan.finger_knots[1:len(kept) + 1]] == \
        pytest.approx([0.1 * k for k in range(4, 9)])
    assert plan.finger_knots[-1]["f1_proximal"] == pytest.approx(OPEN["f1_proximal"] + SQUEEZE)
    assert plan.clearance.clear()


@pytest.mark.slow
def test_an_arm_picks_a_benchmark_object_from_its_table(tmp_path):
    from drake_holegrasp.config import override, table_under
    from drake_holegrasp.objects.caging_set import benchmark_object, load_benchmark_mesh
    from drake_holegrasp.objects.sampling import sample_surface
    from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1
    from drake_holegrasp.procedure1.export import GRASPS_JSON, read_grasps

    mesh = load_benchmark_mesh(benchmark_object("mug_pb"))
    table = table_under(mesh.vertices)
    points = sample_surface(mesh, 2100, noise=0.003, seed=0)
    config = override(Procedure1Config(), table=table, pick=True, max_hypotheses=8,
                      grasp_search=False, force_closure=False, confirm_top=0)
    run_procedure1(points, mesh, tmp_path, config=config, workers=2, progress=False)
    grasps = [g for g in read_grasps(tmp_path / GRASPS_JSON, mesh)
              if g["quality"].get("held", {}).get("pick")]
    assert grasps, "no grasp the pick test passed"
    picks = [execute_grasp(g, mesh, table=table) for g in grasps[:3]]
    print("arm picks of the pick test's grasps:",
          [(g["key"], p.picked, round(p.rise, 3)) for g, p in zip(grasps, picks)])
    assert any(p.picked for p in picks)
