"""Benchmark: which loops are holes a finger passes? Scales and hole tests against an oracle.

Cases: the built-in objects at 0.6, 1, 1.6 and 2x (and the cup at 0.4x), the third-party
objects of ``objects.third_party`` and the 31 objects of the caging benchmark's set, each at
its stated scale. The truth for each comes from the mesh, not from a cloud: the oracle of
``objects.voxel_topology`` (b1 of the voxel solid: every hole; b1 of the solid dilated by the
finger's 9 mm radius: the holes a finger passes). It is cached in ``hole_truth.json`` beside
this script, keyed by each mesh's digest, and recomputed for a mesh that changed.

Each cloud (``--points``, ``--noise``, ``--seeds`` seeds) gets its exact H1 at every candidate
scale (the paper's 4 cm; ``c`` x the median nearest-neighbour spacing, capped at 4 cm or not;
``c`` x the median distance to the k-th neighbour: ``knn6x2.5`` is the default; ``local6x2.5``, that
rule at each edge's own density), and each candidate
test labels its classes: ``raw`` (every class), ``persistence>=R`` (death / birth), and
``disc>=K`` (the empty-disc test of topology/holes.py at K x the local spacing, with its
capped-disc test; ``open-disc>=K`` without it). A loop is
counted as a finger-sized hole when the test keeps it and its empty disc is at least the
finger's radius (``graspable``, as Procedure 1 decides). A case is right when that count
equals the oracle's finger-sized holes, and "lost" when it is smaller; "lost unflagged" when
the resolution block (the narrowest hole the scale shows is no wider than the finger) did not
warn that a finger's hole may be filled.

    python benchmarks/hole_tests.py                      # every candidate, 2100 points, 0.3 cm
    python benchmarks/hole_tests.py --points 1000 --scales spacing6 --tests disc>=3.5
    python benchmarks/hole_tests.py --noise 0 --seeds 3 --scales spacing6,paper4cm
    python benchmarks/hole_tests.py --points rule --scales knn6x2.5 --tests disc>=3.5
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from drake_holegrasp.hand.barrett_sdf import FINGER_RADIUS, FINGER_THICKNESS
from drake_holegrasp.objects import (
    EXPECTED_HOLES,
    THIRD_PARTY_OBJECTS,
    load_third_party,
    make_object,
    sample_surface,
)
from drake_holegrasp.objects.caging_set import (
    benchmark_object,
    benchmark_objects,
    load_benchmark_mesh,
)
from drake_holegrasp.objects.sampling import sample_to_show_holes
from drake_holegrasp.objects.voxel_topology import voxel_holes
from drake_holegrasp.topology import PAPER_MAX_EDGE, compute_loops
from drake_holegrasp.topology.scale import median_spacing, neighbour_distance

TRUTH = Path(__file__).with_name("hole_truth.json")
#: candidate scales: (factor x the median spacing, cap); None: the paper's 4 cm.
SCALES = {"paper4cm": None, "spacing4": (4.0, PAPER_MAX_EDGE), "spacing5": (5.0, PAPER_MAX_EDGE),
          "spacing6": (6.0, PAPER_MAX_EDGE), "spacing8": (8.0, PAPER_MAX_EDGE),
          "spacing5-uncapped": (5.0, np.inf), "spacing6-uncapped": (6.0, np.inf),
          "spacing8-uncapped": (8.0, np.inf),
          # factor x the median distance to the k-th neighbour (k, factor)
          "knn6x2.5": ("knn", 6, 2.5), "knn6x3": ("knn", 6, 3.0), "knn6x4": ("knn", 6, 4.0),
          "knn10x2.5": ("knn", 10, 2.5),
          "knn10x3": ("knn", 10, 3.0),
          # the same rule at each edge's own density (topology.scale.local_filtration)
          "local6x2.5": ("local",)}
TESTS = ("raw", "persistence>=1.3", "persistence>=1.6", "disc>=3", "disc>=3.5", "disc>=4",
         "open-disc>=3.5")


def cases() -> list[tuple[str, str, object]]:
    """(label, group, mesh builder) of every case."""
    out = []
    for name in sorted(EXPECTED_HOLES):
        for scale in ((0.4,) if name == "cup" else ()) + (0.6, 1.0, 1.6, 2.0):
            out.append((f"{name} x{scale:g}", "stand-in", (name, scale)))
    for name in sorted(THIRD_PARTY_OBJECTS):
        out.append((name, "third-party", ("third_party", name)))
    for obj in benchmark_objects():
        out.append((obj.name, "benchmark set", ("benchmark", obj.name)))
    return out


def build(spec):
    kind, name = spec
    if kind == "third_party":
        return load_third_party(name)
    if kind == "benchmark":
        return load_benchmark_mesh(benchmark_object(name))
    return make_object(kind, name)


def mesh_digest(mesh) -> str:
    h = hashlib.sha256(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()[:16]


def _truth_of(args):
    label, spec = args
    mesh = build(spec)
    return label, {"digest": mesh_digest(mesh), **voxel_holes(mesh, FINGER_RADIUS).to_json()}


def truth(all_cases, workers: int) -> dict:
    """The oracle's answer for every case, from the cache where the mesh is unchanged."""
    cached = json.loads(TRUTH.read_text()) if TRUTH.exists() else {}
    todo = []
    for label, _, spec in all_cases:
        entry = cached.get(label)
        if entry is None or entry["digest"] != mesh_digest(build(spec)):
            todo.append((label, spec))
    if todo:
        print(f"oracle: voxel holes of {len(todo)} mesh(es) ...", flush=True)
        with ProcessPoolExecutor(workers) as pool:
            for label, entry in pool.map(_truth_of, todo):
                cached[label] = entry
                TRUTH.write_text(json.dumps(dict(sorted(cached.items())), indent=1) + "\n")
                print(f"  {label}: genus {entry['genus']}, finger-sized {entry['finger_holes']}",
                      flush=True)
    return cached


def _labels(result, test: str) -> list[bool]:
    """Which of the classes a test keeps."""
    if test == "raw":
        return [True] * len(result.loops)
    kind, value = test.split(">=")
    if kind == "persistence":
        return [lp.death / lp.birth >= float(value) for lp in result.loops]
    if kind == "open-disc":  # the empty-disc test alone, without the capped-disc test
        return [lp.hole.ratio >= float(value) for lp in result.loops]
    return [lp.hole.is_hole(float(value)) for lp in result.loops]


def _run_case(args):
    label, spec, points, noise, seeds, scales, tests = args
    mesh = build(spec)
    rows = []
    for seed in range(seeds):
        if points == "rule":
            pts = sample_to_show_holes(mesh, FINGER_THICKNESS, noise, seed).points
        else:
            pts = sample_surface(mesh, int(points), noise, seed)
        spacing = median_spacing(pts)
        for scale in scales:
            rule = SCALES[scale]
            if rule is None:
                max_edge = PAPER_MAX_EDGE
            elif rule[0] == "local":
                max_edge = "local"
            elif rule[0] == "knn":
                max_edge = rule[2] * neighbour_distance(pts, rule[1])
            else:
                max_edge = min(rule[0] * spacing, rule[1])
            t0 = time.perf_counter()
            result = compute_loops(pts, max_edge=max_edge, holes="all")
            seconds = time.perf_counter() - t0
            for test in tests:
                keep = _labels(result, test)
                holes = sum(keep)
                finger = sum(k and lp.hole.aperture >= FINGER_RADIUS
                             for k, lp in zip(keep, result.loops))
                rows.append({"case": label, "seed": seed, "scale": scale, "test": test,
                             "points": len(pts),
                             # the resolution block's warning: a finger's hole may be filled
                             "flagged": bool(result.smallest_hole > FINGER_THICKNESS),
                             "holes": holes, "finger": finger, "classes": len(result.loops),
                             "seconds": seconds, "hole_seconds": result.timings["loops.holes"]})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--points", default="2100",
                        help="points per cloud, or 'rule': as many as the resolution rule "
                        "asks (objects.sampling.sample_to_show_holes, Procedure 1's default "
                        "for a mesh)")
    parser.add_argument("--noise", type=float, default=0.003)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scales", default=",".join(SCALES),
                        help="comma-separated candidate scales (default: all)")
    parser.add_argument("--tests", default=",".join(TESTS),
                        help="comma-separated candidate tests (default: all)")
    parser.add_argument("--cases", default=None, help="only cases whose label has this text")
    parser.add_argument("--json", default=None, help="write every row here")
    args = parser.parse_args()
    scales, tests = args.scales.split(","), args.tests.split(",")
    unknown = sorted(set(scales) - set(SCALES)) + sorted(set(tests) - set(TESTS))
    if unknown:
        parser.error(f"unknown candidate(s) {', '.join(unknown)}; scales: {', '.join(SCALES)}; "
                     f"tests: {', '.join(TESTS)}")
    shown_candidate = ("spacing6" if "spacing6" in scales else scales[0],
                       "disc>=3.5" if "disc>=3.5" in tests else tests[0])
    all_cases = [c for c in cases() if args.cases is None or args.cases in c[0]]
    oracle = truth(all_cases, args.workers)
    jobs = [(label, spec, args.points, args.noise, args.seeds, scales, tests)
            for label, _, spec in all_cases]
    rows = []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        for i, case_rows in enumerate(pool.map(_run_case, jobs)):
            rows += case_rows
            label = jobs[i][0]
            truth_ = oracle[label]
            shown = [r for r in case_rows if (r["scale"], r["test"]) == shown_candidate]
            print(f"{label:24s} genus {truth_['genus']:2d} finger {truth_['finger_holes']:2d} | "
                  f"{shown[0]['scale']}:{shown[0]['test']} "
                  f"{','.join(str(r['finger']) for r in shown)}  (classes "
                  f"{','.join(str(r['classes']) for r in shown)})", flush=True)
    wall = time.perf_counter() - t0
    groups = {label: group for label, group, _ in all_cases}
    clouds = len(all_cases) * args.seeds
    print(f"\n{clouds} clouds ({args.points} points, noise {args.noise} m, {args.seeds} seeds); "
          "share whose finger-sized loops equal the oracle's finger-sized holes (lost: fewer):")
    print("candidate | all | stand-ins | third-party | benchmark set | lost | lost unflagged "
          "| median s")
    best = None
    for scale in scales:
        for test in tests:
            sel = [r for r in rows if r["scale"] == scale and r["test"] == test]
            right = [r["finger"] == oracle[r["case"]]["finger_holes"] for r in sel]
            lost = [r["finger"] < oracle[r["case"]]["finger_holes"] for r in sel]
            unflagged = sum(x and not r["flagged"] for x, r in zip(lost, sel))
            by = {g: [ok for r, ok in zip(sel, right) if groups[r["case"]] == g]
                  for g in ("stand-in", "third-party", "benchmark set")}
            share = 100 * np.mean(right)
            cells = " | ".join(f"{100 * np.mean(v):.0f} %" if v else "-" for v in by.values())
            print(f"{scale}:{test} | {sum(right)}/{len(sel)} = {share:.1f} % | {cells} | "
                  f"{sum(lost)} | {unflagged} | {np.median([r['seconds'] for r in sel]):.3f}")
            if best is None or share > best[0]:
                best = (share, f"{scale}:{test}")
    sel = [r for r in rows if f"{r['scale']}:{r['test']}" == best[1]]
    wrong = [r for r in sel if r["finger"] != oracle[r["case"]]["finger_holes"]]
    print(f"\nbest {best[1]}: wrong on {len(wrong)} clouds:")
    for r in wrong:
        print(f"  {r['case']} seed {r['seed']}: {r['finger']} finger-sized loops, oracle "
              f"{oracle[r['case']]['finger_holes']} (classes {r['classes']})"
              + ("; the resolution block flags it" if r["flagged"] else ""))
    counts = np.array([r["points"] for r in sel])
    print(f"points per cloud: median {np.median(counts):.0f} (min {counts.min()}, max "
          f"{counts.max()})")
    secs = np.array([r["seconds"] for r in sel])
    hole = np.array([r["hole_seconds"] for r in sel])
    print(f"time of {best[1]}: loops median {np.median(secs):.3f} s (max {secs.max():.2f}), of "
          f"which the empty-disc test median {np.median(hole):.3f} s (max {hole.max():.2f}); "
          f"wall {wall:.0f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(rows))


if __name__ == "__main__":
    main()
