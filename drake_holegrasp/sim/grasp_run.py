"""One grasp hypothesis, run: start -> controller -> auto-grasp -> the record.

:func:`run_grasp` simulates a :class:`~drake_holegrasp.sim.grasp_diagram.GraspDiagram`
(built for the call, or given to reuse) from a fresh context and scores where the hand
ended as a :class:`GraspResult`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import trimesh
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from ..config import GraspConfig
from ..grasping.frames import SegmentFrame
from ..grasping.start_pose import StartPose
from ..hand.layout import STATE_NAMES
from ..systems import Phase
from ..topology import LoopSet
from .grasp_diagram import GraspDiagram, build_grasp_diagram
from .meshcat_draw import write_html

log = logging.getLogger(__name__)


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


def run_grasp(
    points: np.ndarray | None = None,
    object_mesh: trimesh.Trimesh | None = None,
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
        points, object_mesh, loops: the object (see :func:`build_grasp_diagram`); not with
            ``diagram``, which holds its own.
        loop, segment: the target.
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
    g = _diagram_for(points, object_mesh, loop, segment, loops, record_html, config, diagram,
                     kwargs)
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


def _diagram_for(points, object_mesh, loop, segment, loops, record_html, config,
                 diagram: GraspDiagram | None, kwargs) -> GraspDiagram:
    """The diagram a run uses: ``diagram`` (checked against the other arguments) or a new
    one of ``points`` and ``object_mesh``."""
    if diagram is None:
        if points is None or object_mesh is None:
            raise ValueError("run_grasp needs points and object_mesh, or a diagram to reuse")
        meshcat = Meshcat() if record_html else None
        return build_grasp_diagram(points, object_mesh, loop, segment, loops, config,
                                   meshcat=meshcat, **kwargs)
    given = [name for name, v in (("points", points), ("object_mesh", object_mesh),
                                  ("loops", loops)) if v is not None] + sorted(kwargs)
    if given:
        raise ValueError(f"run_grasp: {', '.join(given)} cannot be given with a diagram, "
                         "which holds its own; build another diagram for other ones")
    if record_html and diagram.meshcat is None:
        raise ValueError("this diagram was built without a Meshcat; it cannot record")
    if config is not None and config != diagram.config:
        raise ValueError("run_grasp: config differs from the diagram's own; build a "
                         "diagram with this config or pass config=None")
    return diagram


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
    auto, controller = g.grasp.auto_grasp, g.grasp.controller
    auto_ctx = auto.GetMyContextFromRoot(root)
    ctrl_ctx = controller.GetMyContextFromRoot(root)
    done_at = converged_at = None
    t = 0.0
    next_log = 2.0
    while t < max_time:
        t = min(t + 0.1, max_time)
        simulator.AdvanceTo(t)
        if converged_at is None and controller.GetOutputPort("converged").Eval(ctrl_ctx)[0]:
            converged_at = t
        if done_at is None and auto.GetOutputPort("done").Eval(auto_ctx)[0] > 0.5:
            done_at = t
        if done_at is not None and t >= done_at + settle_time:
            break
        if t >= next_log:
            log.info("t=%.1f s, iterations %d", t, controller.iterations(ctrl_ctx))
            next_log += 2.0
    return converged_at, t


def _score(g: GraspDiagram, root, loop, segment, frame: SegmentFrame, start: StartPose,
           converged_at, sim_time, wall) -> GraspResult:
    plant, hand, grasp = g.scene.plant, g.scene.hand, g.grasp
    pc = plant.GetMyContextFromRoot(root)
    p = hand.get_state(pc)

    def output(system, name):
        return system.GetOutputPort(name).Eval(system.GetMyContextFromRoot(root))

    gamma, linking = output(grasp.coordinates, "gamma"), output(grasp.linking, "linking")
    results = plant.get_contact_results_output_port().Eval(pc)
    _, fingers = grasp.auto_grasp.touching(results)
    centroids = grasp.auto_grasp.object_contact_points(results)
    kin = hand.kinematics(pc)
    dist, _ = g.distance.evaluate(kin.samples)
    penetration = float(max(0.0, -(dist - kin.sample_radius).min()))
    return GraspResult(
        loop=loop, segment=segment, approach_deg=float(np.rad2deg(frame.approach)),
        start_pose=start.matrix().tolist(),
        final_state={n: float(v) for n, v in zip(STATE_NAMES, p)},
        final_distal=[float(v) for v in hand.distal_angles(plant.GetPositions(pc))],
        windings=[float(gamma[0]), float(gamma[1])], gamma=[float(v) for v in gamma],
        linking=[float(v) for v in linking], max_linking=float(np.max(np.abs(linking))),
        fingers_in_contact=[bool(f) for f in fingers],
        contact_patches=results.num_hydroelastic_contacts(),
        penetration_estimate_mm=1000 * penetration,
        palm_to_target_m=float(np.linalg.norm(kin.palm - frame.midpoint)),
        controller_iterations=grasp.controller.iterations(
            grasp.controller.GetMyContextFromRoot(root)),
        converged_time=converged_at, sim_time=float(sim_time), wall_time=float(wall),
        phase=Phase(int(output(grasp.auto_grasp, "phase")[0])).name,
        contact_points=centroids.tolist())
