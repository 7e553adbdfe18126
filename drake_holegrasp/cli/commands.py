"""The single-object and batch commands: ``loops``, ``grasp``, ``hypotheses``, ``batch``."""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time
from pathlib import Path

from ..config import GraspConfig, check_table, override, setting, table_under
from ..evaluation.ranking import ranked
from ..objects.cache import write_atomically
from ..provenance import provenance
from ..reports.index_page import write_index
from ..topology import (
    HolegraspError,
    compute_loops,
)
from ..topology.linking import LINKED_GLI
from .options import (
    engine,
    input_doc,
    resolve_max_edge_arg,
    resolve_source,
    run_config,
)
from .values import TABLE_UNDER

log = logging.getLogger(__name__)


def cmd_loops(args: argparse.Namespace) -> int:
    """``holegrasp loops``: the loops of an input, printed, and as JSON and an HTML scene."""
    t0 = time.perf_counter()
    config, src = configured_source(args, loops_only=True)
    t1 = time.perf_counter()
    result = compute_loops(src.points, **config.loops.options())
    result.timings["input"] = t1 - t0
    doc = result.to_json()
    doc["input"] = input_doc(src, args)
    doc["provenance"] = provenance()
    print(result.message)
    print(f"  {result.scale_note}")
    if result.complex.voids_filled:
        print(f"  filled {result.complex.voids_filled} enclosed void(s): Betti numbers "
              f"{list(result.complex.betti_unfilled)} before")
    for i, lp in enumerate(result.loops):
        b, d = lp.persistence
        print(f"  loop {i}: {len(lp.vertices)} vertices, length {lp.length:.4f} m, "
              f"persistence [{b:.4f}, {d:.4f}] m, hole aperture radius "
              f"{lp.hole.aperture:.3f} m ({lp.hole.ratio:.1f} x the point spacing)")
    print(f"  complex {result.timings['complex']:.3f} s, loops {result.timings['loops']:.3f} s")
    if args.json:
        out = Path(args.json)
        out.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(out, json.dumps(doc, indent=1, allow_nan=False))
        print(f"wrote {out}")
    if args.html or args.meshcat:
        from ..viz.meshcat_draw import draw_loops_scene, write_html

        meshcat = live_meshcat() if args.meshcat else _meshcat()
        draw_loops_scene(meshcat, src.points, result.complex, result.loops)
        if args.html:
            print(f"wrote {write_html(meshcat, args.html)}")
        if args.meshcat:
            keep_serving(meshcat)
    return 0


def _meshcat():
    from pydrake.geometry import Meshcat

    return Meshcat()


def live_meshcat():
    """A Meshcat for ``--meshcat``, its URL printed for the user to open."""
    meshcat = _meshcat()
    print(f"Meshcat: {meshcat.web_url()} (open it in a browser)")
    return meshcat


def keep_serving(meshcat) -> None:
    """Keep the process (and so the viewer) up until the user presses Enter or Ctrl-C; at
    once when stdin is not a terminal (a script, CI), saying so."""
    if not sys.stdin.isatty():
        print(f"--meshcat: stdin is not a terminal, so not waiting; {meshcat.web_url()} "
              "closes with this process")
        return
    try:
        input(f"serving {meshcat.web_url()}: press Enter to exit ")
    except (EOFError, KeyboardInterrupt):
        print()


def _object_mesh(src, max_edge: float):
    """The mesh the hand grasps: the input mesh, else the filtered Delaunay surface."""
    from ..grasping.distance import cloud_surface_mesh

    return src.mesh if src.mesh is not None else cloud_surface_mesh(src.points, max_edge)


def _grasp_target(args, src, loops, config: GraspConfig, n_seg: int) -> tuple[int, float]:
    """(segment, approach angle) to grasp: ``--segment`` from the paper's approach, or the
    unobstructed segment with the freest approach; the planning runs only when the
    segment or its approach has to be chosen."""
    from ..grasping.distance import delaunay_surface
    from ..grasping.planning import best_segment
    from ..hand.planning import plan_loop_segments

    planning = config.planning
    if args.segment is not None and not (planning.approach_fallback
                                         or planning.approach_search
                                         or config.scene.table is not None):
        return args.segment, 0.0
    vertices, triangles = delaunay_surface(src.points, args.max_edge)
    plans = plan_loop_segments(src.points, loops, args.loop, (vertices, triangles),
                               clearance=planning.clearance, standoff=planning.standoff,
                               params=config.controller,
                               approach_fallback=planning.approach_fallback,
                               approach_search=planning.approach_search,
                               table=config.scene.table, hand=config.scene.hand)
    plan = best_segment(plans) if args.segment is None else plans[args.segment]
    if plan.below_table is not None:
        log.warning("loop %d segment %d: %s; simulating it as asked", args.loop,
                    plan.segment, plan.reason)
    if args.segment is None:
        print(f"segment {plan.segment} of {n_seg} chosen (approach clearance "
              f"{plan.clearance:.3f} m, obstructed: {plan.obstructed})")
    if plan.approach:
        print(f"approached at {math.degrees(plan.approach):+.0f} deg from the paper's direction")
    return plan.segment, plan.approach


def configured_source(args: argparse.Namespace, procedure1: bool = False, *,
                      loops_only: bool = False):
    """(the run's config, the input read as it says): the config's sampling (None for a cloud
    that was not sampled) and its scale resolved against the cloud (``loops_only``: the
    command sets the loop settings alone)."""
    config = run_config(args, procedure1, loops_only=loops_only)
    src = resolve_source(args, setting(config, "finger_thickness"))
    args.max_edge = resolve_max_edge_arg(src.points, args.max_edge)
    config = override(config, max_edge=args.max_edge,
                      sampling=None if src.kind == "points" else setting(config, "sampling"))
    if getattr(args, "table", None) == TABLE_UNDER:
        config = override(config, table=table_under(
            src.mesh.vertices if src.mesh is not None else src.points))
    if not loops_only:
        check_table(setting(config, "table"),
                    src.mesh.vertices if src.mesh is not None else src.points)
    return config, src


def cmd_grasp(args: argparse.Namespace) -> int:
    """``holegrasp grasp``: one grasp hypothesis simulated, with its JSON, recording and plot."""
    from ..diagrams.grasp_run import grasp_object
    from ..evaluation.rest import warn_unless_at_rest
    from ..topology import compute_loop_set

    config, src = configured_source(args)
    loops = compute_loop_set(src.points, config.loops)
    if not loops.loops:
        raise HolegraspError(
            f"no loop to grasp: the complex has Betti numbers {list(loops.betti)}; "
            "try a smaller --max-edge or more points")
    if not 0 <= args.loop < len(loops.loops):
        raise HolegraspError(f"--loop {args.loop} out of range: the object has "
                             f"{len(loops.loops)} loop(s), numbered from 0")
    n_seg = len(loops.loops[args.loop].vertices)
    if args.segment is not None and not 0 <= args.segment < n_seg:
        raise HolegraspError(f"--segment {args.segment} out of range: loop {args.loop} has "
                             f"{n_seg} segments, numbered from 0")
    from ..procedure1.plan import loop_verdicts

    verdict = loop_verdicts(src.points, loops, config.planning)[args.loop]
    if not verdict.accepted:  # as asked, but not a grasp Procedure 1 would try
        log.warning("loop %d is one Procedure 1 does not try (%s); simulating it as asked",
                    args.loop, verdict.reason)
    segment, approach = _grasp_target(args, src, loops, config, n_seg)
    mesh = _object_mesh(src, args.max_edge)
    warn_unless_at_rest(mesh, config.scene.table)
    meshcat = live_meshcat() if args.meshcat else None
    result = grasp_object(src.points, mesh, args.loop, segment,
                       loops=loops, record_html=args.record, config=config, meshcat=meshcat,
                       approach=approach, log_period=0.05 if args.plot else None)
    if args.plot:
        from ..reports.report import trace_plot

        trace_plot(result.traces, Path(args.plot), f"{src.name}: loop {args.loop} segment "
                   f"{segment}, max GLI {result.max_linking:.2f}")
        print(f"wrote {args.plot}")
    print(f"loop {args.loop} segment {segment}: windings "
          f"{result.windings[0]:.2f} {result.windings[1]:.2f}, linking "
          f"{result.linking[0]:.2f} {result.linking[1]:.2f}, fingers in contact "
          f"{result.fingers_in_contact}, {result.controller_iterations} controller iterations, "
          f"{result.sim_time:.1f} s simulated in {result.wall_time:.1f} s")
    load, picked = _judge(result, src, mesh, loops.loops[args.loop].points, config.scene.table)
    print(_verdict(result.max_linking, load)
          + ("" if picked is None else
             f"; {'picked' if picked.held else 'not picked'} from the table"))
    if args.json:
        doc = {**result.to_json(), "escape_load": None if load is None else load.to_json(),
               "pick": None if picked is None else picked.to_json(),
               "export": _export(result, src, mesh, config), "input": input_doc(src, args),
               "config": config.to_json(), "provenance": provenance()}
        write_atomically(Path(args.json), json.dumps(doc, indent=1, allow_nan=False))
        print(f"wrote {args.json}")
    if args.record:
        print(f"wrote {args.record}")
    if meshcat is not None:
        keep_serving(meshcat)  # the run's recording replays there
    return 0


def _export(result, src, mesh, config: GraspConfig) -> dict:
    """The grasp as a robot reads it (as in a run's grasps.json, hand and object included)."""
    from pydrake.math import RigidTransform

    from ..hand.grasp_export import export_grasp
    from ..procedure1.export import object_doc

    exported = export_grasp(result, p_start=config.controller.initial_state(),
                            hand=config.scene.hand, X_WO=RigidTransform(src.X_WO))
    return {"hand": exported.pop("hand"), "object": object_doc(src.name, mesh),
            "X_WO": src.X_WO.tolist(), **exported}


def _judge(result, src, mesh, loop_points, table: float | None) -> tuple:
    """(the escape load, the pick test) of a finished grasp, on one tester: the escape load
    (the graded frictionless cage score Procedure 1 ranks by) only for a grasp that links its
    loop (an unlinked one cages nothing), the pick test only from a table; None for either
    not run."""
    from ..evaluation.protocols import ValidationParams, pick_protocol
    from ..evaluation.records import EscapeLoad
    from ..evaluation.tester import GraspTester, HeldGrasp

    linked = result.max_linking >= LINKED_GLI
    if not linked and table is None:
        return None, None
    tester, held = GraspTester(mesh, mass=src.mass), HeldGrasp.of(result, loop_points)
    load = None
    if linked:
        g, runs = tester.escape_load(ValidationParams().escape_load(), held)
        load = EscapeLoad(g, runs.outcomes, runs.simulated_time, runs.wall_time)
    return load, None if table is None else tester.run(pick_protocol(table), held)


def _verdict(max_linking: float, load) -> str:
    """One line: linked or not, and the load the grasp holds."""
    from ..evaluation.protocols import ESCAPE_LOAD_MAX

    if load is None:
        return (f"verdict: not linked (max GLI {max_linking:.2f} < {LINKED_GLI:g}): the hand "
                "does not go round the loop")
    held = (f"holds the escape load's full {ESCAPE_LOAD_MAX:g} x g" if load.g >= ESCAPE_LOAD_MAX
            else f"escapes at {load.g:.2f} x g of the escape load's {ESCAPE_LOAD_MAX:g} x g")
    return (f"verdict: linked (max GLI {max_linking:.2f}); {held} (frictionless, the "
            "fingers held)")


def _best_line(best, full_load: float, *, title: str = "best-ranked") -> str:
    """The run's answer in one line: the best-ranked grasp (or, ``title``, the best caging
    hypothesis where a grip ranks first) and whether it holds."""
    facts = ([f"escape load {best.load_g:.2f} x g"] if best.load_g is not None else []) + \
        [f"max GLI {best.max_linking:.2f}", f"finish {best.finish}"]
    if best.validation and "pick" in best.validation:
        facts.append(f"{'picked' if best.held('pick') else 'not picked'} from the table")
    if best.confirmed is not None and best.pick_check is not None:
        facts.append("picked in the run's pick test" if best.confirmed else
                     "not picked in the run's pick test")
    elif best.confirmed is not None:
        facts.append("caged in the reference cage test" if best.confirmed else
                     "not caged in the reference cage test")
    holds = (best.load_g is not None and best.load_g >= full_load) or bool(best.confirmed) \
        or bool(best.validation and any(r.held for r in best.validation.values()))
    if best.load_g is None and not best.validation:
        return f"{title}: {best.key} ({', '.join(facts)}; no physics test was run)"
    if holds:
        return f"{title}: {best.key} ({', '.join(facts)})"
    return (f"no grasp holds (the full {full_load:g} x g escape load, or a test passed); the "
            f"{title} is {best.key} ({', '.join(facts)})")


def _grip_line(grip, why: str) -> str:
    """The force-closure grip in one line (an object the run found no cage on, ``why``)."""
    search = grip.grip
    over = search["simulated_time"] > search["budget"]
    spent = (f"{search['attempts']} attempt(s) in {search['simulated_time']:.1f} simulated s "
             f"(budget {search['budget']:g} s"
             + ("; the last attempt ran past it)" if over else ")"))
    if not grip.simulated:
        return f"{why}, and no force-closure grip: {grip.reason}"
    facts = [f"epsilon {search['epsilon']:.3g}"
             + (" (not in force closure)" if search["epsilon"] <= 0 else ""),
             f"spread {search['spread_deg']:.0f} deg"
             + (f", top-down, fingers curled {search['curl_deg']:.0f} deg"
                if "curl_deg" in search else "")]
    if grip.validation:
        facts += [f"{'held' if r.held else 'not held'} by {name}"
                  for name, r in grip.validation.items()]
    return (f"{why}: force-closure grip {grip.key}, ranked first ({', '.join(facts)}; not "
            f"a cage), from {spent}")


def cmd_hypotheses(args: argparse.Namespace) -> int:
    """``holegrasp hypotheses``: Procedure 1 on one input, ranked, with its recordings and index
    page."""
    from ..procedure1 import record_best, run_procedure1

    config, src = configured_source(args, procedure1=True)
    config = override(config, object_mass=src.mass)
    out = Path(args.out)
    with engine(args) as executor:
        mesh = _object_mesh(src, args.max_edge)  # built once: the run and the recordings
        result = run_procedure1(src.points, mesh, out, config=config,
                                executor=executor, label=Path(args.input).stem,
                                X_WO=src.X_WO)
    sims = result.simulated
    gli = [r.max_linking for r in sims]
    failed = sum(1 for r in result.records if r.failed)
    rejected = sum(1 for r in result.records if not r.accepted)
    not_run = (f", {result.not_run} accepted not run (--max-hypotheses "
               f"{config.run.max_hypotheses})" if result.not_run else "")
    print(f"{len(result.loops)} loop(s); {len(result.records)} records: {len(sims)} simulated, "
          f"{rejected} rejected, {failed} failed"
          f"{' (--retry-failed runs them again)' if failed else ''}{not_run}; max GLI >= 1.0 "
          f"in {sum(g >= 1.0 for g in gli)}, >= 0.75 in {sum(g >= 0.75 for g in gli)}")
    top = ranked(sims)[:1]
    if top:
        gripped = result.grip is not None and result.grip.simulated
        print(_best_line(top[0], config.test.validation.escape_max_load,
                         title="best caging hypothesis" if gripped else "best-ranked"))
    if result.grip is not None:
        linked = any(r.max_linking >= LINKED_GLI for r in sims)
        print(_grip_line(result.grip, "no grasp is caged" if linked
                         else "no linked grasp"))
    if top or (result.grip is not None and result.grip.simulated):
        print(f"wrote {out / 'grasps.json'} and grasps.yaml: the grasps for a robot, in rank "
              "order")
    if args.record_best:
        for path in record_best(src.points, mesh, result, out,
                                count=args.record_best, config=config):
            print(f"wrote {path}")
    write_atomically(out / "input.json", json.dumps({**input_doc(src, args),
                                                "provenance": provenance()}, indent=1))
    index = write_index(out, Path(args.input).stem)
    print(f"wrote {out / 'hypotheses.json'}, {out / 'hypotheses.csv'}, {out / 'input.json'} "
          f"and {index}")
    return 0


def cmd_batch(args: argparse.Namespace) -> int:
    """``holegrasp batch``: Procedure 1 on every object of a set, with a summary across them."""
    from ..procedure1.batch import run_batch
    from ..procedure1.manifest import load_manifest

    if not args.inputs and not args.manifest:
        raise HolegraspError("batch needs INPUTs or --manifest FILE.yaml (or both)")
    entries = load_manifest(args.manifest) if args.manifest else None
    config = run_config(args, procedure1=True)
    if args.max_edge == "auto":
        raise HolegraspError("batch takes a fixed --max-edge (auto chooses per object; run "
                             "hypotheses on each for that)")
    with engine(args) as executor:
        report = run_batch(args.inputs, args.out, config, executor, points=args.points,
                           noise=args.noise,
                           seed=args.seed, scale=args.scale, units=args.units, voxel=args.voxel,
                           max_points=args.max_points, package_paths=args.package_path,
                           strict_paths=args.strict_paths, points_cap=args.points_cap,
                           table_under_each=args.table == TABLE_UNDER, entries=entries,
                           pose=args.object_pose)
    index = write_index(Path(args.out))
    print(f"wrote {report}, {Path(args.out) / 'summary.csv'} and {index}")
    return 0
