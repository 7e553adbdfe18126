"""The ``holegrasp`` command.

    holegrasp loops INPUT [--max-edge M] [--points N --noise S --seed K] [--json OUT] [--html OUT]
    holegrasp grasp INPUT [--loop I] [--segment K] [--record OUT.html] [--json OUT.json]
    holegrasp hypotheses INPUT --out DIR [--workers N] [--cage] [--controller NAME]
    holegrasp experiment cup-scale|five-objects|real-objects|partial-view|controller-ablation
        --out DIR [--workers N]
    holegrasp experiment benchmark --out DIR [--workers N] [--executor local|dask]
        [--scheduler ADDRESS] [--objects NAME ...]

Every default comes from ``drake_holegrasp.config.GraspConfig``.

INPUT is a point cloud file (.npy, .ply, .xyz/.txt), a mesh file (sampled) or
a built-in object name. Bad input exits with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

from .config import FINISHES, GraspConfig
from .errors import one_line
from .experiments.index_page import write_index
from .experiments.methods import METHODS
from .experiments.ranking import ranked
from .grasping.task_map import CONTROLLERS, controller_params
from .objects import BUILTIN_OBJECTS, resolve_input
from .objects.cache import write_atomically
from .provenance import provenance
from .topology import (
    DEFAULT_MAX_EDGE,
    MAX_EDGE_MODES,
    HolegraspError,
    compute_loops,
    resolve_max_edge,
    validate_points,
)
from .topology.loops import HOLE_MODES

DEFAULTS = GraspConfig()

# Half-widths of the Barrett (along the finger spread, along the palm's x) for --footprint.
HAND_FOOTPRINT = (0.05, 0.045)


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {v}")
    return v


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _positive_number(text: str) -> float:
    v = _number(text)
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return v


def _non_negative_number(text: str) -> float:
    v = _number(text)
    if not 0 <= v < float("inf"):
        raise argparse.ArgumentTypeError(f"must be zero or more, got {text}")
    return v


def _non_negative_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be zero or more, got {v}")
    return v


def _writable_file(text: str) -> Path:
    """An output file that can be written: checked (and its folder made) before any work."""
    path = Path(text)
    existed = path.exists()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("a"):
            pass
        if not existed:
            path.unlink()
    except OSError as exc:
        raise argparse.ArgumentTypeError(
            f"cannot write {text} ({exc.strerror}); choose a writable path") from None
    return path


def _writable_dir(text: str) -> Path:
    """An output folder that can be written: checked (and made) before any work."""
    path = Path(text)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".holegrasp-write-test"
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise argparse.ArgumentTypeError(
            f"cannot write to the folder {text} ({exc.strerror}); choose a writable one") from None
    return path


def _max_edge(text: str):
    if text in MAX_EDGE_MODES:
        return text
    return _number(text)


def _resolve_max_edge(points, max_edge) -> float:
    """A number; 'spacing' (2.5 x the median distance to the 6th nearest neighbour); or 'auto':
    chosen from the persistence of H1 (the bars that live at least 3 times as long as they took to
    form; see topology.persistence.choose_max_edge)."""
    if max_edge == "spacing":
        return resolve_max_edge(validate_points(points), max_edge)
    if max_edge != "auto":
        return max_edge
    from .topology.persistence import choose_max_edge

    choice = choose_max_edge(points)
    how = "no persistent hole: the paper's default" if choice.fallback else \
        f"{len(choice.significant)} persistent hole(s), {choice.noise_alive} noise bar(s) alive"
    print(f"max edge chosen from H1 persistence: {choice.max_edge:.4f} m ({how})")
    return choice.max_edge


def _add_input_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", metavar="INPUT",
                   help="point cloud (.npy .ply .xyz .txt), mesh (.obj .stl .ply), or one of: "
                   + ", ".join(sorted(BUILTIN_OBJECTS)))
    _add_sampling_args(p)


def _add_sampling_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-edge", type=_max_edge, default=DEFAULT_MAX_EDGE,
                   help="edge threshold of the filtered Delaunay complex in metres (0.04 is "
                   "the paper's); 'spacing' (default): 2.5 x the median distance to the 6th "
                   "nearest neighbour, "
                   "so the scale follows the sampling and holes a finger passes stay open; "
                   "'auto': chosen from the persistence of H1")
    p.add_argument("--points", type=_positive_int, default=2100,
                   help="points sampled from a mesh or built-in object (default 2100)")
    p.add_argument("--noise", type=_non_negative_number, default=0.0,
                   help="std. dev. of Gaussian noise added to sampled points, metres (default 0)")
    p.add_argument("--seed", type=_non_negative_int, default=0, help="sampling seed (default 0)")
    p.add_argument("--scale", type=_positive_number, default=1.0,
                   help="scale factor for any input, after --units (e.g. 2.5, the paper's mug)")
    p.add_argument("--units", choices=["m", "cm", "mm"], default=None,
                   help="units of a mesh or cloud file (default m; a file object over 3 m "
                   "across is refused as likely millimetres)")
    p.add_argument("--voxel", type=_positive_number, default=None, metavar="SIZE",
                   help="downsample the cloud on a voxel grid of SIZE metres")
    p.add_argument("--max-points", type=_positive_int, default=None, metavar="N",
                   help="keep at most N points of the cloud (a seeded subsample)")
    p.add_argument("--package-path", action="append", default=[], metavar="FOLDER",
                   help="a folder of packages for package:// URIs in .sdf / .urdf models "
                   "(repeatable)")
    p.add_argument("--strict-paths", action="store_true",
                   help="refuse a .sdf / .urdf model whose meshes lie outside its folder and "
                   "its packages (by default they are read, with a warning)")
    p.add_argument("--min-persistence", type=_number, default=None, metavar="RATIO",
                   help="drop loops whose H1 bar has death / birth below RATIO (an expert "
                   "override; default: none)")
    p.add_argument("--holes", choices=HOLE_MODES, default="holes",
                   help="holes (default): keep the loops round a hole, dropping the tears of "
                   "a sparse surface by the empty-disc test; all: every class of H1")
    p.add_argument("--keep-voids", action="store_true",
                   help="keep the voids the complex encloses (the paper's raw complex; by "
                   "default they are filled, so a hollow shell's extra loops go)")


def _resolve(args: argparse.Namespace):
    return resolve_input(args.input, args.points, args.noise, args.seed, args.scale,
                         units=args.units, voxel=args.voxel, max_points=args.max_points,
                         package_paths=args.package_path, strict_paths=args.strict_paths)


def _input_doc(src, args: argparse.Namespace) -> dict:
    """What was read and how, for every result JSON."""
    return {**src.to_json(), "noise": args.noise, "seed": args.seed, "voxel": args.voxel,
            "max_points": args.max_points, "max_edge": args.max_edge}


def _cmd_loops(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    src = _resolve(args)
    t1 = time.perf_counter()
    args.max_edge = _resolve_max_edge(src.points, args.max_edge)
    result = compute_loops(src.points, args.max_edge, fill_voids=not args.keep_voids,
                           min_persistence=args.min_persistence, holes=args.holes)
    result.timings["input"] = t1 - t0
    doc = result.to_json()
    doc["input"] = _input_doc(src, args)
    doc["provenance"] = provenance()
    print(result.message)
    print(f"  {result.scale_note}")
    if result.complex.voids_filled:
        print(f"  filled {result.complex.voids_filled} enclosed void(s): Betti numbers "
              f"{list(result.complex.betti_unfilled)} before")
    for i, lp in enumerate(result.loops):
        b, d = lp.persistence
        print(f"  loop {i}: {len(lp.vertices)} vertices, length {lp.length:.4f} m, "
              f"persistence [{b:.4f}, {d:.4f}] m, hole aperture {lp.hole.aperture:.3f} m "
              f"({lp.hole.ratio:.1f} x the point spacing)")
    print(f"  complex {result.timings['complex']:.3f} s, loops {result.timings['loops']:.3f} s")
    if args.json:
        out = Path(args.json)
        out.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(out, json.dumps(doc, indent=1, allow_nan=False))
        print(f"wrote {out}")
    if args.html:
        from pydrake.geometry import Meshcat

        from .sim.meshcat_draw import draw_loops_scene, write_html

        meshcat = Meshcat()
        draw_loops_scene(meshcat, src.points, result.complex, result.loops)
        print(f"wrote {write_html(meshcat, args.html)}")
    return 0


def _object_mesh(src, max_edge: float):
    """The mesh the hand grasps: the input mesh, else the filtered Delaunay surface."""
    from .grasping.planning import cloud_surface_mesh

    return src.mesh if src.mesh is not None else cloud_surface_mesh(src.points, max_edge)


def _grasp_settings(args: argparse.Namespace) -> dict:
    """The GraspConfig fields the command line sets (the rest keep their defaults)."""
    shortest = DEFAULTS.settle_time + DEFAULTS.control_period
    if args.max_time < shortest:
        raise HolegraspError(f"--max-time {args.max_time:g} s is shorter than the hand's "
                             f"settling ({DEFAULTS.settle_time:g} s) and one control step: "
                             f"give at least {shortest:g} s (default {DEFAULTS.max_time:g})")
    return {"max_edge": args.max_edge, "fill_voids": not args.keep_voids,
            "min_persistence": args.min_persistence, "holes": args.holes,
            "clearance": args.clearance,
            "max_time": args.max_time, "controller": controller_params(args.controller),
            "footprint": HAND_FOOTPRINT if getattr(args, "footprint", False) else None,
            "approach_fallback": bool(getattr(args, "approach_fallback", False))}


def _grasp_target(args, src, loops, config: GraspConfig, n_seg: int) -> tuple[int, float]:
    """(segment, approach angle) to grasp: ``--segment`` from the paper's approach, or the
    unobstructed segment with the freest approach; the planning runs only when the
    segment or its approach has to be chosen."""
    from .sim.grasp_diagram import best_segment, delaunay_surface, plan_segments

    if args.segment is not None and not config.approach_fallback:
        return args.segment, 0.0
    vertices, triangles = delaunay_surface(src.points, args.max_edge)
    plans = plan_segments(src.points, loops, args.loop, vertices, triangles, config.clearance,
                          config.standoff, params=config.controller,
                          approach_fallback=config.approach_fallback)
    plan = best_segment(plans) if args.segment is None else plans[args.segment]
    if args.segment is None:
        print(f"segment {plan.segment} of {n_seg} chosen (approach clearance "
              f"{plan.clearance:.3f} m, obstructed: {plan.obstructed})")
    if plan.approach:
        print(f"approached at {math.degrees(plan.approach):+.0f} deg from the paper's direction")
    return plan.segment, plan.approach


def _cmd_grasp(args: argparse.Namespace) -> int:
    from .sim.grasp_diagram import loops_for, run_grasp

    src = _resolve(args)
    args.max_edge = _resolve_max_edge(src.points, args.max_edge)
    config = GraspConfig(**_grasp_settings(args))
    loops = loops_for(src.points, config)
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
    segment, approach = _grasp_target(args, src, loops, config, n_seg)
    result = run_grasp(src.points, _object_mesh(src, args.max_edge), args.loop, segment,
                       loops=loops, record_html=args.record, config=config,
                       approach=approach, log_period=0.05 if args.plot else None)
    if args.plot:
        from .experiments.reporting import trace_plot

        trace_plot(result.traces, Path(args.plot), f"{src.name}: loop {args.loop} segment "
                   f"{segment}, max GLI {result.max_linking:.2f}")
        print(f"wrote {args.plot}")
    print(f"loop {args.loop} segment {segment}: windings "
          f"{result.windings[0]:.2f} {result.windings[1]:.2f}, linking "
          f"{result.linking[0]:.2f} {result.linking[1]:.2f}, fingers in contact "
          f"{result.fingers_in_contact}, {result.controller_iterations} controller iterations, "
          f"{result.sim_time:.1f} s simulated in {result.wall_time:.1f} s")
    if args.json:
        out = Path(args.json)
        out.parent.mkdir(parents=True, exist_ok=True)
        doc = result.to_json()
        doc["input"] = _input_doc(src, args)
        doc["config"] = config.to_json()
        doc["provenance"] = provenance()
        write_atomically(out, json.dumps(doc, indent=1, allow_nan=False))
        print(f"wrote {out}")
    if args.record:
        print(f"wrote {args.record}")
    return 0


def _cmd_hypotheses(args: argparse.Namespace) -> int:
    from .experiments.procedure1 import record_best, run_procedure1

    src = _resolve(args)
    args.max_edge = _resolve_max_edge(src.points, args.max_edge)
    config = replace(_procedure1_config(args), object_mass=src.mass)
    out = Path(args.out)
    with _engine(args) as executor:
        mesh = _object_mesh(src, args.max_edge)  # built once: the run and the recordings
        result = run_procedure1(src.points, mesh, out, config,
                                executor=executor, label=Path(args.input).stem)
    sims = result.simulated
    gli = [r["max_linking"] for r in sims]
    failed = sum(1 for r in result.records if r.get("failed"))
    rejected = sum(1 for r in result.records if not r["accepted"])
    print(f"{len(result.loops)} loop(s); {len(result.records)} records: {len(sims)} simulated, "
          f"{rejected} rejected, {failed} failed"
          f"{' (--retry-failed runs them again)' if failed else ''}; max GLI >= 1.0 in "
          f"{sum(g >= 1.0 for g in gli)}, >= 0.75 in {sum(g >= 0.75 for g in gli)}")
    top = ranked(sims)[:1]
    if top:
        load = (top[0].get("escape_load") or {}).get("g")
        print(f"best-ranked: {top[0]['key']} ("
              + (f"escape load {load:.2f} g, " if load is not None else "")
              + f"max GLI {top[0]['max_linking']:.2f}, finish {top[0].get('finish')})")
    if args.record_best:
        for path in record_best(src.points, mesh, result, out,
                                args.record_best, config):
            print(f"wrote {path}")
    write_atomically(out / "input.json", json.dumps({**_input_doc(src, args),
                                                "provenance": provenance()}, indent=1))
    index = write_index(out, Path(args.input).stem)
    print(f"wrote {out / 'hypotheses.json'}, {out / 'hypotheses.csv'}, {out / 'input.json'} "
          f"and {index}")
    return 0


def _procedure1_config(args: argparse.Namespace):
    from .experiments.procedure1 import Procedure1Config

    if args.no_score and args.finish == "best-of":
        raise HolegraspError("--no-score needs --finish controller: the best-of finish "
                             "chooses between two grasps by their escape load")
    return Procedure1Config(**_grasp_settings(args), max_hypotheses=args.max_hypotheses,
                            cage=args.cage, hypothesis_timeout=args.hypothesis_timeout,
                            retry_failed=args.retry_failed, finish=args.finish,
                            score=not args.no_score)


@contextlib.contextmanager
def _engine(args: argparse.Namespace):
    """The engine the command line asks for, closed afterwards."""
    from .experiments.executors import make_executor

    if args.executor == "local" and args.scheduler:
        raise HolegraspError("--scheduler needs --executor dask")
    if args.executor == "local" and args.hypothesis_timeout and args.workers < 2:
        raise HolegraspError("--hypothesis-timeout needs --workers 2 or more, or --executor "
                             "dask: one process cannot stop its own hung simulation")
    try:
        executor = make_executor(args.workers, args.executor, args.scheduler)
    except ConnectionError as exc:
        raise HolegraspError(str(exc)) from None
    try:
        yield executor
    finally:
        close = getattr(executor, "close", None)
        if close is not None:
            close()


def _cmd_batch(args: argparse.Namespace) -> int:
    from .experiments.batch import run_batch

    if args.max_edge == "auto":
        raise HolegraspError("batch takes a fixed --max-edge (auto chooses per object; run "
                             "hypotheses on each for that)")
    config = _procedure1_config(args)
    with _engine(args) as executor:
        report = run_batch(args.inputs, args.out, config, executor, args.points, args.noise,
                           args.seed, args.scale, units=args.units, voxel=args.voxel,
                           max_points=args.max_points, package_paths=args.package_path,
                           strict_paths=args.strict_paths)
    index = write_index(Path(args.out))
    print(f"wrote {report}, {Path(args.out) / 'summary.csv'} and {index}")
    return 0


PAPER_EXPERIMENTS = ("cup-scale", "five-objects", "real-objects", "partial-view")
#: Each experiment flag, its default, and the experiments that read it: a flag given to an
#: experiment that would ignore it is refused rather than silently dropped.
EXPERIMENT_FLAGS = {
    "controller": ("ours", PAPER_EXPERIMENTS),
    "finish": ("best-of", PAPER_EXPERIMENTS),
    "methods": (None, ("baselines",)),
    "cage": (False, PAPER_EXPERIMENTS + ("baselines", "controller-ablation")),
    "ablation": (None, ("five-objects",)),
    "approach_fallback": (False, ("real-objects",)),
    "objects": (None, ("benchmark",)),
    "executor": ("local", ("benchmark",)),
    "scheduler": (None, ("benchmark",)),
    "hypothesis_timeout": (None, ("benchmark",)),
    "retry_failed": (False, ("benchmark",)),
}


def _refuse_ignored_flags(args: argparse.Namespace) -> None:
    for dest, (default, readers) in EXPERIMENT_FLAGS.items():
        if getattr(args, dest) != default and args.name not in readers:
            raise HolegraspError(
                f"--{dest.replace('_', '-')} does not apply to experiment {args.name} (it is "
                f"read by {', '.join(readers)}); leave it out")


def _cmd_experiment(args: argparse.Namespace) -> int:
    from .experiments import paper

    _refuse_ignored_flags(args)
    kwargs = {"workers": args.workers, "max_hypotheses": args.max_hypotheses,
              "cage": args.cage, "controller": controller_params(args.controller),
              "finish": args.finish}
    if args.name == "benchmark":
        from .experiments.benchmark import BENCHMARK_HYPOTHESES, benchmark_experiment

        with _engine(args) as executor:
            report = benchmark_experiment(
                args.out, executor, max_hypotheses=args.max_hypotheses or BENCHMARK_HYPOTHESES,
                names=args.objects, retry_failed=args.retry_failed,
                hypothesis_timeout=args.hypothesis_timeout)
        print(f"wrote {report} and {report.parent / 'index.html'}")
        return 0
    if args.name == "cup-scale":
        report = paper.cup_scale(args.out, **kwargs)
    elif args.name == "five-objects":
        report = paper.five_objects(args.out, ablation=args.ablation, **kwargs)
    elif args.name == "real-objects":
        report = paper.real_objects(args.out, approach_fallback=args.approach_fallback,
                                    **kwargs)
    elif args.name == "partial-view":
        report = paper.partial_view_experiment(args.out, **kwargs)
    elif args.name == "baselines":
        from .experiments.baselines import baselines_experiment

        report = baselines_experiment(args.out, workers=args.workers, cage=args.cage,
                                      max_hypotheses=args.max_hypotheses or 10,
                                      methods=args.methods or METHODS)
    elif args.name == "controller-ablation":
        from .experiments.ablation import controller_ablation

        report = controller_ablation(args.out, workers=args.workers, cage=True,
                                     max_hypotheses=args.max_hypotheses or 8)
    else:  # argparse restricts the choices
        raise HolegraspError(f"unknown experiment {args.name!r}")
    index = write_index(report.parent)
    print(f"wrote {report} and {index}")
    return 0


def _add_engine_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=_positive_int, default=2, help="processes (default 2)")
    p.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local: a process pool on this machine; dask: a Dask cluster (a "
                   "LocalCluster of --workers processes, or the one at --scheduler)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--hypothesis-timeout", type=_positive_number, default=None, metavar="S",
                   help="record a hypothesis that runs longer than S wall seconds as failed")
    p.add_argument("--retry-failed", action="store_true",
                   help="on a resumed run, run again the hypotheses recorded as failed "
                        "(timeout, dead worker, error)")


def _add_finish_args(p: argparse.ArgumentParser, score: bool = True) -> None:
    p.add_argument("--finish", choices=list(FINISHES), default="best-of",
                   help="best-of (default): the controller's grasp and, unless it holds the "
                   "escape test's full load, the straight approach-and-close from the same "
                   "start, keeping the one with the higher escape load; controller: the "
                   "controller's grasp alone, as the paper runs it")
    if score:
        p.add_argument("--no-score", action="store_true",
                       help="skip the escape-load score (faster; hypotheses are then ranked "
                       "by GLI alone; needs --finish controller)")


def _add_controller_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller", choices=list(CONTROLLERS), default="ours",
                   help="controller configuration: ours (default: the paper's with task "
                   "weights W), paper (plain J^T), paper-eq5 (Eq. 5 as printed), or an "
                   "ablation row (ours-with-band, ours-no-clamp)")


def _add_run_args(p: argparse.ArgumentParser) -> None:
    """The settings of a simulated grasp run (defaults from GraspConfig)."""
    p.add_argument("--clearance", type=_non_negative_number, default=DEFAULTS.clearance,
                   help="obstruction test: hits nearer than this to the target are ignored (m)")
    p.add_argument("--max-time", type=_positive_number, default=DEFAULTS.max_time,
                   help=f"simulated-time limit per grasp (s, default {DEFAULTS.max_time:g})")
    p.add_argument("--approach-fallback", action="store_true",
                   help="where the paper's approach to a segment is obstructed, approach it "
                   "from the freest of three other directions in the segment's plane")
    _add_controller_arg(p)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="holegrasp",
        description="Caging grasps on objects with holes (Pokorny, Stork, Kragic) in Drake.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_single_object_parsers(sub)
    _add_batch_parser(sub)
    _add_experiment_parser(sub)
    return parser


def _add_single_object_parsers(sub) -> None:
    """loops, grasp and hypotheses: one INPUT each."""
    p = sub.add_parser("loops", help="loops of an object: an exact shortest basis of H1")
    _add_input_args(p)
    p.add_argument("--json", metavar="OUT", type=_writable_file, help="write the results as JSON")
    p.add_argument("--html", metavar="OUT", type=_writable_file,
                   help="write a self-contained Meshcat HTML scene")
    p.set_defaults(func=_cmd_loops)
    p = sub.add_parser("grasp", help="one grasp hypothesis on a loop segment, simulated")
    _add_input_args(p)
    p.add_argument("--loop", type=_non_negative_int, default=0,
                   help="loop index (default 0, the shortest)")
    p.add_argument("--segment", type=_non_negative_int, default=None,
                   help="segment index (default: the unobstructed segment with the freest "
                   "approach)")
    _add_run_args(p)
    p.add_argument("--record", metavar="OUT", type=_writable_file,
                   help="write a Meshcat HTML recording")
    p.add_argument("--json", metavar="OUT", type=_writable_file, help="write the result as JSON")
    p.add_argument("--plot", metavar="OUT", type=_writable_file,
                   help="log the run at 20 Hz and plot windings, linking, d, c, r and the "
                   "phase over time (PNG); the JSON then holds the traces too")
    p.set_defaults(func=_cmd_grasp)

    p = sub.add_parser("hypotheses", help="Procedure 1: every grasp hypothesis of an object")
    _add_input_args(p)
    _add_procedure1_args(p)
    p.add_argument("--record-best", type=_non_negative_int, default=2,
                   help="write recordings of the N best grasps (default 2)")
    p.add_argument("--footprint", action="store_true",
                   help="obstruction test along the hand's whole footprint (5 offset lines), "
                   "not only the paper's centre line")
    p.set_defaults(func=_cmd_hypotheses)


def _add_procedure1_args(p: argparse.ArgumentParser) -> None:
    """What hypotheses and batch share: the output folder, the run's settings, the subset,
    the cage test and the engine."""
    p.add_argument("--out", required=True, type=_writable_dir,
                   help="output folder (resumable, per object and per hypothesis)")
    _add_run_args(p)
    p.add_argument("--max-hypotheses", type=_positive_int, default=None,
                   help="per object: run only this many accepted hypotheses (evenly spaced)")
    p.add_argument("--cage", action="store_true",
                   help="also run the physics cage test on every final grasp")
    _add_finish_args(p)
    _add_engine_args(p)


def _add_batch_parser(sub) -> None:
    p = sub.add_parser("batch", help="Procedure 1 on every object of a set of files, folders "
                       "or globs, with a summary across objects")
    p.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="mesh or point cloud files, folders of them, globs, or object names")
    _add_sampling_args(p)
    _add_procedure1_args(p)
    p.set_defaults(func=_cmd_batch, footprint=False)


def _add_experiment_parser(sub) -> None:
    p = sub.add_parser("experiment", help="the paper's experiments, with a report")
    p.add_argument("name", choices=["cup-scale", "five-objects", "real-objects", "partial-view",
                                    "controller-ablation", "baselines", "benchmark"])
    p.add_argument("--out", required=True, type=_writable_dir,
                   help="output folder (resumable)")
    _add_engine_args(p)
    p.add_argument("--objects", nargs="+", metavar="NAME", default=None,
                   help="benchmark: only these objects of the set (default: all)")
    p.add_argument("--max-hypotheses", type=_positive_int, default=None,
                   help="per object: run only this many accepted hypotheses (quick runs)")
    p.add_argument("--cage", action="store_true",
                   help="also run the physics cage test on every final grasp (slower)")
    _add_controller_arg(p)
    _add_finish_args(p, score=False)
    p.add_argument("--methods", nargs="+", choices=list(METHODS), default=None,
                   metavar="NAME", help="baselines: only these variants and baselines "
                   f"(default all: {', '.join(METHODS)})")
    p.add_argument("--ablation", metavar="DIR", default=None,
                   help="five-objects: put the controller ablation in DIR into the report")
    p.add_argument("--approach-fallback", action="store_true",
                   help="real-objects: where the paper's approach is obstructed, approach "
                   "from the freest of three other directions in the segment's plane")
    p.set_defaults(func=_cmd_experiment)


OUTPUT_OPTIONS = ("json", "html", "record", "plot")


def _check_outputs(args: argparse.Namespace) -> None:
    """An output file must not be the input file (it would overwrite the mesh or cloud)."""
    source = getattr(args, "input", None)
    if not source or not Path(source).exists():
        return
    for option in OUTPUT_OPTIONS:
        target = getattr(args, option, None)
        if target and Path(target).resolve() == Path(source).resolve():
            raise HolegraspError(f"--{option} {target} is the input file: writing it would "
                                 "overwrite the input; choose another path")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        _check_outputs(args)
        return args.func(args)
    except HolegraspError as exc:
        print(f"holegrasp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("holegrasp: interrupted (finished hypotheses are kept; rerun to resume)",
              file=sys.stderr)
        return 130
    except OSError as exc:  # a full disk, a permission: the system's word, in one line
        print(f"holegrasp: error: {exc.strerror or exc}"
              + (f": {exc.filename}" if exc.filename else ""), file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001  (a bug of ours: one line, the traceback on ask)
        if os.environ.get("HOLEGRASP_DEBUG") == "1":
            raise
        print(f"holegrasp: internal error: {one_line(exc)} (a bug in drake_holegrasp, not in "
              "the input: please report it; HOLEGRASP_DEBUG=1 shows the traceback)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
