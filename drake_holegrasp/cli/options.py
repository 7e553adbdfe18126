"""The command line's options: argument types, the option groups the commands share, and
the run settings they give (a GraspConfig or Procedure1Config, from ``--config FILE`` and the
flags given)."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from ..config import FINISHES, GraspConfig
from ..grasping.task_map import CONTROLLERS, controller_params
from ..hand.spec import DEFAULT_HAND, HANDS, hand_spec
from ..objects import BUILTIN_OBJECTS, SamplingParams, resolve_input
from ..topology import HolegraspError, resolve_max_edge, validate_points
from ..topology.loops import HOLE_MODES
from .values import (
    TABLE_UNDER,
    max_edge_value,
    non_negative_int,
    non_negative_number,
    number,
    object_pose_value,
    positive_int,
    positive_number,
    table_height,
    writable_dir,
)

DEFAULTS = GraspConfig()
SAMPLING = SamplingParams()


def resolve_max_edge_arg(points, max_edge) -> float:
    """A number; 'spacing' (2.5 x the median distance to the 6th nearest neighbour); 'local'
    (kept named: the complex is cut at each edge's own density); or 'auto':
    chosen from the persistence of H1 (the bars that live at least 3 times as long as they took to
    form; see topology.persistence.choose_max_edge)."""
    if max_edge == "spacing":
        return resolve_max_edge(validate_points(points), max_edge)
    if max_edge != "auto":
        return max_edge
    from ..topology.persistence import choose_max_edge

    choice = choose_max_edge(points)
    how = "no persistent hole: the paper's default" if choice.fallback else \
        f"{len(choice.significant)} persistent hole(s), {choice.noise_alive} noise bar(s) alive"
    print(f"max edge chosen from H1 persistence: {choice.max_edge:.4f} m ({how})")
    return choice.max_edge


def add_input_args(p: argparse.ArgumentParser) -> None:
    """The INPUT argument and the options of how it is read and sampled."""
    p.add_argument("input", metavar="INPUT",
                   help="point cloud (.npy .ply .xyz .txt), mesh (.obj .stl .ply), or one of: "
                   + ", ".join(sorted(BUILTIN_OBJECTS)))
    add_sampling_args(p)


def add_sampling_args(p: argparse.ArgumentParser) -> None:
    """The options of how an input is read, sampled and turned into loops."""
    p.add_argument("--max-edge", type=max_edge_value, default=DEFAULTS.loops.max_edge,
                   help="edge threshold of the filtered Delaunay complex in metres (0.04 is "
                   "the paper's); 'spacing' (default): 2.5 x the median distance to the 6th "
                   "nearest neighbour, "
                   "so the scale follows the sampling and holes a finger passes stay open; "
                   "'local': the same rule at each edge's own density (for a depth view or "
                   "scan, denser near the sensor); 'auto': chosen from the persistence of H1")
    p.add_argument("--points", type=positive_int, default=SAMPLING.points, metavar="N",
                   help="points sampled from a mesh or built-in object (default: as many as "
                   "show every hole a finger passes at the cloud's own scale, from 2100 up to "
                   "--points-cap; the paper's clouds have 2100)")
    p.add_argument("--points-cap", type=positive_int, default=SAMPLING.points_cap,
                   metavar="N", help="the most points the default sampling uses "
                   f"(default {SAMPLING.points_cap:,})")
    p.add_argument("--noise", type=non_negative_number, default=SAMPLING.noise,
                   help="std. dev. of Gaussian noise added to sampled points, metres "
                   f"(default {SAMPLING.noise:g})")
    p.add_argument("--seed", type=non_negative_int, default=SAMPLING.seed,
                   help=f"sampling seed (default {SAMPLING.seed})")
    p.add_argument("--scale", type=positive_number, default=1.0,
                   help="scale factor for any input, after --units (e.g. 2.5, the paper's mug)")
    p.add_argument("--units", choices=["m", "cm", "mm"], default=None,
                   help="units of a mesh or cloud file (default m; a file object over 3 m "
                   "across is refused as likely millimetres)")
    p.add_argument("--object-pose", type=object_pose_value, default="file", metavar="POSE",
                   help="turn the object about its file's origin before anything else: file "
                   "(default, as it is), settled (the resting pose on a table nearest the "
                   "file's: what it settles into when put down so; the file's own where it "
                   "rests), stable (the pose it most likely comes to rest in when dropped, "
                   "from its convex hull and centre of mass), stable:K (the "
                   "K-th most likely), or R,P,Y (roll, pitch, yaw in degrees); the grasps "
                   "are exported in the file's frame with the pose as X_WO")
    p.add_argument("--voxel", type=positive_number, default=None, metavar="SIZE",
                   help="downsample the cloud on a voxel grid of SIZE metres")
    p.add_argument("--max-points", type=positive_int, default=None, metavar="N",
                   help="keep at most N points of the cloud (a seeded subsample)")
    p.add_argument("--package-path", action="append", default=[], metavar="FOLDER",
                   help="a folder of packages for package:// URIs in .sdf / .urdf models "
                   "(repeatable)")
    p.add_argument("--strict-paths", action="store_true",
                   help="refuse a .sdf / .urdf model whose meshes lie outside its folder and "
                   "its packages (by default they are read, with a warning)")
    p.add_argument("--min-persistence", type=number, default=DEFAULTS.loops.min_persistence,
                   metavar="RATIO",
                   help="drop loops whose H1 bar has death / birth below RATIO; the most "
                   "persistent loop is always kept, with a warning if it is below (an expert "
                   "override; default: none)")
    p.add_argument("--holes", choices=HOLE_MODES, default=DEFAULTS.loops.holes,
                   help="holes (default): keep the loops round a hole, dropping the tears of "
                   "a sparse surface by the empty-disc test; all: every class of H1")
    p.add_argument("--keep-voids", action="store_true",
                   help="keep the voids the complex encloses (the paper's raw complex; by "
                   "default they are filled, so a hollow shell's extra loops go)")


def resolve_source(args: argparse.Namespace, finger_thickness: float):
    """The object the command's INPUT names, read and sampled as the options say (a mesh
    by default with enough points to show every hole a finger of ``finger_thickness``
    passes)."""
    src = resolve_input(args.input, args.points, args.noise, args.seed, scale=args.scale,
                        units=args.units, voxel=args.voxel, max_points=args.max_points,
                        package_paths=args.package_path, strict_paths=args.strict_paths,
                        points_cap=args.points_cap, finger_thickness=finger_thickness,
                        pose=args.object_pose)
    if not src.pose.is_identity:
        print(f"object turned by {src.pose.how}")
    if src.shows_finger_holes:  # (a sampling that may miss a hole was warned of)
        print(f"sampled {src.sampling}")
    return src


def input_doc(src, args: argparse.Namespace) -> dict:
    """What was read and how, for every result JSON."""
    return {**src.to_json(), "noise": args.noise, "seed": args.seed, "voxel": args.voxel,
            "max_points": args.max_points, "max_edge": args.max_edge}


#: The run settings the command line sets: {setting: (option dest, its value from args)}.
GRASP_FLAGS = {
    "max_edge": ("max_edge", lambda a: a.max_edge),
    "fill_voids": ("keep_voids", lambda a: not a.keep_voids),
    "min_persistence": ("min_persistence", lambda a: a.min_persistence),
    "holes": ("holes", lambda a: a.holes),
    "clearance": ("clearance", lambda a: a.clearance),
    "max_time": ("max_time", lambda a: a.max_time),
    "controller": ("controller", lambda a: controller_params(a.controller)),
    "footprint": ("footprint",
                  lambda a: hand_spec(getattr(a, "hand", DEFAULT_HAND)).footprint
                  if getattr(a, "footprint", False) else None),
    "approach_fallback": ("approach_fallback",
                          lambda a: bool(getattr(a, "approach_fallback", False))),
    "approach_search": ("no_approach_search",
                        lambda a: not getattr(a, "no_approach_search", False)),
    # "under" (--table alone) is the object's lowest point, resolved once the object is read
    "table": ("table", lambda a: None if getattr(a, "table", None) in (None, TABLE_UNDER)
              else a.table),
    "hand": ("hand", lambda a: getattr(a, "hand", DEFAULT_HAND)),
}
#: Procedure 1's own settings the command line sets (hypotheses, batch).
PROCEDURE1_FLAGS = {
    "max_hypotheses": ("max_hypotheses", lambda a: a.max_hypotheses),
    "cage": ("cage", lambda a: a.cage),
    "validate": ("validate", lambda a: a.validate),
    "pick": ("pick", lambda a: a.pick),
    "hypothesis_timeout": ("hypothesis_timeout", lambda a: a.hypothesis_timeout),
    "retry_failed": ("retry_failed", lambda a: a.retry_failed),
    "finish": ("finish", lambda a: a.finish),
    "score": ("no_score", lambda a: not a.no_score),
    "force_closure": ("no_force_closure", lambda a: not a.no_force_closure),
    "force_closure_budget": ("force_closure_budget", lambda a: a.force_closure_budget),
    "grasp_search": ("no_grasp_search", lambda a: not a.no_grasp_search),
    "search_budget": ("search_budget", lambda a: a.search_budget),
}


def given_options(parser: argparse.ArgumentParser, argv: list[str]) -> set[str]:
    """The dests of the options written out in ``argv`` (abbreviations are off)."""
    return {action.dest for action in parser._actions for option in action.option_strings
            if any(tok == option or tok.startswith(option + "=") for tok in argv)}


#: The loop settings the command line sets (every command: ``loops`` has only these).
LOOP_FLAGS = ("max_edge", "fill_voids", "min_persistence", "holes", "hand")


def run_config(args: argparse.Namespace, procedure1: bool = False, *, loops_only: bool = False):
    """The run's settings: ``--config FILE`` if given (every setting it leaves out at its
    default), with the flags written on the command line on top; without a file, the flags
    and their defaults. Also sets ``args.max_edge`` (the commands resolve it against the
    cloud) and the sampling options to the config's, so the input is read as it says.

    Args:
        procedure1: a Procedure1Config, with Procedure 1's own flags.
        loops_only: only the loop flags (and the hand) are on the command line
            (``holegrasp loops``).

    Returns:
        A GraspConfig, or a Procedure1Config with ``procedure1``.
    """
    from dataclasses import replace

    from ..config import load_config, override, setting

    if procedure1:
        from ..procedure1 import Procedure1Config as cls
    else:
        cls = GraspConfig
    flags = {**GRASP_FLAGS, **(PROCEDURE1_FLAGS if procedure1 else {})}
    if loops_only:
        flags = {k: v for k, v in flags.items() if k in LOOP_FLAGS}
    path, given = getattr(args, "config", None), getattr(args, "given", set())
    if path is None and getattr(args, "scenario", None) is not None:
        raise HolegraspError("--scenario needs --config FILE.yaml, the file that holds it")
    base = cls() if path is None else load_config(path, cls,
                                                  scenario_name=getattr(args, "scenario", None))

    def applies(dest: str) -> bool:  # without a file every option's value is the run's
        return path is None or dest in given

    settings = {k: get(args) for k, (dest, get) in flags.items() if applies(dest)}
    sampled = {k: getattr(args, k) for k in ("points", "noise", "seed", "points_cap")
               if applies(k)}
    settings["sampling"] = replace(setting(base, "sampling") or SamplingParams(), **sampled)
    merged = {**{k: setting(base, k) for k in flags}, **settings}
    if procedure1 and merged["pick"] and merged["table"] is None \
            and getattr(args, "table", None) is None:
        raise HolegraspError("--pick lifts the object from its table: add --table (under "
                             "the object) or --table HEIGHT")
    if procedure1 and merged["finish"] == "best-of" and not merged["score"]:
        raise HolegraspError("--no-score needs --finish controller: the best-of finish "
                             "chooses between two grasps by their escape load")
    hand = settings.pop("hand", None)
    config = override(base, **settings)
    if hand is not None:
        config = config_with_hand(config, hand)
    sim = setting(config, "simulation")
    shortest = sim.settle_time + sim.control_period
    if sim.max_time < shortest:
        raise HolegraspError(f"--max-time {sim.max_time:g} s is shorter than the hand's "
                             f"settling ({sim.settle_time:g} s) and one control step: "
                             f"give at least {shortest:g} s "
                             f"(default {DEFAULTS.simulation.max_time:g})")
    args.max_edge = setting(config, "max_edge")
    sampling = setting(config, "sampling")
    args.points, args.noise, args.seed = sampling.points, sampling.noise, sampling.seed
    return config


def hand_name(text: str) -> str:
    """``--hand``: a hand's name; an unknown one lists the hands there are."""
    try:
        return hand_spec(text).name
    except HolegraspError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def config_with_hand(config, hand: str):
    """A GraspConfig (or a Procedure1Config's grasp) with the hand and its hand-size rule."""
    from dataclasses import replace

    from ..config import with_hand

    if isinstance(config, GraspConfig):
        return with_hand(config, hand)
    return replace(config, grasp=with_hand(config.grasp, hand))


@contextlib.contextmanager
def engine(args: argparse.Namespace):
    """The engine the command line asks for, closed afterwards."""
    from ..runs.executors import closed_after, make_executor

    if args.executor == "local" and args.scheduler:
        raise HolegraspError("--scheduler needs --executor dask")
    if args.executor == "local" and args.hypothesis_timeout and args.workers < 2:
        raise HolegraspError("--hypothesis-timeout needs --workers 2 or more, or --executor "
                             "dask: one process cannot stop its own hung simulation")
    try:
        executor = make_executor(args.workers, args.executor, args.scheduler)
    except ConnectionError as exc:
        raise HolegraspError(str(exc)) from None
    with closed_after(executor):
        yield executor


def add_engine_args(p: argparse.ArgumentParser) -> None:
    """The options of the engine that runs hypotheses: local processes or a Dask cluster."""
    p.add_argument("--workers", type=positive_int, default=2, help="processes (default 2)")
    p.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local: a process pool on this machine; dask: a Dask cluster (a "
                   "LocalCluster of --workers processes, or the one at --scheduler)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--hypothesis-timeout", type=positive_number, default=None, metavar="S",
                   help="record a hypothesis that runs longer than S wall seconds as failed")
    p.add_argument("--retry-failed", action="store_true",
                   help="on a resumed run, run again the hypotheses recorded as failed "
                        "(timeout, dead worker, error)")


def add_finish_args(p: argparse.ArgumentParser, score: bool = True) -> None:
    """The options of how a hypothesis is finished and scored (``--finish``, ``--no-score``)."""
    p.add_argument("--finish", choices=list(FINISHES), default="best-of",
                   help="best-of (default): the controller's grasp and, unless it holds the "
                   "escape test's full load, the straight approach-and-close from the same "
                   "start, keeping the one with the higher escape load; controller: the "
                   "controller's grasp alone, as the paper runs it")
    if score:
        p.add_argument("--no-score", action="store_true",
                       help="skip the escape-load score (faster; hypotheses are then ranked "
                       "by GLI alone; needs --finish controller)")


def add_controller_arg(p: argparse.ArgumentParser) -> None:
    """The ``--controller`` option: a named controller configuration."""
    p.add_argument("--controller", choices=list(CONTROLLERS), default="ours",
                   help="controller configuration: ours (default: the paper's with task "
                   "weights W), paper (plain J^T), paper-eq5 (Eq. 5 as printed), or an "
                   "ablation row (ours-with-band, ours-no-clamp)")


def add_config_args(p: argparse.ArgumentParser) -> None:
    """``--config FILE.yaml`` and ``--scenario NAME``: the run's settings from a file."""
    p.add_argument("--config", metavar="FILE.yaml", type=Path, default=None,
                   help="the run's settings from a YAML file (as written by "
                   "drake_holegrasp.config.save_config; settings it leaves out keep their "
                   "defaults); the options given here override it")
    p.add_argument("--scenario", metavar="NAME", default=None,
                   help="with --config: the file holds named scenarios (a mapping of names "
                   "to settings); run this one")


def add_hand_arg(p: argparse.ArgumentParser) -> None:
    """``--hand NAME``: the hand that grasps, whose finger sets the hand-size rule."""
    p.add_argument("--hand", default=DEFAULT_HAND, metavar="NAME", type=hand_name,
                   help="the hand that grasps: " + ", ".join(
                       f"{h.name} ({h.title})" for h in HANDS.values())
                   + f" (default {DEFAULT_HAND}); its finger sets the hand-size rule (the "
                   "holes a cloud must show and the shortest loop tried)")


def add_run_args(p: argparse.ArgumentParser) -> None:
    """The settings of a simulated grasp run (defaults from GraspConfig)."""
    add_config_args(p)
    add_hand_arg(p)
    p.add_argument("--clearance", type=non_negative_number, default=DEFAULTS.planning.clearance,
                   help="obstruction test: hits nearer than this to the target are ignored (m)")
    p.add_argument("--max-time", type=positive_number, default=DEFAULTS.simulation.max_time,
                   help=f"simulated-time limit per grasp (s, default "
                        f"{DEFAULTS.simulation.max_time:g})")
    p.add_argument("--approach-fallback", action="store_true",
                   help="where the paper's approach to a segment is obstructed, approach it "
                   "from the freest of three other directions in the segment's plane")
    p.add_argument("--no-approach-search", action="store_true",
                   help="leave a loop whose every paper approach is obstructed untried (by "
                   "default its segments are approached from the freest of those three "
                   "directions, and its loop record says so)")
    p.add_argument("--table", nargs="?", const=TABLE_UNDER, default=None,
                   type=table_height, metavar="HEIGHT",
                   help="the object rests on a horizontal table: its top at HEIGHT (m, along "
                   "the object's z), or, without HEIGHT, under the object's lowest point; "
                   "start poses below it are rejected and the grasp simulation has it")
    add_controller_arg(p)


def add_procedure1_args(p: argparse.ArgumentParser) -> None:
    """What hypotheses and batch share: the output folder, the run's settings, the subset,
    the cage test and the engine."""
    p.add_argument("--out", required=True, type=writable_dir,
                   help="output folder (resumable, per object and per hypothesis)")
    add_run_args(p)
    p.add_argument("--max-hypotheses", type=positive_int, default=None,
                   help="per object: run only this many accepted hypotheses (evenly spaced)")
    p.add_argument("--cage", action="store_true",
                   help="also run the physics cage test on every final grasp")
    p.add_argument("--pick", action="store_true",
                   help="also run the pick test on every final grasp (needs --table): lift "
                   "20 cm from the table, hold 2 s, shake; fails if the object moves 2 cm "
                   "in the hand")
    p.add_argument("--validate", action="store_true",
                   help="also judge every final grasp by the benchmark's two protocols (our "
                   "frictionless cage test and DexGraspBench's); the reports say whether the "
                   "best-ranked grasp holds under each")
    p.add_argument("--no-force-closure", action="store_true",
                   help="give an object the run finds no cage on nothing (by default it gets "
                   "the best force-closure grip of a GraspIt!-style search, marked "
                   "kind: force-closure, never counted as a cage)")
    p.add_argument("--force-closure-budget", type=positive_number, default=30.0,
                   metavar="S", help="simulated seconds the force-closure search spends "
                   "(default 30; at least 3, one grasp)")
    p.add_argument("--no-grasp-search", action="store_true",
                   help="leave an object none of whose hypotheses holds as planned (by "
                   "default they are tried again from the other quarters of their segment's "
                   "plane until one holds the full load or --search-budget is spent)")
    p.add_argument("--search-budget", type=positive_number, default=120.0, metavar="S",
                   help="simulated seconds the grasp search may spend per object (default "
                   "120; at least 10, one grasp)")
    add_finish_args(p)
    add_engine_args(p)
