"""One grasp hypothesis, run: start -> controller -> auto-grasp -> the record.

:func:`run_grasp` simulates a :class:`~drake_holegrasp.diagrams.grasp_diagram.GraspDiagram`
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
from ..hand.spec import DEFAULT_HAND
from ..systems import Phase
from ..topology import LoopSet
from ..viz.meshcat_draw import write_html
from .grasp_diagram import GraspDiagram, build_grasp_diagram

log = logging.getLogger(__name__)

#: How many states of the hand's simulated path a result keeps (evenly in time, the first and
#: the last among them).
PATH_SAMPLES = 20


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
    hand: str = DEFAULT_HAND  # which hand (hand.spec.HANDS)
    #: the hand's simulated path, start to end: {"t": (k,), "p": (k, 10), "distal": (k, 3)}
    #: at PATH_SAMPLES times (what an exported grasp's approach replays)
    path: dict | None = None

    def to_json(self) -> dict:
        return asdict(self)


def grasp_object(
    points: np.ndarray,
    object_mesh: trimesh.Trimesh,
    loop: int = 0,
    segment: int = 0,
    *,
    loops: LoopSet | None = None,
    config: GraspConfig | None = None,
    record_html: str | Path | None = None,
    max_time: float | None = None,
    approach: float = 0.0,
    start: StartPose | None = None,
    rolled: bool = False,
    meshcat: Meshcat | None = None,
    **diagram_options,
) -> GraspResult:
    """Build the grasp diagram of an object and run one hypothesis on it (for many
    hypotheses of one object, build the diagram once with
    :func:`~.grasp_diagram.build_grasp_diagram` and call :func:`run_grasp`: the results are
    the same).

    Args:
        points: (N, 3) the object's cloud; object_mesh: its contact mesh (same frame).
        loop, segment: the target.
        loops: the cloud's loops, if computed already (see
            :func:`~.grasp_diagram.build_grasp_diagram`).
        config: the run's settings (GraspConfig() if None).
        record_html, max_time, approach, start, rolled: as :func:`run_grasp`'s.
        meshcat: a Meshcat of one's own to show the run in (a live viewer; the run is also
            recorded there, so its animation replays in the browser); None: one is made
            only for ``record_html``.
        diagram_options: passed to :func:`~.grasp_diagram.build_grasp_diagram` (``refined``,
            ``extract_loops``, ``log_period``).

    Example:
        >>> from drake_holegrasp.objects import make_object, sample_surface
        >>> mesh = make_object("torus")
        >>> points = sample_surface(mesh, 2100, noise=0.003, seed=0)
        >>> result = grasp_object(points, mesh, loop=0, segment=0)
        >>> result.phase, result.max_linking > 0.5
        ('DONE', True)
    """
    if points is None or object_mesh is None:
        raise ValueError("grasp_object needs the object's points and its mesh")
    t0 = time.perf_counter()
    if meshcat is None and record_html:
        meshcat = Meshcat()
    diagram = build_grasp_diagram(points, object_mesh, loop, segment, loops=loops,
                                  config=config, meshcat=meshcat, **diagram_options)
    built = time.perf_counter() - t0
    result = run_grasp(diagram, loop, segment, record_html=record_html, max_time=max_time,
                       approach=approach, start=start, rolled=rolled,
                       record_live=meshcat is not None)
    result.timings["build"] += built
    result.wall_time += built
    return result


def run_grasp(
    diagram: GraspDiagram,
    loop: int = 0,
    segment: int = 0,
    *,
    record_html: str | Path | None = None,
    max_time: float | None = None,
    approach: float = 0.0,
    start: StartPose | None = None,
    rolled: bool = False,
    record_live: bool = False,
) -> GraspResult:
    """Run one hypothesis on a built diagram: start -> controller -> auto-grasp -> score.

    Args:
        diagram: the object's grasp diagram (:func:`~.grasp_diagram.build_grasp_diagram`),
            reused for every hypothesis of the object; reusing one gives the same results as a
            fresh one.
        loop, segment: the target.
        record_html: write a Meshcat recording here (offline HTML); the diagram must have
            been built with a Meshcat.
        max_time: simulated-time limit (s); None: the diagram's ``config.simulation.max_time``.
        approach: angle (rad) about the segment's tangent, 0 the paper's (SegmentPlan's).
        start: a start pose of one's own instead of the planned one (GraspDiagram.prepare).
        rolled: the planned start pose turned half a turn about its approach (the grasp
            search's roll, GraspDiagram.prepare).
        record_live: record the run in the diagram's Meshcat and publish it there (a live
            viewer replays it), with or without ``record_html``.
    """
    if not isinstance(diagram, GraspDiagram):
        raise TypeError(f"run_grasp takes a GraspDiagram (build_grasp_diagram), got "
                        f"{type(diagram).__name__}; grasp_object builds one and runs it")
    if (record_html or record_live) and diagram.meshcat is None:
        raise ValueError("this diagram was built without a Meshcat; it cannot record")
    t_wall = time.perf_counter()
    g = diagram
    max_time = g.config.simulation.max_time if max_time is None else max_time
    t_built = time.perf_counter()
    root = g.diagram.CreateDefaultContext()
    frame, start = g.prepare(root, loop, segment, approach=approach, start=start,
                             rolled=rolled)
    simulator = Simulator(g.diagram, root)
    if record_html or record_live:
        g.scene.visualizer.DeleteRecording()
        g.scene.visualizer.StartRecording(set_transforms_while_recording=False)
    simulator.Initialize()
    converged_at, t, path = _advance(g, simulator, max_time, g.config.simulation.settle_time)
    t_sim = time.perf_counter()
    if record_html or record_live:
        _write_recording(g, record_html)
    result = _score(g, root, loop, segment, frame, start, converged_at, t,
                    time.perf_counter() - t_wall)
    result.timings = {"build": t_built - t_wall, "simulate": t_sim - t_built,
                      "record": time.perf_counter() - t_sim}
    result.recording, result.traces = (str(record_html) if record_html else None,
                                       _traces_json(g, root))
    result.path = path
    return result


def _write_recording(g: GraspDiagram, path) -> None:
    """Publish the run's recording in the diagram's Meshcat, and save it as HTML at ``path``
    (None: published only, for a live viewer)."""
    g.drawer.finish()
    g.scene.visualizer.StopRecording()
    g.scene.visualizer.PublishRecording()
    if path:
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
        (simulated time at which the controller converged or None, the final time, the
        hand's path: GraspResult.path).
    """
    root = simulator.get_context()
    auto, controller = g.grasp.auto_grasp, g.grasp.controller
    auto_ctx = auto.GetMyContextFromRoot(root)
    ctrl_ctx = controller.GetMyContextFromRoot(root)
    plant, hand = g.scene.plant, g.scene.hand
    pc = plant.GetMyContextFromRoot(root)
    states = []

    def sample(time_now: float) -> None:
        states.append((time_now, hand.get_state(pc),
                       hand.distal_angles(plant.GetPositions(pc))))

    done_at = converged_at = None
    t = 0.0
    next_log = 2.0
    sample(t)
    while t < max_time:
        t = min(t + 0.1, max_time)
        simulator.AdvanceTo(t)
        sample(t)
        if converged_at is None and controller.GetOutputPort("converged").Eval(ctrl_ctx)[0]:
            converged_at = t
        if done_at is None and auto.GetOutputPort("done").Eval(auto_ctx)[0] > 0.5:
            done_at = t
        if done_at is not None and t >= done_at + settle_time:
            break
        if t >= next_log:
            log.info("t=%.1f s, iterations %d", t, controller.iterations(ctrl_ctx))
            next_log += 2.0
    return converged_at, t, path_samples(states)


def path_samples(states: list) -> dict:
    """GraspResult.path from the (t, p (10,), distal (3,)) states of a run, thinned to
    PATH_SAMPLES evenly spaced in time (the first and the last kept)."""
    times = np.array([s[0] for s in states])
    # linspace ends on times[-1] exactly, so every index is in range
    keep = np.unique(np.searchsorted(times, np.linspace(times[0], times[-1], PATH_SAMPLES)))
    return {"t": [round(float(times[i]), 4) for i in keep],
            "p": [[round(float(v), 9) for v in states[i][1]] for i in keep],
            "distal": [[round(float(v), 9) for v in states[i][2]] for i in keep]}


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
        contact_points=centroids.tolist(), hand=hand.spec.name)
