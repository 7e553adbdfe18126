"""An arm executes an exported grasp (issue 37 item 4; tutorial 5 runs it on the cup): the path
it plans reaches every pose, a grasp no place on the table reaches is refused in one line, and
(slow) a benchmark object on its table is picked by the arm with a grasp the pick test passed."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from drake_holegrasp.evaluation.arm_pick import (
    PRE_GRASP,
    ArmKinematics,
    ReachError,
    execute_grasp,
    grasp_path,
    place_arm,
)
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
    assert np.allclose(path[-1].translation(), [0.0, 0.0, 0.5])
    base, qs = place_arm(doc, RigidTransform(), 0.0, lift=0.2)
    kinematics = ArmKinematics(base)
    for X, q in zip(path, qs):  # forward kinematics of each solution: the pose asked for
        kinematics.plant.SetPositions(kinematics.context, np.r_[q, np.zeros(
            kinematics.plant.num_positions() - 7)])
        reached = kinematics.base.CalcPoseInWorld(kinematics.context)
        assert np.linalg.norm(reached.translation() - X.translation()) < 2e-3
        assert reached.rotation().InvertAndCompose(X.rotation()).ToAngleAxis().angle() < 0.02


def test_a_grasp_no_place_on_the_table_reaches_is_refused_in_one_line():
    deep = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, -2.0])
    with pytest.raises(ReachError, match="lets the arm follow the grasp's approach") as error:
        execute_grasp(_grasp(deep), None, table=0.0)
    assert "\n" not in str(error.value)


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
