"""The ``holegrasp`` command.

    holegrasp loops INPUT [--max-edge M] [--points N --noise S --seed K] [--json OUT] [--html OUT]

INPUT is a point cloud file (.npy, .ply, .xyz/.txt), a mesh file (sampled) or
a built-in object name. Bad input exits with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .objects import BUILTIN_OBJECTS, resolve_input
from .topology import DEFAULT_MAX_EDGE, HolegraspError, compute_loops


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


def _add_input_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", metavar="INPUT",
                   help="point cloud (.npy .ply .xyz .txt), mesh (.obj .stl .ply), or one of: "
                   + ", ".join(sorted(BUILTIN_OBJECTS)))
    p.add_argument("--max-edge", type=_number, default=DEFAULT_MAX_EDGE,
                   help="edge threshold of the filtered Delaunay complex in metres (default 0.04)")
    p.add_argument("--points", type=_positive_int, default=2100,
                   help="points sampled from a mesh or built-in object (default 2100)")
    p.add_argument("--noise", type=_number, default=0.0,
                   help="std. dev. of Gaussian noise added to sampled points, metres (default 0)")
    p.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    p.add_argument("--scale", type=_number, default=1.0, help="scale of a built-in object")


def _cmd_loops(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    src = resolve_input(args.input, args.points, args.noise, args.seed, args.scale)
    t1 = time.perf_counter()
    result = compute_loops(src.points, args.max_edge)
    result.timings["input"] = t1 - t0
    doc = result.to_json()
    doc["input"] = {"name": src.name, "kind": src.kind, "points": args.points,
                    "noise": args.noise, "seed": args.seed, "scale": args.scale}
    print(result.message)
    for i, lp in enumerate(result.loops):
        b, d = lp.persistence
        print(f"  loop {i}: {len(lp.vertices)} vertices, length {lp.length:.4f} m, "
              f"persistence [{b:.4f}, {d:.4f}] m")
    print(f"  complex {result.timings['complex']:.3f} s, loops {result.timings['loops']:.3f} s")
    if args.json:
        out = Path(args.json)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(doc, indent=1, allow_nan=False))
        print(f"wrote {out}")
    if args.html:
        from pydrake.geometry import Meshcat

        from .sim.meshcat_draw import draw_loops_scene, write_html

        meshcat = Meshcat()
        draw_loops_scene(meshcat, src.points, result.complex, result.loops)
        print(f"wrote {write_html(meshcat, args.html)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="holegrasp",
        description="Caging grasps on objects with holes (Pokorny, Stork, Kragic) in Drake.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("loops", help="loops of an object: an exact shortest basis of H1")
    _add_input_args(p)
    p.add_argument("--json", metavar="OUT", help="write the results as JSON")
    p.add_argument("--html", metavar="OUT", help="write a self-contained Meshcat HTML scene")
    p.set_defaults(func=_cmd_loops)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (HolegraspError, KeyError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
        print(f"holegrasp: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
