"""A partial view from a simulated depth camera, feeding the LoopExtractor (paper Fig. 10).

    object (MultibodyPlant, perception role) -> SceneGraph + RenderEngineVtk
        -> RgbdSensor -> DepthImageToPointCloud (world frame) -> PointCloudNoise
        -> LoopExtractor

The paper used a real RGB-D view of a mug; the same pipeline here runs on a
rendered depth image, so views can be swept to see when the hole is lost.

A camera's cloud is denser where the surface is near and faces it, sparser where it is far
or seen at a slant, so its loops are found at the "local" scale (each edge cut at its own
density, ``topology.scale.local_filtration``) rather than at one length for the cloud:
``experiments.partial_view`` measures both over a sweep of views.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    ClippingRange,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.perception import DepthImageToPointCloud, PointCloud
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from ..objects.in_plant import add_mesh_object
from ..systems import LoopExtractor, LoopSet, cloud_points, to_point_cloud
from ..topology import LoopSettings

RENDERER = "holegrasp_vtk"
#: The scale of a camera cloud's complex (see the module notes).
CAMERA_MAX_EDGE = "local"


def camera_pose_looking_at(eye, target, up=(0.0, 0.0, 1.0)) -> RigidTransform:
    """X_WC of a camera at ``eye`` looking at ``target`` (Drake: +z forward, +y down)."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RigidTransform(RotationMatrix(np.stack([x, y, z], axis=1)), eye)


def view_pose(target, distance: float, azimuth_deg: float, elevation_deg: float) -> RigidTransform:
    """A camera on a sphere around ``target`` (azimuth from +x, elevation from the xy-plane)."""
    a, e = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
    eye = np.asarray(target, float) + distance * np.array(
        [np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    return camera_pose_looking_at(eye, target)


class PointCloudNoise(LeafSystem):
    """Keeps the finite points of a cloud, subsamples them, adds Gaussian noise.

    .. pydrake_system::

        name: PointCloudNoise
        input_ports:
        - point_cloud
        output_ports:
        - point_cloud

    Input ports:
        point_cloud: AbstractValue[PointCloud] (e.g. from DepthImageToPointCloud).
    Output ports:
        point_cloud: AbstractValue[PointCloud], finite, at most ``max_points``.

    Args:
        sigma: noise standard deviation per coordinate (m).
        max_points: keep at most this many points (evenly strided, deterministic);
            None keeps them all.
        seed: noise seed.
    """

    def __init__(self, sigma: float = 0.003, max_points: int | None = 3000, seed: int = 0):
        super().__init__()
        self._sigma, self._seed = float(sigma), int(seed)
        self._max = None if max_points is None else int(max_points)
        self.DeclareAbstractInputPort("point_cloud", AbstractValue.Make(PointCloud(0)))
        self.DeclareAbstractOutputPort("point_cloud", lambda: AbstractValue.Make(PointCloud(0)),
                                       self._calc)

    def _calc(self, context, output) -> None:
        xyz = cloud_points(self.get_input_port().Eval(context))
        if self._max is not None and len(xyz) > self._max:
            idx = np.unique(np.linspace(0, len(xyz) - 1, self._max).round().astype(int))
            xyz = xyz[idx]
        if self._sigma > 0 and len(xyz):
            xyz = xyz + np.random.default_rng(self._seed).normal(0, self._sigma, xyz.shape)
        output.set_value(to_point_cloud(xyz))


@dataclass
class ViewResult:
    points: np.ndarray  # (N, 3) world-frame noisy cloud
    raw_points: int  # finite points in the depth image
    loops: LoopSet
    camera: RigidTransform


def _view_diagram(mesh, camera, width, height, fov_y, sigma, max_points, seed,
                  max_edge=None):
    """object -> RgbdSensor -> DepthImageToPointCloud -> PointCloudNoise [-> LoopExtractor].

    Returns:
        (builder, to_cloud, noise, extractor or None), not yet built.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))
    add_mesh_object(plant, mesh)
    plant.Finalize()
    core = RenderCameraCore(RENDERER, CameraInfo(width, height, fov_y), ClippingRange(0.05, 5.0),
                            RigidTransform())
    sensor = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), camera,
                                          DepthRenderCamera(core, DepthRange(0.06, 4.5))))
    to_cloud = builder.AddSystem(DepthImageToPointCloud(core.intrinsics()))
    noise = builder.AddSystem(PointCloudNoise(sigma, max_points, seed))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    builder.Connect(sensor.depth_image_32F_output_port(), to_cloud.depth_image_input_port())
    builder.Connect(sensor.body_pose_in_world_output_port(), to_cloud.camera_pose_input_port())
    builder.Connect(to_cloud.point_cloud_output_port(), noise.get_input_port())
    extractor = None
    if max_edge is not None:
        extractor = builder.AddSystem(LoopExtractor(LoopSettings(max_edge=max_edge)))
        builder.Connect(noise.get_output_port(), extractor.get_input_port())
    return builder, to_cloud, noise, extractor


def depth_cloud(mesh: trimesh.Trimesh, camera: RigidTransform, *, width: int = 1280,
                height: int = 960, fov_y: float = np.deg2rad(45), sigma: float = 0.003,
                max_points: int | None = None, seed: int = 0) -> np.ndarray:
    """The noisy world-frame cloud of one rendered depth view, every finite pixel.

    Args:
        mesh: the object (world frame); camera: X_WC, e.g. from :func:`view_pose`.
        width, height, fov_y: the depth camera; sigma: sensor noise (m).
        max_points: cap on the cloud (None: full resolution).

    Returns:
        (N, 3) points.
    """
    builder, _, noise, _ = _view_diagram(mesh, camera, width, height, fov_y, sigma,
                                         max_points, seed)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    cloud = noise.get_output_port().Eval(noise.GetMyContextFromRoot(ctx))
    return np.asarray(cloud.xyzs(), dtype=np.float64).T


def partial_view(
    mesh: trimesh.Trimesh,
    camera: RigidTransform,
    *,
    width: int = 320,
    height: int = 240,
    fov_y: float = np.deg2rad(45),
    sigma: float = 0.003,
    max_points: int = 3000,
    max_edge: float | str = CAMERA_MAX_EDGE,
    seed: int = 0,
) -> ViewResult:
    """Render one depth view of ``mesh`` and extract the loops of its cloud, in one diagram.

    Args:
        mesh: the object (world frame).
        camera: X_WC, e.g. from :func:`view_pose`.
        width, height, fov_y: the depth camera.
        sigma: sensor noise (m); max_points: cloud size cap (the paper's view has 3213).
        max_edge: the loops' scale (a length in m or a named scale; see the module notes).
        seed: the noise's seed.
    """
    builder, to_cloud, noise, extractor = _view_diagram(
        mesh, camera, width, height, fov_y, sigma, max_points, seed, max_edge)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    raw = np.asarray(to_cloud.point_cloud_output_port().Eval(
        to_cloud.GetMyContextFromRoot(ctx)).xyzs()).T
    cloud = noise.get_output_port().Eval(noise.GetMyContextFromRoot(ctx))
    points = np.asarray(cloud.xyzs(), dtype=np.float64).T
    if len(points) < 4:
        return ViewResult(points, int(np.isfinite(raw).all(axis=1).sum()), LoopSet(), camera)
    loops = extractor.get_output_port().Eval(extractor.GetMyContextFromRoot(ctx))
    return ViewResult(points, int(np.isfinite(raw).all(axis=1).sum()), loops, camera)
