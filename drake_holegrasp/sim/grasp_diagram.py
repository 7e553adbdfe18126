"""Grasp hypotheses as a Drake diagram, end to end: built once per object, run many times.

    point cloud -> LoopExtractor -> SegmentSelector -> TopologyCoordinates
        -> JacobianTransposeController -> AutoGrasp -> TorqueSwitch
        -> MultibodyPlant (Barrett, object) -> LinkingMonitor, loggers,
        Meshcat (+ control curves per time slice)

The loops are computed once per object (``loops_of``) and passed in; the
LoopExtractor inside finds the same loops from the cloud on its input port, with
the same options. Each run sets its target segment and the hand's start pose in
a fresh context (``GraspDiagram.prepare``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantValueSource, LogVectorOutput

from ..config import GraspConfig
from ..grasping import planning
from ..grasping.baselines import sampled_start_pose
from ..grasping.distance import MeshDistanceField, mesh_distance_field
from ..grasping.frames import SegmentFrame, segment_frame
from ..grasping.planning import (  # noqa: F401  (re-exported: the planning API with LoopSets)
    DEFAULT_CLEARANCE,
    SegmentPlan,
    best_segment,
    delaunay_surface,
    port_points,
)
from ..grasping.start_pose import DEFAULT_STANDOFF, StartPose, start_pose
from ..grasping.task_map import ControllerParams
from ..hand.plant import STATE_NAMES, hand_curves, palm_height
from ..objects.cache import BoundedCache, array_digest
from ..systems import (
    AutoGrasp,
    JacobianTransposeController,
    LinkingMonitor,
    LoopExtractor,
    LoopSet,
    Phase,
    SegmentSelector,
    TopologyCoordinates,
    TorqueSwitch,
    to_point_cloud,
)
from ..topology import DEFAULT_MAX_EDGE, compute_loops
from ..topology.holes import DEFAULT_HOLE_RATIO
from ..topology.loops import DEFAULT_MAX_SEGMENT
from .curve_drawing import ControlCurveDrawer, draw_target
from .meshcat_draw import draw_points, look_at, write_html
from .scene import drive_hand, make_hand_scene

log = logging.getLogger(__name__)

#: The outputs logged when a diagram is built with a ``log_period``.
LOGGED_OUTPUTS = ("gamma", "linking", "phase")

#: Distance fields of the last few meshes: a worker meets one object's hypotheses together,
#: and a long batch must not keep every object's field.
_DISTANCE_CACHE = BoundedCache(size=4)


def object_distance(mesh: trimesh.Trimesh, signed: bool = True) -> MeshDistanceField:
    """The distance field of a mesh (unsigned for an open surface), built once per mesh."""
    key = (array_digest(mesh.vertices, mesh.faces), signed)
    return _DISTANCE_CACHE.get(key, lambda: mesh_distance_field(mesh, signed))


def view_surface(points: np.ndarray,
                 max_edge: float | str = DEFAULT_MAX_EDGE) -> trimesh.Trimesh:
    """The filtered Delaunay surface of a cloud as a mesh: all a robot has of an object
    it sees from one side (open, so its distance field is unsigned)."""
    vertices, triangles = delaunay_surface(points, max_edge)
    return trimesh.Trimesh(vertices, triangles, process=False)


def potential_field(points: np.ndarray, object_mesh: trimesh.Trimesh,
                    config: GraspConfig) -> MeshDistanceField:
    """The distance field the controller's collision potential reads: the true object's,
    or with ``config.potential_surface == "view"`` that of the cloud's own surface."""
    if config.potential_surface == "view":
        return object_distance(view_surface(points, config.max_edge), signed=False)
    return object_distance(object_mesh)


def loops_of(points: np.ndarray, max_edge: float | str = DEFAULT_MAX_EDGE,
             max_segment: float = DEFAULT_MAX_SEGMENT, fill_voids: bool = True,
             min_persistence: float | None = None, holes: str = "holes",
             hole_ratio: float = DEFAULT_HOLE_RATIO) -> LoopSet:
    """The loops of these points as a LoopSet (see compute_loops for the options;
    :func:`loops_for` takes them from a GraspConfig)."""
    pts = port_points(points)
    r = compute_loops(pts, max_edge, max_segment, fill_voids=fill_voids,
                      min_persistence=min_persistence, holes=holes, hole_ratio=hole_ratio)
    # the length the scale resolved to, so every later complex of this cloud matches
    return LoopSet(r.loops, r.refined, r.complex.betti, r.complex.max_edge, max_segment, len(pts),
                   fill_voids, min_persistence, holes, hole_ratio)


def loops_for(points: np.ndarray, config: GraspConfig) -> LoopSet:
    """The loops of these points with a run's settings."""
    return loops_of(points, config.max_edge, config.max_segment, config.fill_voids,
                    config.min_persistence, config.holes, config.hole_ratio)


def target_frame(loops: LoopSet, loop: int, segment: int, refined: bool = False) -> SegmentFrame:
    if not 0 <= loop < len(loops.loops):
        raise IndexError(f"loop {loop} requested but there are {len(loops.loops)} loop(s)")
    pts = loops.refined[loop] if refined else loops.loops[loop].points
    return segment_frame(pts, segment)


def start_curves(params: ControllerParams | None = None) -> np.ndarray:
    """(2, 8, 3) our hand's control curves as it starts (pre-shaped), in its base frame."""
    return hand_curves((params or ControllerParams()).initial_state())


def plan_start(frame: SegmentFrame, standoff: float = DEFAULT_STANDOFF,
               params: ControllerParams | None = None) -> StartPose:
    """The start pose of a segment, with the hand in the controller's pre-shape."""
    return start_pose(frame, start_curves(params), palm_height(), standoff)


def plan_segments(points: np.ndarray, loops: LoopSet, loop: int, surface_vertices: np.ndarray,
                  surface_triangles: np.ndarray, clearance: float = DEFAULT_CLEARANCE,
                  standoff: float = DEFAULT_STANDOFF, refined: bool = False,
                  footprint: tuple[float, float] | None = None,
                  params: ControllerParams | None = None,
                  approach_fallback: bool = False) -> list[SegmentPlan]:
    """grasping.planning.plan_segments for a loop of a LoopSet, with our hand pre-shaped
    as ``params`` has it (see that function for the arguments)."""
    pts = loops.refined[loop] if refined else loops.loops[loop].points
    return planning.plan_segments(points, pts, loop, surface_vertices, surface_triangles,
                                  start_curves(params), palm_height(), clearance, standoff,
                                  footprint, approach_fallback)


@dataclass
class GraspResult:
    """The record of one grasp hypothesis (JSON-ready through ``to_json``)."""

    loop: int
    segment: int
    start_pose: list
    final_state: dict
    final_distal: list
    windings: list
    gamma: list
    linking: list
    max_linking: float
    fingers_in_contact: list
    contact_patches: int
    penetration_estimate_mm: float
    palm_to_target_m: float
    controller_iterations: int
    converged_time: float | None
    sim_time: float
    wall_time: float
    phase: str
    approach_deg: float = 0.0
    timings: dict = field(default_factory=dict)
    recording: str | None = None
    traces: dict | None = None  # {name: {"t": [...], "values": [[...]]}} if logged
    contact_points: list = field(default_factory=list)  # (k, 3) hand-object patch centroids

    def to_json(self) -> dict:
        return asdict(self)


@dataclass
class GraspDiagram:
    """A grasp diagram for one object, reusable for every hypothesis on it.

    Its exported ports: ``point_cloud`` and ``start_pose`` in; ``loops``,
    ``segment``, ``gamma``, ``linking``, ``phase``, ``done`` and ``contact_results``
    out. The cloud, the target segment (SegmentSelector's parameter) and the hand's
    start pose (the plant's start-frame parameter and the ``start_pose`` input) are
    set per run by :meth:`prepare`. ``logs`` holds the VectorLogSinks of
    LOGGED_OUTPUTS by name when the diagram was built with a ``log_period`` (else it
    is empty); read them with :meth:`traces`.
    """

    diagram: object
    scene: object
    extractor: LoopExtractor | None
    selector: SegmentSelector
    coordinates: TopologyCoordinates
    controller: JacobianTransposeController
    auto_grasp: AutoGrasp
    torque_switch: TorqueSwitch
    linking: LinkingMonitor
    drawer: ControlCurveDrawer | None
    logs: dict
    distance: MeshDistanceField
    potential: MeshDistanceField
    meshcat: Meshcat | None
    points: np.ndarray
    config: GraspConfig
    _cloud: object = field(default=None, repr=False)

    def release(self) -> None:
        """Drop this diagram's per-object data (distance fields, cloud, loops).

        pydrake keeps a diagram's Python systems alive through references that Python's
        garbage collector cannot see, so a diagram dropped by a worker that moves on to
        the next object is never freed, and with it the tens of MB of that object's distance
        field. Releasing the data first keeps a long batch's workers flat
        (benchmarks/worker_memory.py). The diagram cannot run afterwards.
        """
        for system in (self.coordinates, self.extractor):
            if system is not None:
                system.release()
        self.distance = self.potential = None
        self.points = self._cloud = None

    def prepare(self, root_context, loop: int, segment: int, approach: float = 0.0,
                start: StartPose | None = None) -> tuple[SegmentFrame, StartPose]:
        """Set hypothesis (loop, segment) in a root context of this diagram, approached at
        ``approach`` (rad about the segment's tangent; 0: the paper's approach).

        Args:
            start: a start pose of the caller's own (e.g. a sampled grasp planner's)
                instead of the planned one; the segment still names the loop that the
                linking is measured against.
        Returns:
            The target's frame and the start pose.
        """
        if self.extractor is not None:
            if self._cloud is None:  # made once; each run's context gets a copy
                self._cloud = AbstractValue.Make(to_point_cloud(self.points))
            self.diagram.GetInputPort("point_cloud").FixValue(root_context, self._cloud)
        self.selector.set_target(self.selector.GetMyMutableContextFromRoot(root_context),
                                 loop, segment, approach)
        frame = self.selector.get_output_port().Eval(
            self.selector.GetMyContextFromRoot(root_context))
        start = start if start is not None else self._start_pose(frame, loop, segment)
        X_WS = RigidTransform(RotationMatrix(start.rotation), start.base_position)
        self.diagram.GetInputPort("start_pose").FixValue(root_context, AbstractValue.Make(X_WS))
        plant_context = self.scene.plant.GetMyMutableContextFromRoot(root_context)
        self.scene.hand.set_start(plant_context, X_WS)
        if self.meshcat is not None:
            draw_target(self.meshcat, frame)
            look_at(self.meshcat, np.vstack([self.points, start.palm_centre[None]]), 0.9)
        return frame, start

    def traces(self, root_context) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The logged outputs of a run (``log_period`` of :func:`build_grasp_diagram`).

        Returns:
            {name: (times (n,), values (n, size))} for ``gamma``, ``linking`` and
            ``phase``.
        """
        if not self.logs:
            raise ValueError("this diagram logs nothing; build it with log_period=... "
                             "(e.g. 0.05) to read traces")
        out = {}
        for name, sink in self.logs.items():
            log = sink.FindLog(root_context)
            out[name] = (log.sample_times().copy(), log.data().T.copy())
        return out

    def _start_pose(self, frame: SegmentFrame, loop: int, segment: int) -> StartPose:
        """The paper's start pose, or the sampled power-grasp baseline's (seeded per
        hypothesis) toward the surface point nearest the segment's midpoint."""
        config = self.config
        if config.start_mode == "paper":
            return plan_start(frame, config.standoff, config.controller)
        d, grad = self.potential.evaluate(frame.midpoint[None])
        if np.linalg.norm(grad[0]) > 0:
            surface, outward = frame.midpoint - d[0] * grad[0], grad[0]
        else:  # the midpoint is off the surface's band: approach it as the paper does
            surface, outward = frame.midpoint, -frame.v1
        rng = np.random.default_rng([config.start_seed, loop, segment])
        return sampled_start_pose(surface, outward, palm_height(), config.standoff, rng)


def build_grasp_diagram(
    points: np.ndarray,
    object_mesh: trimesh.Trimesh,
    loop: int = 0,
    segment: int = 0,
    loops: LoopSet | None = None,
    config: GraspConfig | None = None,
    refined: bool = False,
    meshcat: Meshcat | None = None,
    extract_loops: bool = True,
    log_period: float | None = None,
) -> GraspDiagram:
    """Wire the grasp diagram of an object: built once, run for any (loop, segment).

    Args:
        points: (N, 3) the object's point cloud (world frame).
        object_mesh: the object's watertight mesh (world frame), welded.
        loop, segment: the target the hand's default start pose is planned for (until
            :meth:`GraspDiagram.prepare` sets another).
        loops: precomputed loops of ``points`` (computed with ``config``'s settings
            if None).
        config: the run's settings (standoff, time step, control period, controller
            and auto-grasp parameters); GraspConfig() if None.
        refined: target segments of the refined loop instead of the exact one.
        meshcat: draw and record into this Meshcat.
        extract_loops: feed the point cloud through a LoopExtractor (default);
            if False, ``loops`` is fed to the SegmentSelector directly (a given
            target loop, e.g. a bar).
        log_period: log LOGGED_OUTPUTS at this period (s), for :meth:`GraspDiagram.traces`;
            None (default): no logs, which evaluate the task map and GLI at each sample.
    """
    config = config or GraspConfig()
    loops = loops if loops is not None else loops_for(points, config)
    params = config.controller
    start = plan_start(target_frame(loops, loop, segment, refined), config.standoff, params)
    X_WS = RigidTransform(RotationMatrix(start.rotation), start.base_position)
    scene = make_hand_scene(start=X_WS, object_mesh=object_mesh, time_step=config.time_step,
                            meshcat=meshcat, p_initial=params.initial_state())
    b, plant, hand = scene.builder, scene.plant, scene.hand
    distance = object_distance(object_mesh)
    potential = potential_field(points, object_mesh, config)
    extractor, loop_port = _add_loop_source(b, loops, extract_loops)
    selector, coords, controller, auto, switch, linking = _add_grasp_chain(
        scene, potential, loop_port, SegmentSelector(loop, segment, refined), config)
    drawer = None
    if meshcat is not None:
        drawer = b.AddSystem(ControlCurveDrawer(meshcat, hand, scene.visualizer))
        drawer.set_name("curve_drawer")
        draw_points(meshcat, "/holegrasp/points", points, 0.003)
    _connect_hand_readers(b, plant, [s for s in (coords, auto, linking, drawer) if s])
    logs = _export_outputs(b, {
        "loops": loop_port, "segment": selector.get_output_port(),
        "gamma": coords.GetOutputPort("gamma"), "linking": linking.get_output_port(),
        "phase": auto.GetOutputPort("phase"), "done": auto.GetOutputPort("done"),
        "contact_results": plant.get_contact_results_output_port()}, log_period)
    diagram = b.Build()
    diagram.set_name("grasp")
    return GraspDiagram(diagram, scene, extractor, selector, coords, controller, auto, switch,
                        linking, drawer, logs, distance, potential, meshcat,
                        np.asarray(points, float), config)


def _export_outputs(builder, outputs: dict, log_period: float | None) -> dict:
    """Export the named ports; log LOGGED_OUTPUTS every ``log_period`` s (None: no logs).
    Returns the log sinks by name."""
    for name, port in outputs.items():
        builder.ExportOutput(port, name)
    if log_period is None:
        return {}
    return {name: LogVectorOutput(outputs[name], builder, log_period)
            for name in LOGGED_OUTPUTS}


def _add_grasp_chain(scene, potential: MeshDistanceField, loop_port, selector: SegmentSelector,
                     config: GraspConfig):
    """SegmentSelector -> TopologyCoordinates -> JacobianTransposeController -> AutoGrasp
    -> TorqueSwitch -> the plant, and the LinkingMonitor, added and wired.

    Returns:
        (selector, coordinates, controller, auto-grasp, torque switch, linking monitor).
    """
    b, plant, hand = scene.builder, scene.plant, scene.hand
    p0 = config.controller.initial_state()
    selector = b.AddSystem(selector)
    coords = b.AddSystem(TopologyCoordinates(hand, potential))
    controller = b.AddSystem(JacobianTransposeController(
        hand, p0=p0, params=config.controller, period=config.control_period))
    object_geoms = plant.GetCollisionGeometriesForBody(scene.object_body)
    auto = b.AddSystem(AutoGrasp(hand, object_geoms,
                                 period=config.auto_grasp.period or plant.time_step(),
                                 params=config.auto_grasp))
    switch = drive_hand(scene, auto.GetOutputPort("motor_command"), p0[7:],
                        config.motor_period)
    linking = b.AddSystem(LinkingMonitor(hand))
    for system, name in ((selector, "segment_selector"),
                         (coords, "topology_coordinates"), (controller, "jt_controller"),
                         (auto, "auto_grasp"), (linking, "linking_monitor")):
        system.set_name(name)
    b.Connect(loop_port, selector.get_input_port())
    b.Connect(selector.get_output_port(), coords.GetInputPort("segment"))
    for name in ("gamma", "jacobian", "hand_state"):
        b.Connect(coords.GetOutputPort(name), controller.GetInputPort(name))
    b.Connect(controller.GetOutputPort("target"), auto.GetInputPort("p_command_in"))
    b.Connect(controller.GetOutputPort("converged"), auto.GetInputPort("converged"))
    b.Connect(plant.get_contact_results_output_port(), auto.GetInputPort("contact_results"))
    b.Connect(switch.GetOutputPort("motor_position"), auto.GetInputPort("motor_position"))
    b.Connect(selector.get_output_port(), linking.GetInputPort("segment"))
    return selector, coords, controller, auto, switch, linking


def _add_loop_source(builder, loops: LoopSet, extract_loops: bool):
    """(LoopExtractor or None, the port the loops come from).

    With ``extract_loops`` the cloud comes in on the diagram's ``point_cloud`` port and a
    LoopExtractor finds the same loops as ``loops`` (it uses their options); otherwise
    ``loops`` itself is the source.
    """
    if extract_loops:
        extractor = builder.AddSystem(LoopExtractor(loops.max_edge, loops.max_segment,
                                                    loops.fill_voids, loops.min_persistence,
                                                    loops.holes, loops.hole_ratio))
        extractor.set_name("loop_extractor")
        builder.ExportInput(extractor.get_input_port(), "point_cloud")
        return extractor, extractor.get_output_port()
    given = builder.AddSystem(ConstantValueSource(AbstractValue.Make(loops)))
    given.set_name("given_loops")
    return None, given.get_output_port()


def _connect_hand_readers(builder, plant, readers) -> None:
    """Every system that poses the hand reads the plant state and this run's start pose
    (one exported ``start_pose`` input for all of them)."""
    for system in readers:
        builder.Connect(plant.get_state_output_port(), system.GetInputPort("plant_state"))
    start_in = builder.ExportInput(readers[0].GetInputPort("start_pose"), "start_pose")
    for system in readers[1:]:
        builder.ConnectInput(start_in, system.GetInputPort("start_pose"))


def run_grasp(
    points: np.ndarray,
    object_mesh: trimesh.Trimesh,
    loop: int = 0,
    segment: int = 0,
    loops: LoopSet | None = None,
    record_html: str | Path | None = None,
    config: GraspConfig | None = None,
    max_time: float | None = None,
    diagram: GraspDiagram | None = None,
    approach: float = 0.0,
    start: StartPose | None = None,
    **kwargs,
) -> GraspResult:
    """Run one hypothesis: start -> controller -> auto-grasp -> score.

    Args:
        points, object_mesh, loop, segment, loops: see :func:`build_grasp_diagram`.
        record_html: write a Meshcat recording here (offline HTML).
        config: the run's settings (GraspConfig() if None); with ``diagram``, the
            diagram's own.
        max_time: simulated-time limit (s); None: ``config.max_time``.
        diagram: a diagram of this object to reuse (see :func:`build_grasp_diagram`);
            None builds one. Reusing one gives the same results.
        approach: angle (rad) about the segment's tangent, 0 the paper's (SegmentPlan's).
        start: a start pose of one's own instead of the planned one (GraspDiagram.prepare).
        kwargs: passed to :func:`build_grasp_diagram`.
    """
    t_wall = time.perf_counter()
    if diagram is None:
        meshcat = Meshcat() if record_html else None
        g = build_grasp_diagram(points, object_mesh, loop, segment, loops, config,
                                meshcat=meshcat, **kwargs)
    else:
        g = diagram
        if record_html and g.meshcat is None:
            raise ValueError("this diagram was built without a Meshcat; it cannot record")
        if config is not None and config != g.config:
            raise ValueError("run_grasp: config differs from the diagram's own; build a "
                             "diagram with this config or pass config=None")
    max_time = g.config.max_time if max_time is None else max_time
    t_built = time.perf_counter()
    root = g.diagram.CreateDefaultContext()
    frame, start = g.prepare(root, loop, segment, approach, start)
    simulator = Simulator(g.diagram, root)
    if record_html:
        g.scene.visualizer.DeleteRecording()
        g.scene.visualizer.StartRecording(set_transforms_while_recording=False)
    simulator.Initialize()
    converged_at, t = _advance(g, simulator, max_time, g.config.settle_time)
    t_sim = time.perf_counter()
    if record_html:
        _write_recording(g, record_html)
    result = _score(g, root, loop, segment, frame, start, converged_at, t,
                    time.perf_counter() - t_wall)
    result.timings = {"build": t_built - t_wall, "simulate": t_sim - t_built,
                      "record": time.perf_counter() - t_sim}
    result.recording, result.traces = (str(record_html) if record_html else None,
                                       _traces_json(g, root))
    return result


def _write_recording(g: GraspDiagram, path) -> None:
    g.drawer.finish()
    g.scene.visualizer.StopRecording()
    g.scene.visualizer.PublishRecording()
    write_html(g.meshcat, path)


def _traces_json(g: GraspDiagram, root) -> dict | None:
    """The run's logs as JSON-ready lists, or None if the diagram logs nothing."""
    if not g.logs:
        return None
    return {name: {"t": t.tolist(), "values": v.tolist()}
            for name, (t, v) in g.traces(root).items()}


def _advance(g: GraspDiagram, simulator: Simulator, max_time: float,
             settle_time: float) -> tuple[float | None, float]:
    """Simulate until the grasp is done and settled (or the time limit).

    Returns:
        (simulated time at which the controller converged or None, the final time).
    """
    root = simulator.get_context()
    auto_ctx = g.auto_grasp.GetMyContextFromRoot(root)
    ctrl_ctx = g.controller.GetMyContextFromRoot(root)
    done_at = converged_at = None
    t = 0.0
    next_log = 2.0
    while t < max_time:
        t = min(t + 0.1, max_time)
        simulator.AdvanceTo(t)
        if converged_at is None and g.controller.GetOutputPort("converged").Eval(ctrl_ctx)[0]:
            converged_at = t
        if done_at is None and g.auto_grasp.GetOutputPort("done").Eval(auto_ctx)[0] > 0.5:
            done_at = t
        if done_at is not None and t >= done_at + settle_time:
            break
        if t >= next_log:
            log.info("t=%.1f s, iterations %d", t, g.controller.iterations(ctrl_ctx))
            next_log += 2.0
    return converged_at, t


def _score(g: GraspDiagram, root, loop, segment, frame: SegmentFrame, start: StartPose,
           converged_at, sim_time, wall) -> GraspResult:
    plant, hand = g.scene.plant, g.scene.hand
    pc = plant.GetMyContextFromRoot(root)
    p = hand.get_state(pc)
    gamma = g.coordinates.GetOutputPort("gamma").Eval(g.coordinates.GetMyContextFromRoot(root))
    linking = g.linking.get_output_port().Eval(g.linking.GetMyContextFromRoot(root))
    results = plant.get_contact_results_output_port().Eval(pc)
    _, fingers = g.auto_grasp.touching(results)
    patches = results.num_hydroelastic_contacts()
    centroids = g.auto_grasp.object_contact_points(results)
    kin = hand.kinematics(pc)
    dist, _ = g.distance.evaluate(kin.samples)
    penetration = float(max(0.0, -(dist - kin.sample_radius).min()))
    phase = Phase(int(g.auto_grasp.GetOutputPort("phase").Eval(
        g.auto_grasp.GetMyContextFromRoot(root))[0])).name
    return GraspResult(
        loop=loop, segment=segment, approach_deg=float(np.rad2deg(frame.approach)),
        start_pose=start.matrix().tolist(),
        final_state={n: float(v) for n, v in zip(STATE_NAMES, p)},
        final_distal=[float(v) for v in hand.distal_angles(plant.GetPositions(pc))],
        windings=[float(gamma[0]), float(gamma[1])], gamma=[float(v) for v in gamma],
        linking=[float(v) for v in linking], max_linking=float(np.max(np.abs(linking))),
        fingers_in_contact=[bool(f) for f in fingers], contact_patches=patches,
        penetration_estimate_mm=1000 * penetration,
        palm_to_target_m=float(np.linalg.norm(kin.palm - frame.midpoint)),
        controller_iterations=g.controller.iterations(g.controller.GetMyContextFromRoot(root)),
        converged_time=converged_at, sim_time=float(sim_time), wall_time=float(wall),
        phase=phase, contact_points=centroids.tolist())
