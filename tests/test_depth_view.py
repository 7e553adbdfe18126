"""The simulated depth camera: a world-frame cloud that feeds the LoopExtractor."""

from __future__ import annotations

import numpy as np
import trimesh

from drake_holegrasp.diagrams.depth_view import camera_pose_looking_at, partial_view, view_pose
from drake_holegrasp.experiments.partial_view import handle_loop
from drake_holegrasp.objects import make_object


def test_look_at_points_the_optical_axis():
    X = camera_pose_looking_at([1.0, 0.0, 0.5], [0.0, 0.0, 0.5])
    np.testing.assert_allclose(X.rotation().matrix()[:, 2], [-1, 0, 0], atol=1e-12)
    assert X.rotation().matrix()[2, 1] < 0  # image +y points down


def test_oblique_view_cloud_is_in_world_frame_and_has_the_handle():
    mesh = make_object("cup")
    view = partial_view(mesh, view_pose(mesh.bounds.mean(axis=0), 0.7, -30, 35), sigma=0.0)
    assert 1000 < len(view.points) <= 3000
    assert np.isfinite(view.points).all()
    d = np.abs(trimesh.proximity.signed_distance(mesh, view.points[::10]))
    assert np.percentile(d, 95) < 0.004  # on the surface, in world coordinates
    assert handle_loop(view.loops) is not None


def test_side_view_at_handle_height_loses_the_hole():
    # Straight at the handle, level with it: the bar hides the hole's far side and
    # the cloud separates (reported in the partial-view experiment, not hidden).
    mesh = make_object("cup")
    view = partial_view(mesh, view_pose(mesh.bounds.mean(axis=0), 0.7, 0, 0))
    assert handle_loop(view.loops) is None


def test_full_resolution_cloud_keeps_every_finite_pixel():
    # The loops benchmark's sensor-scale input: every pixel on the cup, 4x the pixels
    # for twice the resolution, on the surface.
    from drake_holegrasp.diagrams.depth_view import depth_cloud

    mesh = make_object("cup")
    camera = view_pose(mesh.bounds.mean(axis=0), 0.7, -30, 35)
    small = depth_cloud(mesh, camera, width=160, height=120, sigma=0.0)
    large = depth_cloud(mesh, camera, width=320, height=240, sigma=0.0)
    assert np.isfinite(large).all() and len(small) > 300
    assert 3.5 < len(large) / len(small) < 4.5
    assert len(large) == partial_view(mesh, camera, sigma=0.0).raw_points
    d = np.abs(trimesh.proximity.signed_distance(mesh, large[::20]))
    assert np.percentile(d, 95) < 0.004


def test_a_slanted_view_keeps_the_handle_at_the_cameras_local_scale():
    """From above and beside the handle (azimuth 120, elevation 60 deg) the view is sparse
    where the handle is: the cloud-wide spacing rule tears it, the camera's local scale
    (each edge at its own density) finds the handle's loop, at every noise seed."""
    mesh = make_object("cup")
    camera = view_pose(mesh.bounds.mean(axis=0), 0.7, 120, 60)
    found = {scale: sum(handle_loop(partial_view(mesh, camera, seed=seed,
                                                 max_edge=scale).loops) is not None
                        for seed in range(3))
             for scale in ("local", "spacing")}
    assert found == {"local": 3, "spacing": 0}, found


def test_sweep_figures_count_views_seeds_and_other_loops():
    from drake_holegrasp.experiments.partial_view import sweep_figures

    sweep = [{"max_edge": scale, "azimuth": az, "elevation": 0.0, "seed": seed,
              "loops": loops, "handle_found": found}
             for scale, az, seed, loops, found in [
                 ("local", 0, 0, 2, True), ("local", 0, 1, 1, False),
                 ("local", 30, 0, 0, False), ("local", 30, 1, 1, True),
                 (0.04, 0, 0, 1, True), (0.04, 0, 1, 3, True),
                 (0.04, 30, 0, 0, False), (0.04, 30, 1, 0, False)]]
    rows = {r["max_edge"]: r for r in sweep_figures(sweep)}
    assert rows["local"] == {"max_edge": "local", "views": 2, "views_found": 1, "pairs": 4,
                             "pairs_found": 2, "other_loops": 2}
    assert rows[0.04] == {"max_edge": 0.04, "views": 2, "views_found": 1, "pairs": 4,
                          "pairs_found": 2, "other_loops": 2}
