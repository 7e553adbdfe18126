"""Grasp maths: frames, start pose, obstruction, SDF, and Gamma's Jacobian."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from drake_holegrasp.diagrams.scene import make_hand_scene
from drake_holegrasp.grasping import (
    ControllerParams,
    jacobian_transpose_step,
    loop_centre,
    mesh_distance_field,
    obstruction,
    segment_frame,
    segment_frames,
    start_pose,
    task_map,
)
from drake_holegrasp.grasping.start_pose import segment_triangle_hits
from drake_holegrasp.hand.layout import STATE_LOWER, STATE_UPPER, palm_height
from drake_holegrasp.hand.planning import hand_curves
from drake_holegrasp.topology import winding_number

SQUARE = np.array([[0, 0, 0], [0.2, 0, 0], [0.2, 0.2, 0], [0, 0.2, 0]], dtype=float)


def test_segment_frame_is_orthonormal_and_points_inwards():
    f = segment_frame(SQUARE, 0)
    np.testing.assert_allclose(f.midpoint, [0.1, 0, 0])  # (X_i + X_{i+1}) / 2
    np.testing.assert_allclose(f.tangent, [1, 0, 0])
    np.testing.assert_allclose(f.v1, [0, 1, 0])
    np.testing.assert_allclose(f.v2, [0, 0, 1])
    np.testing.assert_allclose(f.rotation().T @ f.rotation(), np.eye(3), atol=1e-12)
    assert np.linalg.det(f.rotation()) == pytest.approx(1.0)
    np.testing.assert_allclose(f.project(f.midpoint + 0.3 * f.v1), [0.3, 0.0], atol=1e-12)
    assert f.plane_offset(f.midpoint + 0.05 * f.tangent) == pytest.approx(0.05)
    for g in segment_frames(SQUARE):
        assert (g.centre - g.midpoint) @ g.v1 > 0


def test_an_approach_angle_turns_v1_and_v2_about_the_tangent():
    f = segment_frame(SQUARE, 0)
    g = segment_frame(SQUARE, 0, np.pi / 2)
    assert g.approach == pytest.approx(np.pi / 2) and f.approach == 0.0
    np.testing.assert_allclose(g.v1, f.v2, atol=1e-12)  # a quarter turn: V1 -> V2
    np.testing.assert_allclose(g.v2, -f.v1, atol=1e-12)
    np.testing.assert_allclose(g.tangent, f.tangent)
    np.testing.assert_allclose(g.midpoint, f.midpoint)
    h = segment_frame(SQUARE, 0, 0.3)
    np.testing.assert_allclose(h.rotation().T @ h.rotation(), np.eye(3), atol=1e-12)
    np.testing.assert_allclose(np.cross(h.tangent, h.v1), h.v2, atol=1e-12)
    assert h.v1 @ f.v1 == pytest.approx(np.cos(0.3))
    # The plane Pi_i is the same: the projections differ by the rotation only.
    y = np.array([0.13, 0.07, -0.04])
    assert np.linalg.norm(h.project(y)) == pytest.approx(np.linalg.norm(f.project(y)))


def test_loop_centre_is_length_weighted():
    # A triangle with one long side: the wire centroid, not the vertex mean.
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 0.1, 0]], dtype=float)
    lengths = np.linalg.norm(np.roll(tri, -1, 0) - tri, axis=1)
    mids = (tri + np.roll(tri, -1, 0)) / 2
    np.testing.assert_allclose(loop_centre(tri), (mids * lengths[:, None]).sum(0) / lengths.sum())


def test_degenerate_frame_falls_back():
    # L - M parallel to T: a straight-ish loop where the centre lies on the segment line.
    pts = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1e-12, 0]], dtype=float)
    f = segment_frame(pts, 0)
    assert abs(f.v1 @ f.tangent) < 1e-9 and np.linalg.norm(f.v1) == pytest.approx(1)
    with pytest.raises(IndexError):
        segment_frame(SQUARE, 4)


def test_start_pose_faces_target_with_positive_windings():
    f = segment_frame(SQUARE, 0)
    curves = hand_curves(ControllerParams().initial_state())  # the pre-shaped hand
    s = start_pose(f, curves, palm_height(), 0.5)
    np.testing.assert_allclose(s.palm_centre, f.midpoint - 0.5 * f.v1)
    np.testing.assert_allclose(s.rotation[:, 2], f.v1)  # palm normal towards M
    np.testing.assert_allclose(abs(s.rotation[:, 0] @ f.tangent), 1.0)  # fingers in Pi
    assert np.all(s.windings > 0)
    world = curves @ s.rotation.T + s.base_position
    for c, w in zip(world, s.windings):
        assert winding_number(f.project(c)) == pytest.approx(w)


def test_obstruction_with_clearance():
    f = segment_frame(SQUARE, 0)
    # A wall between the hand (at M - 0.5 V1) and M, 0.3 m from M.
    wall = trimesh.creation.box(extents=[1, 0.01, 1])
    wall.apply_translation(f.midpoint - 0.3 * f.v1)
    hand = f.midpoint - 0.5 * f.v1
    blocked, where = obstruction(f, hand, wall.vertices, wall.faces, clearance=0.05)
    assert blocked and where == pytest.approx(0.305, abs=1e-6)
    assert obstruction(f, hand, wall.vertices, wall.faces, clearance=0.31) == (False, None)




@pytest.fixture(scope="module")
def cup_setup():
    from drake_holegrasp.objects import make_object

    mesh = make_object("cup")
    return mesh, mesh_distance_field(mesh)


def test_task_jacobian_matches_finite_differences(cup_setup):
    mesh, distance = cup_setup
    scene = make_hand_scene()
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    # A target segment on the handle's outer bar, the hand near it.
    loop = np.array([[0.19, 0, 0.06], [0.19, 0, 0.17], [0.1, 0, 0.17], [0.1, 0, 0.06]])
    frame = segment_frame(loop, 0)
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(6):
        base = frame.midpoint - (0.16 + 0.05 * rng.random()) * frame.v1
        p = np.r_[base + rng.normal(0, 0.01, 3), rng.normal(0, 0.2, 3), rng.uniform(0.1, 1.2, 4)]
        hand.set_positions(ctx, p)
        gamma, jac = task_map(frame, hand.kinematics(ctx), distance)
        h = 1e-7
        num = np.zeros_like(jac)
        for i in range(10):
            d = np.zeros(10)
            d[i] = h
            hand.set_positions(ctx, p + d)
            gp = task_map(frame, hand.kinematics(ctx), distance)[0]
            hand.set_positions(ctx, p - d)
            gm = task_map(frame, hand.kinematics(ctx), distance)[0]
            num[:, i] = (gp - gm) / (2 * h)
        for row in range(5):
            scale = np.abs(num[row]).max()
            if scale < 1e-9:
                assert np.abs(jac[row]).max() < 1e-6
                continue
            assert np.abs(jac[row] - num[row]).max() / scale < 1e-5, (row, jac[row], num[row])
        checked += 1
    assert checked == 6


def test_controller_step_asks_for_more_winding_and_is_clamped():
    params = ControllerParams()
    gamma = np.array([0.2, 0.2, 0.01, 0.0, 0.0])
    jac = np.zeros((5, 10))
    jac[0, 2] = jac[1, 2] = 5.0  # moving along z raises both windings
    p = jacobian_transpose_step(np.zeros(10), gamma, jac, params, lower=STATE_LOWER,
                                upper=STATE_UPPER)
    assert p[2] == pytest.approx(params.max_translation)  # clamped
    assert np.count_nonzero(p) == 1
    small = jacobian_transpose_step(np.zeros(10), gamma, jac * 1e-3, params, lower=STATE_LOWER,
                                    upper=STATE_UPPER)
    assert small[2] == pytest.approx(params.gain * 2 * 5e-3 * params.delta)


def test_obstruction_footprint_sees_what_the_centre_line_misses():
    f = segment_frame(SQUARE, 0)
    hand = f.midpoint - 0.5 * f.v1
    # A post 0.3 m out along the approach, 4 cm to the side of the centre line.
    post = trimesh.creation.box(extents=[0.02, 0.02, 0.02])
    post.apply_translation(f.midpoint - 0.3 * f.v1 + 0.04 * f.v2)
    assert obstruction(f, hand, post.vertices, post.faces, clearance=0.05) == (False, None)
    blocked, where = obstruction(f, hand, post.vertices, post.faces, clearance=0.05,
                                 footprint=(0.04, 0.045))
    assert blocked and where == pytest.approx(0.31, abs=1e-6)  # the far face of the post


def test_crossings_through_a_shared_edge_count_once():
    # The line through a box face's centre crosses the diagonal both its triangles share.
    f = segment_frame(SQUARE, 0)
    hand = f.midpoint - 0.5 * f.v1
    slab = trimesh.creation.box(extents=[1, 0.07, 1])
    slab.apply_translation(f.midpoint - 0.2 * f.v1)
    hits = segment_triangle_hits(f.midpoint, hand, slab.vertices, slab.faces)
    np.testing.assert_allclose(hits, [0.165, 0.235], atol=1e-9)


def test_planning_is_plain_numpy_and_picks_the_free_segment():
    # A square loop, a toy hand (two straight curves in its base frame), a wall that
    # blocks the approach to the first segment only.
    from drake_holegrasp.grasping import best_segment, plan_segments
    from drake_holegrasp.grasping.planning import FALLBACK_APPROACHES

    arc = np.linspace(-1, 1, 8)
    curves = np.stack([np.c_[-0.1 * np.cos(arc), 0.1 * np.sin(arc), 0.1 + 0 * arc],
                       np.c_[0.1 * np.cos(arc), 0.1 * np.sin(arc), 0.1 + 0 * arc]])
    f0 = segment_frame(SQUARE, 0)
    wall = trimesh.creation.box(extents=[0.05, 0.01, 0.05])
    wall.apply_translation(f0.midpoint - 0.3 * f0.v1)
    cloud = np.random.default_rng(0).uniform(-0.5, 0.5, (50, 3)) + [0.1, 0.1, 2.0]
    plans = plan_segments(cloud, SQUARE, 3, wall.vertices, surface_triangles=wall.faces,
                          curves_in_hand=curves, palm_height=0.08)
    assert [p.segment for p in plans] == [0, 1, 2, 3] and {p.loop for p in plans} == {3}
    assert [p.obstructed for p in plans] == [True, False, False, False]
    np.testing.assert_allclose(plans[1].start.palm_centre,
                               plans[1].frame.midpoint - 0.5 * plans[1].frame.v1)
    assert best_segment(plans).segment != 0
    # With the fallback, segment 0 is approached from another side of its plane instead.
    fallback = plan_segments(cloud, SQUARE, 3, wall.vertices, surface_triangles=wall.faces,
                             curves_in_hand=curves, palm_height=0.08,
                             approach_fallback=True)
    assert not any(p.obstructed for p in fallback)
    assert fallback[0].approach in FALLBACK_APPROACHES
    assert [p.approach for p in fallback[1:]] == [0.0, 0.0, 0.0]
    turned = fallback[0].frame
    np.testing.assert_allclose(fallback[0].start.palm_centre, turned.midpoint - 0.5 * turned.v1)
    # The chosen one is the freest of the unobstructed fallbacks.
    from drake_holegrasp.grasping.start_pose import approach_clearance

    free = {}
    for a in FALLBACK_APPROACHES:
        frame = segment_frame(SQUARE, 0, a)
        palm = start_pose(frame, curves, 0.08).palm_centre
        if not obstruction(frame, palm, wall.vertices, wall.faces, clearance=0.05)[0]:
            free[a] = approach_clearance(frame, palm, cloud)
    assert fallback[0].approach == max(free, key=free.get)
    assert fallback[0].clearance == pytest.approx(max(free.values()))
    # The search (the default's) leaves a loop with a free paper approach as the paper has it.
    searched = plan_segments(cloud, SQUARE, 3, wall.vertices, surface_triangles=wall.faces,
                             curves_in_hand=curves, palm_height=0.08, approach_search=True)
    assert [(p.obstructed, p.approach) for p in searched] == [(p.obstructed, p.approach)
                                                             for p in plans]


def test_the_approach_search_turns_every_segment_of_a_loop_the_paper_cannot_approach():
    # Four walls, one in front of each segment of the square: every paper approach is
    # obstructed, so without the search the loop is left untried.
    from drake_holegrasp.grasping import plan_segments

    arc = np.linspace(-1, 1, 8)
    curves = np.stack([np.c_[-0.1 * np.cos(arc), 0.1 * np.sin(arc), 0.1 + 0 * arc],
                       np.c_[0.1 * np.cos(arc), 0.1 * np.sin(arc), 0.1 + 0 * arc]])
    walls = []
    for i in range(4):
        f = segment_frame(SQUARE, i)
        wall = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
        wall.apply_translation(f.midpoint - 0.3 * f.v1)
        walls.append(wall)
    walls = trimesh.util.concatenate(walls)
    cloud = np.random.default_rng(0).uniform(-0.5, 0.5, (50, 3)) + [0.1, 0.1, 2.0]
    options = dict(surface_triangles=walls.faces, curves_in_hand=curves, palm_height=0.08)
    paper = plan_segments(cloud, SQUARE, 0, walls.vertices, **options)
    assert all(p.obstructed for p in paper)
    searched = plan_segments(cloud, SQUARE, 0, walls.vertices, approach_search=True, **options)
    fallback = plan_segments(cloud, SQUARE, 0, walls.vertices, approach_fallback=True, **options)
    assert not any(p.obstructed for p in searched)
    assert all(p.approach != 0.0 for p in searched)
    # where every approach is blocked, the search plans what the per-segment fallback does
    assert [p.approach for p in searched] == [p.approach for p in fallback]
    assert [p.clearance for p in searched] == [p.clearance for p in fallback]
