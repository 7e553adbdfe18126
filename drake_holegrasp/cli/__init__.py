"""The ``holegrasp`` command::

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
import logging
import os
import signal
import sys
import threading
from pathlib import Path

from ..errors import OutputFileError, one_line
from ..topology import HolegraspError
from . import commands
from .experiment import add_experiment_parser
from .options import (
    add_config_args,
    add_hand_arg,
    add_input_args,
    add_procedure1_args,
    add_run_args,
    add_sampling_args,
    given_options,
)
from .values import (
    MADE_FOLDERS,
    non_negative_int,
    remove_made_folders,
    writable_file,
    writable_plot,
)


def build_parser() -> argparse.ArgumentParser:
    """The ``holegrasp`` argument parser: one sub-command each (loops, grasp, hypotheses, batch,
    experiment)."""
    parser = argparse.ArgumentParser(
        prog="holegrasp",
        description="Caging grasps on objects with holes (Pokorny, Stork, Kragic) in Drake.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_single_object_parsers(sub)
    _add_batch_parser(sub)
    add_experiment_parser(sub)
    for command in sub.choices.values():  # each command knows its options (given_options)
        command.allow_abbrev = False
        command.set_defaults(parser=command)
    return parser


def add_meshcat_arg(p: argparse.ArgumentParser) -> None:
    """``--meshcat``: a live viewer (loops, grasp)."""
    p.add_argument("--meshcat", action="store_true",
                   help="show it in a live Meshcat: print the viewer's URL, and keep serving "
                   "(a grasp's run replays there) until Enter")


def _add_single_object_parsers(sub) -> None:
    """loops, grasp and hypotheses: one INPUT each."""
    p = sub.add_parser("loops", help="loops of an object: an exact shortest basis of H1")
    add_input_args(p)
    add_config_args(p)
    add_hand_arg(p)
    p.add_argument("--json", metavar="OUT", type=writable_file, help="write the results as JSON")
    p.add_argument("--html", metavar="OUT", type=writable_file,
                   help="write a self-contained Meshcat HTML scene")
    add_meshcat_arg(p)
    p.set_defaults(func=commands.cmd_loops)
    p = sub.add_parser("grasp", help="one grasp hypothesis on a loop segment, simulated")
    add_input_args(p)
    p.add_argument("--loop", type=non_negative_int, default=0,
                   help="loop index (default 0, the shortest)")
    p.add_argument("--segment", type=non_negative_int, default=None,
                   help="segment index (default: the unobstructed segment with the freest "
                   "approach)")
    add_run_args(p)
    p.add_argument("--record", metavar="OUT", type=writable_file,
                   help="write a Meshcat HTML recording")
    p.add_argument("--json", metavar="OUT", type=writable_file, help="write the result as JSON")
    p.add_argument("--plot", metavar="OUT.png", type=writable_plot,
                   help="log the run at 20 Hz and plot windings, linking, d, c, r and the "
                   "phase over time (PNG); the JSON then holds the traces too")
    add_meshcat_arg(p)
    p.set_defaults(func=commands.cmd_grasp)

    p = sub.add_parser("hypotheses", help="Procedure 1: every grasp hypothesis of an object")
    add_input_args(p)
    add_procedure1_args(p)
    p.add_argument("--record-best", type=non_negative_int, default=2,
                   help="write recordings of the N best grasps (default 2)")
    p.add_argument("--footprint", action="store_true",
                   help="obstruction test along the hand's whole footprint (5 offset lines), "
                   "not only the paper's centre line")
    p.set_defaults(func=commands.cmd_hypotheses)


def _add_batch_parser(sub) -> None:
    p = sub.add_parser("batch", help="Procedure 1 on every object of a set of files, folders "
                       "or globs, with a summary across objects")
    p.add_argument("inputs", nargs="*", metavar="INPUT",
                   help="mesh or point cloud files, folders of them, globs, or object names")
    p.add_argument("--manifest", metavar="FILE.yaml", default=None,
                   help="objects of your own, each with its file, name, units, scale and mass "
                   "or density (drake_holegrasp.procedure1.manifest); with or without INPUTs")
    add_sampling_args(p)
    add_procedure1_args(p)
    p.set_defaults(func=commands.cmd_batch, footprint=False)


OUTPUT_OPTIONS = ("json", "html", "record", "plot")


def _check_outputs(args: argparse.Namespace) -> None:
    """An output file must not be the input file (it would overwrite the mesh or cloud), nor
    the path of another output (one would overwrite the other)."""
    source = getattr(args, "input", None)
    targets: dict[Path, str] = {}
    for option in OUTPUT_OPTIONS:
        target = getattr(args, option, None)
        if not target:
            continue
        resolved = Path(target).resolve()
        if source and Path(source).exists() and resolved == Path(source).resolve():
            raise OutputFileError(f"--{option} {target} is the input file: writing it would "
                                  "overwrite the input; choose another path")
        if resolved in targets:
            raise OutputFileError(f"--{option} and --{targets[resolved]} are the same file "
                                  f"({target}): one would overwrite the other; give each its "
                                  "own path")
        targets[resolved] = option


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the command is, so it stops as Ctrl-C does."""


def _terminate(signum, frame):
    raise Terminated


def _quiet_drake(record: logging.LogRecord) -> bool:
    """Drake's own messages below a warning (a recording's Meshcat server announcing its
    port, say) are not the command's output."""
    return record.levelno >= logging.WARNING


def main(argv: list[str] | None = None) -> int:
    """Run the ``holegrasp`` command on ``argv`` (default: the process's); returns the exit code: 0,
    2 for bad input (one line), 1 for a bug, 130 on Ctrl-C, 143 on SIGTERM (the workers are
    stopped and the finished hypotheses kept, either way)."""
    parser = build_parser()
    MADE_FOLDERS.clear()  # this invocation's only
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv)
    args.given = given_options(args.parser, argv)  # what --config FILE does not override
    if os.environ.get("HOLEGRASP_DEBUG") != "1":  # Drake's "Meshcat listening ..." lines
        drake_log = logging.getLogger("drake")  # (a filter: pydrake sets the level on import)
        if _quiet_drake not in drake_log.filters:
            drake_log.addFilter(_quiet_drake)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if in_main_thread else None
    try:
        _check_outputs(args)
        return args.func(args)
    except HolegraspError as exc:  # (a manifest's problems: one line each)
        for line in str(exc).splitlines() or [""]:
            print(f"holegrasp: error: {line}", file=sys.stderr)
        remove_made_folders()  # refused: no empty output folder left behind
        return 2
    except KeyboardInterrupt as exc:
        what = "terminated" if isinstance(exc, Terminated) else "interrupted"
        print(f"holegrasp: {what} (finished hypotheses are kept; rerun to resume)",
              file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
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
    finally:
        if in_main_thread:  # (None: a handler not set from Python, the default here)
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)

