"""The grasp chain as a Drake diagram: one wiring function and the diagram of an object.

    point cloud -> LoopExtractor -> SegmentSelector -> TopologyCoordinates
        -> JacobianTransposeController -> AutoGrasp -> TorqueSwitch
        -> MultibodyPlant (Barrett, object) -> LinkingMonitor

:func:`add_topological_grasp` adds that chain to a builder of one's own (with one's own
plant, hand and object), as the manipulation course's station helpers do;
:func:`build_grasp_diagram` builds the whole diagram of one object with it, reusable for
every hypothesis on the object (each run sets its target segment and the hand's start
pose in a fresh context: :meth:`GraspDiagram.prepare`). Running one hypothesis is
``diagrams.grasp_run.run_grasp``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import ConstantValueSource, LogVectorOutput

from ..config import GraspConfig, check_table
from ..grasping.distance import MeshDistanceField, object_distance, potential_field
from ..grasping.frames import SegmentFrame, loop_segment_frame
from ..grasping.sampled_grasps import sampled_start_pose
from ..grasping.start_pose import StartPose
from ..hand.planning import palm_height, plan_start
from ..hand.plant import Hand
from ..systems import (
    AutoGrasp,
    JacobianTransposeController,
    LinkingMonitor,
    LoopExtractor,
    SegmentSelector,
    TopologyCoordinates,
    TorqueSwitch,
    to_point_cloud,
)
from ..topology import LoopSet, LoopSettings, compute_loop_set
from ..viz.curve_drawing import ControlCurveDrawer, draw_target
from ..viz.meshcat_draw import draw_points, look_at
from .scene import make_hand_scene

#: The outputs of :func:`add_topological_grasp`, by name.
GRASP_OUTPUTS = ("loops", "segment", "gamma", "linking", "phase", "done")
#: The outputs logged when a diagram is built with a ``log_period``.
LOGGED_OUTPUTS = ("gamma", "linking", "phase")


@dataclass
class TopologicalGrasp:
    """The systems :func:`add_topological_grasp` added to a builder, and its ports.

    Attributes:
        extractor: the LoopExtractor (None when the loops were given).
        selector, coordinates, controller, auto_grasp, torque_switch, linking: the chain.
        point_cloud: the LoopExtractor's ``point_cloud`` input (None when the loops were
            given), to connect or export.
        outputs: {name: OutputPort} for GRASP_OUTPUTS.
    """

    extractor: LoopExtractor | None
    selector: SegmentSelector
    coordinates: TopologyCoordinates
    controller: JacobianTransposeController
    auto_grasp: AutoGrasp
    torque_switch: TorqueSwitch
    linking: LinkingMonitor
    point_cloud: InputPort | None
    outputs: dict[str, OutputPort]

    @property
    def hand_state_readers(self) -> tuple:
        """The systems that pose the hand: each has ``plant_state`` (connected) and
        ``start_pose`` (optional; unconnected, the pose the hand was added with)."""
        return (self.coordinates, self.auto_grasp, self.linking)

    def export_start_pose(self, builder: DiagramBuilder, more_readers=(),
                          name: str = "start_pose") -> None:
        """Export one ``start_pose`` input feeding every hand reader (and ``more_readers``),
        for a diagram that serves many start poses (set it with the plant's start frame,
        as :meth:`GraspDiagram.set_start_pose` does)."""
        readers = (*self.hand_state_readers, *more_readers)
        start_in = builder.ExportInput(readers[0].GetInputPort("start_pose"), name)
        for system in readers[1:]:
            builder.ConnectInput(start_in, system.GetInputPort("start_pose"))


def add_topological_grasp(builder: DiagramBuilder, plant, hand: Hand, object_body,
                          *, potential: MeshDistanceField, config: GraspConfig | None = None,
                          loops: LoopSet | None = None, target: tuple[int, int] = (0, 0),
                          refined: bool = False,
                          loop_settings: LoopSettings | None = None) -> TopologicalGrasp:
    """Add the paper's grasp chain for ``hand`` and ``object_body`` to a builder, wired.

    The plant must be finalised, with the hand added by ``hand.add_barrett_hand``. The
    chain drives the hand's desired-state input; its systems run at the periods
    ``config.periods(plant.time_step())`` resolves.

    Args:
        builder: the DiagramBuilder holding ``plant``.
        plant: a finalised MultibodyPlant (discrete, SAP, hydroelastic contact).
        hand: the Barrett hand in it.
        object_body: the object's body (its geometry ends the approach, as the table does).
        potential: the distance field the collision potential reads (e.g.
            ``grasping.object_distance(mesh)``).
        config: the run's settings (GraspConfig() if None).
        loops: the loops to grasp, fed to the SegmentSelector directly (e.g. a given bar);
            None: a LoopExtractor with ``config.loops`` finds them from the cloud
            on :attr:`TopologicalGrasp.point_cloud`.
        target: the (loop, segment) the SegmentSelector selects by default.
        refined: target segments of the refined loop instead of the exact one.
        loop_settings: the LoopExtractor's settings (None: ``config.loops``), e.g. the
            ``LoopSet.settings`` of loops computed before, so it finds the same ones.
    Returns:
        The systems and their ports.
    """
    config = config or GraspConfig()
    periods = config.periods(plant.time_step())
    p0 = config.controller.initial_state()
    extractor, loop_port = _add_loop_source(builder, loops,
                                            loop_settings or config.loops)

    def add(system, name):
        builder.AddSystem(system).set_name(name)
        return system

    selector = add(SegmentSelector(*target, refined), "segment_selector")
    coords = add(TopologyCoordinates(hand, potential), "topology_coordinates")
    controller = add(JacobianTransposeController(hand, p0=p0, params=config.controller,
                                                 period=periods["controller"]), "jt_controller")
    table = plant.GetCollisionGeometriesForBody(plant.world_body())  # the world's own
    auto = add(AutoGrasp(hand, plant.GetCollisionGeometriesForBody(object_body),
                         period=periods["auto_grasp"], params=config.auto_grasp,
                         obstacle_geometries=table), "auto_grasp")
    switch = add(TorqueSwitch(hand, period=periods["motors"], motor_initial=p0[7:]),
                 "torque_switch")
    linking = add(LinkingMonitor(hand), "linking_monitor")
    grasp = TopologicalGrasp(extractor, selector, coords, controller, auto, switch, linking,
                             extractor.GetInputPort("point_cloud") if extractor else None, {
                                 "loops": loop_port,
                                 "segment": selector.GetOutputPort("segment"),
                                 "gamma": coords.GetOutputPort("gamma"),
                                 "linking": linking.GetOutputPort("linking"),
                                 "phase": auto.GetOutputPort("phase"),
                                 "done": auto.GetOutputPort("done")})
    _connect_chain(builder, plant, hand, grasp)
    return grasp


def _connect_chain(builder, plant, hand: Hand, grasp: TopologicalGrasp) -> None:
    """Wire the chain's systems to each other and to the plant, by port name."""
    connect, state = builder.Connect, plant.get_state_output_port()
    coords, controller, auto = grasp.coordinates, grasp.controller, grasp.auto_grasp
    switch, linking = grasp.torque_switch, grasp.linking
    connect(grasp.outputs["loops"], grasp.selector.GetInputPort("loops"))
    for system in (coords, linking):
        connect(grasp.outputs["segment"], system.GetInputPort("segment"))
    for system in (coords, auto, linking, switch):
        connect(state, system.GetInputPort("plant_state"))
    for name in ("gamma", "jacobian", "hand_state"):
        connect(coords.GetOutputPort(name), controller.GetInputPort(name))
    for name in ("p_command", "converged"):
        connect(controller.GetOutputPort(name), auto.GetInputPort(name))
    connect(plant.get_contact_results_output_port(), auto.GetInputPort("contact_results"))
    connect(switch.GetOutputPort("motor_position"), auto.GetInputPort("motor_position"))
    connect(auto.GetOutputPort("motor_command"), switch.GetInputPort("motor_command"))
    connect(switch.GetOutputPort("desired_state"),
            plant.get_desired_state_input_port(hand.instance))


def _add_loop_source(builder, loops: LoopSet | None, settings: LoopSettings):
    """(LoopExtractor or None, the port the loops come from)."""
    if loops is None:
        extractor = builder.AddSystem(LoopExtractor(settings))
        extractor.set_name("loop_extractor")
        return extractor, extractor.GetOutputPort("loops")
    given = builder.AddSystem(ConstantValueSource(AbstractValue.Make(loops)))
    given.set_name("given_loops")
    return None, given.get_output_port()


@dataclass
class GraspDiagram:
    """The grasp diagram of one object, reusable for every hypothesis on it.

    .. pydrake_system::

        name: grasp
        input_ports:
        - point_cloud
        - start_pose
        output_ports:
        - loops
        - segment
        - gamma
        - linking
        - phase
        - done
        - contact_results

    ``point_cloud`` (AbstractValue[PointCloud]) is there unless the diagram was built with
    ``extract_loops=False``; ``start_pose`` (AbstractValue[RigidTransform]) is X_WS of the
    run. Both, and the target segment (the SegmentSelector's parameter), are set per run
    by :meth:`prepare`. ``logs`` holds the VectorLogSinks of LOGGED_OUTPUTS by name when
    the diagram was built with a ``log_period`` (else it is empty); read them with
    :meth:`traces`.

    Attributes:
        diagram: the built Diagram. scene: the plant's handles (``diagrams.scene.HandScene``).
        grasp: the chain's systems (:class:`TopologicalGrasp`).
        drawer: the control-curve drawer (None without a Meshcat).
        distance: the object's distance field (for the penetration estimate).
        potential: the field the collision potential reads.
        points: (N, 3) the cloud. config: the settings it was built with.
        cloud: the cloud as the ``point_cloud`` port's value, made once (each run's context
            gets a copy); None without a LoopExtractor.
    """

    diagram: object
    scene: object
    grasp: TopologicalGrasp
    drawer: ControlCurveDrawer | None
    logs: dict
    distance: MeshDistanceField | None
    potential: MeshDistanceField | None
    meshcat: Meshcat | None
    points: np.ndarray | None
    config: GraspConfig
    cloud: AbstractValue | None = None

    def release(self) -> None:
        """Drop this diagram's per-object data (distance fields, cloud, loops).

        pydrake keeps a diagram's Python systems alive through references that Python's
        garbage collector cannot see, so a diagram dropped by a worker that moves on to
        the next object is never freed, and with it the tens of MB of that object's distance
        field. Releasing the data first keeps a long batch's workers flat
        (``benchmarks/worker_memory.py`` measures it). The diagram cannot run afterwards.
        """
        self.grasp.coordinates.release()
        self.distance = self.potential = self.points = self.cloud = None

    def set_start_pose(self, root_context, X_WS: RigidTransform) -> None:
        """Put the hand's start frame at X_WS in this context: the plant's start-frame
        parameter and the ``start_pose`` input the hand readers pose the hand with."""
        self.diagram.GetInputPort("start_pose").FixValue(root_context, AbstractValue.Make(X_WS))
        self.scene.hand.set_start(self.scene.plant.GetMyMutableContextFromRoot(root_context),
                                  X_WS)

    def prepare(self, root_context, loop: int, segment: int, *, approach: float = 0.0,
                start: StartPose | None = None,
                rolled: bool = False) -> tuple[SegmentFrame, StartPose]:
        """Set hypothesis (loop, segment) in a root context of this diagram, approached at
        ``approach`` (rad about the segment's tangent; 0: the paper's approach).

        Args:
            start: a start pose of the caller's own (e.g. a sampled grasp planner's)
                instead of the planned one; the segment still names the loop that the
                linking is measured against.
            rolled: the paper's start pose turned half a turn about its approach (the
                grasp search's roll; grasping.start_pose.start_pose).
        Returns:
            The target's frame and the start pose.
        """
        if self.cloud is not None:
            self.diagram.GetInputPort("point_cloud").FixValue(root_context, self.cloud)
        selector = self.grasp.selector
        selector.set_target(selector.GetMyMutableContextFromRoot(root_context),
                            loop, segment, approach)
        frame = selector.GetOutputPort("segment").Eval(selector.GetMyContextFromRoot(root_context))
        start = start if start is not None else self._start_pose(frame, loop, segment, rolled)
        self.set_start_pose(root_context, RigidTransform(start.matrix()))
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

    def _start_pose(self, frame: SegmentFrame, loop: int, segment: int,
                    rolled: bool = False) -> StartPose:
        """The paper's start pose (``rolled``: half a turn about its approach), or the
        sampled power-grasp baseline's (seeded per hypothesis) toward the surface point
        nearest the segment's midpoint."""
        config, planning = self.config, self.config.planning
        if planning.start_mode == "paper":
            return plan_start(frame, planning.standoff, config.controller, rolled=rolled,
                              hand=config.scene.hand)
        d, grad = self.potential.evaluate(frame.midpoint[None])
        if np.linalg.norm(grad[0]) > 0:
            surface, outward = frame.midpoint - d[0] * grad[0], grad[0]
        else:  # the midpoint is off the surface's band: approach it as the paper does
            surface, outward = frame.midpoint, -frame.v1
        rng = np.random.default_rng([planning.start_seed, loop, segment])
        return sampled_start_pose(surface, outward, palm_height(config.scene.hand),
                                  planning.standoff,
                                  rng=rng)


def build_grasp_diagram(
    points: np.ndarray,
    object_mesh: trimesh.Trimesh,
    loop: int = 0,
    segment: int = 0,
    *,
    loops: LoopSet | None = None,
    config: GraspConfig | None = None,
    refined: bool = False,
    meshcat: Meshcat | None = None,
    extract_loops: bool = True,
    log_period: float | None = None,
) -> GraspDiagram:
    """Build the grasp diagram of an object: built once, run for any (loop, segment).

    Args:
        points: (N, 3) the object's point cloud (world frame).
        object_mesh: the object's watertight mesh (world frame), welded.
        loop, segment: the target the hand's default start pose is planned for (until
            :meth:`GraspDiagram.prepare` sets another).
        loops: precomputed loops of ``points`` (computed with ``config``'s settings
            if None).
        config: the run's settings; GraspConfig() if None.
        refined: target segments of the refined loop instead of the exact one.
        meshcat: draw and record into this Meshcat.
        extract_loops: feed the point cloud through a LoopExtractor (default, with the
            options ``loops`` was computed with); if False, ``loops`` is fed to the
            SegmentSelector directly (a given target loop, e.g. a bar).
        log_period: log LOGGED_OUTPUTS at this period (s), for :meth:`GraspDiagram.traces`;
            None (default): no logs, which evaluate the task map and GLI at each sample.
    """
    config = config or GraspConfig()
    loops = loops if loops is not None else compute_loop_set(points, config.loops)
    start = plan_start(loop_segment_frame(loops, loop, segment, refined=refined),
                       config.planning.standoff, config.controller, hand=config.scene.hand)
    check_table(config.scene.table, object_mesh.vertices)
    scene = make_hand_scene(start=RigidTransform(start.matrix()), object_mesh=object_mesh,
                            plant=config.plant, meshcat=meshcat,
                            floor_height=config.scene.table,
                            p_initial=config.controller.initial_state(),
                            hand=config.scene.hand)
    b, plant = scene.builder, scene.plant
    potential = potential_field(points, object_mesh, config.simulation.potential_surface,
                                config.loops.max_edge)
    # the extractor finds the loops with the options they were computed with
    grasp = add_topological_grasp(b, plant, scene.hand, scene.object_body, potential=potential,
                                  config=config, loops=None if extract_loops else loops,
                                  target=(loop, segment), refined=refined,
                                  loop_settings=loops.settings)
    drawer = None if meshcat is None else _add_drawer(scene, points)
    if grasp.point_cloud is not None:
        b.ExportInput(grasp.point_cloud, "point_cloud")
    grasp.export_start_pose(b, [drawer] if drawer else [])
    outputs = {**grasp.outputs, "contact_results": plant.get_contact_results_output_port()}
    logs = _export_outputs(b, outputs, log_period)
    diagram = b.Build()
    diagram.set_name("grasp")
    return GraspDiagram(diagram, scene, grasp, drawer, logs, object_distance(object_mesh),
                        potential, meshcat, np.asarray(points, float), config,
                        AbstractValue.Make(to_point_cloud(points)) if grasp.extractor else None)


def _add_drawer(scene, points: np.ndarray) -> ControlCurveDrawer:
    """Draw the cloud, and the control curves as they move, into the scene's Meshcat."""
    b, plant = scene.builder, scene.plant
    drawer = b.AddSystem(ControlCurveDrawer(scene.meshcat, scene.hand, scene.visualizer))
    drawer.set_name("curve_drawer")
    b.Connect(plant.get_state_output_port(), drawer.GetInputPort("plant_state"))
    draw_points(scene.meshcat, "/holegrasp/points", points, point_size=0.003)
    return drawer


def _export_outputs(builder, outputs: dict, log_period: float | None) -> dict:
    """Export the named ports; log LOGGED_OUTPUTS every ``log_period`` s (None: no logs).
    Returns the log sinks by name."""
    for name, port in outputs.items():
        builder.ExportOutput(port, name)
    if log_period is None:
        return {}
    return {name: LogVectorOutput(outputs[name], builder, log_period)
            for name in LOGGED_OUTPUTS}
