"""A fair GraspIt!-style baseline: a grasp planner that searches, with no topology (the
search of Procedure 1's force-closure grip, ``procedure1.grip``, run as a baseline).

Per object, sampled attempts until the simulated time the topological pipeline spent on
that object is used up (the same budget): each attempt draws a surface point of the
object's mesh (area-uniform), an approach direction over the hemisphere outside it, a
roll about the approach and one of the Barrett pre-shapes (spread 0, 45 or 90 deg, fingers
open), starts the open hand ``STANDOFF`` from the surface (poses whose open hand would
start inside the object are redrawn, as GraspIt! rejects colliding poses), approaches
until contact and closes with the same auto-grasp as ours. Each final grasp is scored
by the Ferrari-Canny epsilon quality of its contacts at friction 0.6
(grasping.grasp_quality), GraspIt!'s default measure; the best-scored grasp is the
baseline's answer, and it alone is cage-tested by the same test as ours. The object's
loops are used only by that judge (the loop the final hand links most), never by the
planner.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
import trimesh
from tqdm import tqdm

from ..config import GraspConfig
from ..grasping.grasp_quality import DEFAULT_FRICTION, object_centre_and_radius
from ..objects.cache import write_atomically
from ..procedure1.grip import (
    PRESHAPE_SPREADS,
    STANDOFF,
    attempt_grasp,
    grip_config,
    grip_rank,
    loop_linking,
)

log = logging.getLogger(__name__)


def linking_with_loops(g, result, loops: list[np.ndarray], scratch) -> list[float]:
    """Max abs(GLI) of the final hand's control curves with each loop (the judge's)."""
    g.scene.hand.set_final_grasp(scratch, result)
    return [float(v) for v in np.abs(loop_linking(g.scene.hand.control_curves(scratch),
                                                  loops)).max(axis=1)]


def plan_graspit(points: np.ndarray, mesh: trimesh.Trimesh, loops, budget: float,
                 *, config: GraspConfig | None = None, seed: int = 0, mu: float = DEFAULT_FRICTION,
                 label: str = "graspit") -> dict:
    """Sampled attempts on one object until ``budget`` simulated seconds are spent.

    Args:
        points: (N, 3) the cloud (the diagram's; the planner samples the mesh).
        mesh: the object's mesh; loops: its LoopSet (for the judge only).
        budget: simulated seconds to spend.
        config: the grasp settings the straight finishes are made from.
    Returns:
        JSON-ready: ``attempts`` (start, final state, epsilon, contacts, sim time,
        linking with each loop), ``best`` (index), ``simulated_time``, ``wall_time``.
    """
    from ..diagrams.grasp_diagram import build_grasp_diagram

    t0 = time.perf_counter()
    config = config or GraspConfig()
    object_frame = object_centre_and_radius(mesh)
    loop_points = [lp.points for lp in loops.loops]
    diagrams = [build_grasp_diagram(points, mesh, loops=loops,
                                    config=grip_config(config, s), extract_loops=False)
                for s in PRESHAPE_SPREADS]
    scratches = [g.scene.plant.CreateDefaultContext() for g in diagrams]
    attempts, spent = [], 0.0
    bar = tqdm(total=round(budget, 1), desc=label, unit="sim s", leave=False)
    while spent < budget:
        k = len(attempts)
        rng = np.random.default_rng([seed, k])
        which = k % len(PRESHAPE_SPREADS)
        g, scratch = diagrams[which], scratches[which]
        result, eps = attempt_grasp(g, mesh, rng, scratch, object_frame=object_frame, mu=mu)
        if result is None:
            attempts.append({"attempt": k, "spread": PRESHAPE_SPREADS[which], "start": None,
                             "sim_time": 0.0, "epsilon": 0.0})
            continue
        links = linking_with_loops(g, result, loop_points, scratch)
        attempts.append({"attempt": k, "spread": PRESHAPE_SPREADS[which],
                         "epsilon": eps, "linking": links, "result": result.to_json(),
                         "sim_time": result.sim_time})
        spent += result.sim_time
        bar.update(round(result.sim_time, 1))
    bar.close()
    for g in diagrams:
        g.release()
    scored = [a for a in attempts if "result" in a]
    # Ties (most often no force closure at all, epsilon 0) go to more contact patches.
    best = max(range(len(scored)), key=lambda i: grip_rank(
        scored[i]["epsilon"], scored[i]["result"]["contact_points"])) if scored else None
    return {"attempts": attempts, "best": None if best is None else scored[best]["attempt"],
            "budget": budget, "simulated_time": spent, "friction": mu,
            "preshape_spreads": list(PRESHAPE_SPREADS), "standoff": STANDOFF,
            "wall_time": time.perf_counter() - t0}


def judge_best(plan: dict, mesh: trimesh.Trimesh, loops) -> dict | None:
    """The reference cage test (ours, evaluation.tester.GraspTester.cage_test) of the plan's
    best-scored grasp, against the loop its final hand links most; None if the planner has no
    grasp."""
    from ..diagrams.grasp_run import GraspResult
    from ..evaluation.tester import GraspTester, HeldGrasp

    if plan["best"] is None:
        return None
    best = next(a for a in plan["attempts"] if a["attempt"] == plan["best"])
    loop = int(np.argmax(best["linking"]))
    result = GraspResult(**best["result"])
    held = HeldGrasp.of(result, loops.loops[loop].points)
    cage = GraspTester(mesh).cage_test(held).to_json()
    return {"attempt": best["attempt"], "loop": loop, "epsilon": best["epsilon"],
            "max_linking": best["linking"][loop], "cage": cage}


def run_graspit(points, mesh, loops, budget: float, *, out: Path, config=None,
                seed: int = 0, label: str = "graspit") -> dict:
    """Plan, judge the best grasp and write ``out/graspit.json`` (resumable: an existing
    file with the same budget and seed is read back)."""
    path = Path(out) / "graspit.json"
    if path.exists():
        doc = json.loads(path.read_text())
        if doc.get("budget") == budget and doc.get("seed") == seed:
            return doc
    plan = plan_graspit(points, mesh, loops, budget, config=config, seed=seed, label=label)
    plan.update(seed=seed, judged=judge_best(plan, mesh, loops))
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(path, json.dumps(plan, indent=1, allow_nan=False))
    return plan
