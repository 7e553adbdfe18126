"""Grasps exported for a robot (issue 37): the frames are what they say, and a grasp read back
from grasps.json onto a fresh hand, around the object loaded again from its name, links its
loop as the run's record says and holds the same escape load."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drake_holegrasp.errors import InputFileError


@pytest.fixture(scope="module")
def torus_run(tmp_path_factory):
    from drake_holegrasp.config import override
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1

    out = tmp_path_factory.mktemp("torus")
    src = resolve_input("torus")
    config = override(Procedure1Config(), max_hypotheses=4)
    result = run_procedure1(src.points, src.mesh, out, config=config, workers=1,
                            progress=False, label="torus")
    return out, result


def _hand_curves(X_WS, p, distal):
    from drake_holegrasp.hand.grasp_export import _kinematics

    hand, context = _kinematics()
    hand.set_start(context, X_WS)
    hand.set_positions(context, p, distal)
    return hand.control_curves(context)


def test_a_grasp_read_back_links_and_holds_as_its_record_says(torus_run):
    from drake_holegrasp.evaluation.protocols import ValidationParams
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.hand.grasp_export import held_state
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1.export import GRASPS_JSON, GRASPS_YAML, read_grasps
    from drake_holegrasp.topology.linking import gauss_linking

    out, result = torus_run
    again = resolve_input("torus")  # the object loaded again, as a user would
    grasps = read_grasps(out / GRASPS_JSON, again.mesh)
    records = {r.key: r for r in result.simulated}
    assert len(grasps) == len(records) >= 3
    assert read_grasps(out / GRASPS_YAML, again.mesh) == grasps
    loops = result.loop_set.loops
    for g in grasps:
        X, p, distal = held_state(g)
        curves = _hand_curves(X, p, distal)
        linking = [gauss_linking(c, loops[g["loop"]].points, False, True) for c in curves]
        assert np.allclose(linking, records[g["key"]].linking, atol=0.01), g["key"]
    best = grasps[0]
    X, p, distal = held_state(best)
    tester = GraspTester(again.mesh)
    load, _ = tester.escape_load(ValidationParams().escape_load(),
                                 HeldGrasp(X, p, distal, loops[best["loop"]].points))
    full = ValidationParams().escape_max_load
    assert (load >= full) == (records[best["key"]].load_g >= full)
    print(f"best {best['key']}: escape load {load:.2f} g read back, "
          f"{records[best['key']].load_g:.2f} g recorded")


def test_the_exported_frames_are_what_they_say(torus_run):
    from drake_holegrasp.hand.barrett_sdf import PALM_SURFACE_Z
    from drake_holegrasp.hand.grasp_export import pose_from_doc
    from drake_holegrasp.procedure1.export import GRASPS_JSON

    out, _ = torus_run
    doc = json.loads((out / GRASPS_JSON).read_text())
    assert doc["hand"]["base_frame"] == "bh_palm" and np.allclose(doc["X_WO"], np.eye(4))
    for g in doc["grasps"]:
        for block in (g["grasp"], g["pre_grasp"]):
            base, palm = (np.asarray(block[k]["matrix"]) for k in ("base", "palm"))
            # the palm surface's centre sits PALM_SURFACE_Z along the base's z
            assert np.allclose(palm[:3, 3], base[:3, 3] + PALM_SURFACE_Z * base[:3, 2])
            assert np.allclose(pose_from_doc(block["base"]).GetAsMatrix4(), base)
            assert np.allclose(block["joints"]["f1_spread"], block["joints"]["f2_spread"])
        way = g["approach"]["waypoints"]
        assert np.allclose(way[0]["matrix"], g["pre_grasp"]["base"]["matrix"])
        assert np.allclose(way[-1]["matrix"], g["grasp"]["base"]["matrix"])
        travel = (np.asarray(way[-1]["translation"]) - way[0]["translation"])
        assert np.isclose(np.linalg.norm(travel), g["approach"]["distance"])
    assert [g["rank"] for g in doc["grasps"]] == list(range(1, len(doc["grasps"]) + 1))


def test_a_grasp_file_for_another_object_or_hand_is_refused(torus_run, tmp_path):
    from drake_holegrasp.hand.grasp_export import held_state
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1.export import GRASPS_JSON, read_grasps

    out, _ = torus_run
    with pytest.raises(InputFileError, match="another object"):
        read_grasps(out / GRASPS_JSON, resolve_input("torus", scale=1.1).mesh)
    doc = json.loads((out / GRASPS_JSON).read_text())
    doc["hand"]["sha256"] = "0" * 64
    other = tmp_path / "other_hand.json"
    other.write_text(json.dumps(doc))
    with pytest.raises(InputFileError, match="another hand"):
        read_grasps(other)
    grasp = read_grasps(out / GRASPS_JSON)[0]
    grasp["grasp"]["base"]["quaternion_wxyz"] = [2.0, 0.0, 0.0, 0.0]
    with pytest.raises(InputFileError, match="length 2"):
        held_state(grasp)
    del grasp["grasp"]["joints"]["f3_distal"]
    grasp["grasp"]["base"]["quaternion_wxyz"] = [1.0, 0.0, 0.0, 0.0]
    with pytest.raises(InputFileError, match="f3_distal"):
        held_state(grasp)
