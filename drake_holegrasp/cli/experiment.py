"""``holegrasp experiment``: the paper's experiments, the baselines and the benchmark, each
with its report."""

from __future__ import annotations

import argparse

from ..experiments.methods import METHODS
from ..grasping.task_map import controller_params
from ..hand.spec import DEFAULT_HAND, HANDS
from ..reports.index_page import write_index
from ..topology import (
    HolegraspError,
)
from .options import (
    add_config_args,
    add_controller_arg,
    add_engine_args,
    add_finish_args,
    config_with_hand,
    engine,
    hand_name,
)
from .values import object_pose_value, positive_int, writable_dir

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
    "objects_from": (None, ("benchmark",)),
    "executor": ("local", ("benchmark",)),
    "scheduler": (None, ("benchmark",)),
    "hypothesis_timeout": (None, ("benchmark",)),
    "retry_failed": (False, ("benchmark",)),
    "table": (False, ("benchmark",)),
    "hand": (DEFAULT_HAND, ("benchmark",)),
}


def _refuse_ignored_flags(args: argparse.Namespace) -> None:
    for dest, (default, readers) in EXPERIMENT_FLAGS.items():
        if getattr(args, dest) != default and args.name not in readers:
            raise HolegraspError(
                f"--{dest.replace('_', '-')} does not apply to experiment {args.name} (it is "
                f"read by {', '.join(readers)}); leave it out")


def _base_config(args: argparse.Namespace):
    """The settings every run of the experiment starts from: ``--config`` (and its
    ``--scenario``), or None for the defaults; the experiment sets its own on top."""
    if args.config is None:
        if args.scenario is not None:
            raise HolegraspError("--scenario needs --config FILE.yaml, the file that holds it")
        return None
    from ..config import load_config
    from ..procedure1 import Procedure1Config

    return load_config(args.config, Procedure1Config, scenario_name=args.scenario)


def cmd_experiment(args: argparse.Namespace) -> int:
    """``holegrasp experiment NAME``: one of the paper's experiments, the baselines or the
    benchmark, with its report."""
    from ..experiments import paper

    _refuse_ignored_flags(args)
    base = _base_config(args)
    if args.hand != DEFAULT_HAND:
        from ..procedure1 import Procedure1Config

        base = config_with_hand(base or Procedure1Config(), args.hand)
    kwargs = {"workers": args.workers, "max_hypotheses": args.max_hypotheses,
              "cage": args.cage, "controller": controller_params(args.controller),
              "finish": args.finish, "base": base}
    if args.name == "benchmark":
        from ..experiments.caging import BENCHMARK_HYPOTHESES, benchmark_experiment

        with engine(args) as executor:
            report = benchmark_experiment(
                args.out, executor, max_hypotheses=args.max_hypotheses or BENCHMARK_HYPOTHESES,
                names=args.objects, retry_failed=args.retry_failed,
                hypothesis_timeout=args.hypothesis_timeout, base=base, table=args.table,
                objects_from=args.objects_from, object_pose=args.object_pose)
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
        from ..experiments.partial_view import partial_view_experiment

        report = partial_view_experiment(args.out, **kwargs)
    elif args.name == "baselines":
        from ..experiments.baselines import BASELINE_HYPOTHESES, baselines_experiment

        report = baselines_experiment(args.out, workers=args.workers, cage=args.cage,
                                      max_hypotheses=args.max_hypotheses or BASELINE_HYPOTHESES,
                                      methods=args.methods or METHODS, base=base)
    elif args.name == "controller-ablation":
        from ..experiments.ablation import ABLATION_HYPOTHESES, controller_ablation

        report = controller_ablation(args.out, workers=args.workers, cage=True,
                                     max_hypotheses=args.max_hypotheses or ABLATION_HYPOTHESES,
                                     base=base)
    else:  # argparse restricts the choices
        raise HolegraspError(f"unknown experiment {args.name!r}")
    index = write_index(report.parent)
    print(f"wrote {report} and {index}")
    return 0


#: What each experiment runs, for ``experiment NAME --help``.
EXPERIMENTS = {
    "cup-scale": "the paper's Figs. 6-7: Procedure 1 on the cup at 40 % to 140 % of its size",
    "five-objects": "the paper's Figs. 5, 8 and 9: Procedure 1 on the five stand-in objects",
    "real-objects": "Procedure 1 on the six third-party objects (pybullet, Meta-World)",
    "partial-view": "the paper's Fig. 10: one simulated depth view of the cup, and a sweep "
                    "of view angles",
    "controller-ablation": "the paper's controller, ours, and ours with one change each, on "
                           "the same cage-tested hypotheses",
    "baselines": "ours beside the controller alone, the paper's controller, approach-and-close, "
                 "sampled power grasps and a GraspIt!-style search, at the same simulated time",
    "benchmark": "the caging benchmark: 31 third-party objects, every grasp validated by the "
                 "frictionless cage protocol and DexGraspBench's",
}
#: The options every experiment reads.
COMMON_OPTIONS = ("out", "workers", "config", "scenario", "max_hypotheses", "help")


class _ExperimentHelp(argparse.Action):
    """``-h``: the experiment's own help once its name is given (only the options it reads),
    else every experiment's."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help=None):  # noqa: A002  (argparse's keyword)
        super().__init__(option_strings, dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        name = getattr(namespace, "name", None)
        if name not in EXPERIMENTS:
            parser.print_help()
            parser.exit()
        reads = {dest for dest, (_, readers) in EXPERIMENT_FLAGS.items() if name in readers}
        lines = [f"usage: holegrasp experiment {name} --out OUT [options]", "",
                 f"{name}: {EXPERIMENTS[name]}.", "", "options:"]
        for action in parser._actions:
            if action.option_strings and (action.dest in COMMON_OPTIONS
                                          or action.dest in reads):
                lines.append(f"  {', '.join(action.option_strings):28s} "
                             f"{(action.help or '').split('(default')[0].strip()}")
        print("\n".join(lines))
        parser.exit()


def add_experiment_parser(sub) -> None:
    """Add the ``experiment`` sub-command and its options."""
    p = sub.add_parser("experiment", help="the paper's experiments, with a report",
                       add_help=False,
                       description="The paper's experiments, the baselines and the caging "
                       "benchmark, each with a report: " + "; ".join(
                           f"{k}: {v}" for k, v in EXPERIMENTS.items()) + ".")
    p.add_argument("-h", "--help", action=_ExperimentHelp,
                   help="this help; after an experiment's name, that experiment's options")
    p.add_argument("name", choices=list(EXPERIMENTS))
    p.add_argument("--out", required=True, type=writable_dir,
                   help="output folder (resumable)")
    add_engine_args(p)
    add_config_args(p)
    p.add_argument("--objects", nargs="+", metavar="NAME", default=None,
                   help="benchmark: only these objects of the set (default: all)")
    p.add_argument("--objects-from", metavar="MANIFEST.yaml", default=None,
                   help="benchmark: your own objects (a manifest, as batch --manifest takes: "
                   "file, name, units, scale, mass or density each) instead of the built-in "
                   "set, with the same protocols and report")
    p.add_argument("--max-hypotheses", type=positive_int, default=None,
                   help="per object: run only this many accepted hypotheses (quick runs)")
    p.add_argument("--cage", action="store_true",
                   help="also run the physics cage test on every final grasp (slower)")
    add_controller_arg(p)
    add_finish_args(p, score=False)
    p.add_argument("--methods", nargs="+", choices=list(METHODS), default=None,
                   metavar="NAME", help="baselines: only these variants and baselines "
                   f"(default all: {', '.join(METHODS)})")
    p.add_argument("--ablation", metavar="DIR", default=None,
                   help="five-objects: put the controller ablation in DIR into the report")
    p.add_argument("--hand", default=DEFAULT_HAND, metavar="NAME", type=hand_name,
                   help="benchmark: the hand that grasps (" + ", ".join(HANDS)
                   + f"; default {DEFAULT_HAND})")
    p.add_argument("--table", action="store_true",
                   help="benchmark: every object on a table under its lowest point, and the "
                   "pick test (lift 20 cm, hold, shake) beside the two protocols")
    p.add_argument("--object-pose", type=object_pose_value, default="file", metavar="POSE",
                   help="benchmark: turn each of the set's objects before anything else: "
                   "file (default), settled (the resting pose on a table nearest its file's), "
                   "stable, stable:K, or R,P,Y degrees (see holegrasp hypotheses --help); a "
                   "manifest's entries say their own (pose:)")
    p.add_argument("--approach-fallback", action="store_true",
                   help="real-objects: where the paper's approach is obstructed, approach "
                   "from the freest of three other directions in the segment's plane")
    p.set_defaults(func=cmd_experiment)
