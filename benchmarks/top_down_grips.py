"""Top-down grips from the table, over several search seeds (issue 37): on each object of the
caging benchmark resting on its table in its settled pose, only the top-down part of the
force-closure grip search (procedure1.grip: one task per curl, each the default budget's
share), its best attempt judged by the pick test and DexGraspBench's protocol. Prints per
object, for each seed, the best attempt's epsilon and the two verdicts, and per object and in
all how many seeds' grips were picked, so that a change to the top-down attempts is judged over
seeds and not on one search's few attempts.

Objects: by default those whose best-ranked grasp the committed table run
(``results/benchmark_table``) has its confirmation not pick (the objects a grip is for).

Measured (2026-12-25, 3 seeds, the 18 objects a grip went to in results/benchmark_table at
391bae8): 27 of 54 grips picked, 11 objects picked on at least one seed (peg ring, stop-button
rim, plug wall, ring gear, diff stand, square nut and burner rim on all three; button ring and
hoop on two, drawer pull and racecar chassis on one); 324 s of worker time on 2 workers. A
variant over the middle of the object's footprint, the fingers closing across its narrowest
width or (where it fits too) its length within 15 deg, instead of at a random roll over the
vertices' mean: 25 of 54 and 10 objects (the drawer pull on two seeds, the hoop on none, the
ring gear on two); not kept.

    python benchmarks/top_down_grips.py [--seeds 3] [--objects NAME ...] [--workers 2]
        [--per-curl S] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

FOLDER = Path(__file__).resolve().parent.parent / "results" / "benchmark_table"


def grip_objects(folder: Path = FOLDER) -> list[str]:
    """The objects of a table run whose first-ranked answer is a force-closure grip."""
    summary = json.loads((folder / "summary.json").read_text())
    return [o["object"] for o in summary["objects"] if o.get("grip")]


def judge(task: tuple) -> dict:
    """One object, one seed (and the simulated s per curl, None: the default budget's
    share): the top-down parts of the grip search and its best judged."""
    from drake_holegrasp.config import override, table_under
    from drake_holegrasp.objects.caging_set import benchmark_object, load_benchmark_mesh
    from drake_holegrasp.objects.object_pose import object_pose
    from drake_holegrasp.objects.sampling import sample_surface
    from drake_holegrasp.procedure1 import grip as G
    from drake_holegrasp.procedure1 import top_down as T
    from drake_holegrasp.procedure1 import worker as W
    from drake_holegrasp.procedure1.config import Procedure1Config

    logging.getLogger("drake").setLevel(logging.ERROR)
    name, seed, per_curl = task
    t0 = time.perf_counter()
    mesh = load_benchmark_mesh(benchmark_object(name))
    mesh = object_pose("settled", mesh, None).turn(mesh)
    points = sample_surface(mesh, 2100, noise=0.003, seed=0)
    config = override(Procedure1Config(), table=table_under(mesh.vertices), pick=True,
                      validate=True)
    W.init_worker(W.WorkerSetup(points, np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                G.girth_loops(mesh), config))
    budget = config.grip.force_closure_budget
    share = per_curl or budget / (len(G.PRESHAPE_SPREADS) + len(T.TOP_DOWN_CURLS))
    try:
        parts = [W.search_grip((0, share, seed, c)) for c in range(len(T.TOP_DOWN_CURLS))]
    except RuntimeError as exc:  # a simulation that fails: said, and counted as no grip
        return {"object": name, "seed": seed, "epsilon": 0.0, "attempts": None, "held": {},
                "error": str(exc).splitlines()[0], "wall_s": time.perf_counter() - t0}
    record = W.judge_grip(G.grip_record(parts, budget=budget, seed=seed,
                                        table=config.grasp.scene.table))
    held = {k: bool(v.held) for k, v in (record.validation or {}).items()}
    return {"object": name, "seed": seed, "epsilon": record.grip["epsilon"],
            "attempts": record.grip["attempts"], "held": held,
            "wall_s": time.perf_counter() - t0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--objects", nargs="*")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--per-curl", type=float, help="simulated s per curl (default: the "
                        "grip budget's share, as a run gives it)")
    parser.add_argument("--json", type=Path, help="write every result here")
    args = parser.parse_args()
    names = args.objects or grip_objects()
    tasks = [(n, s, args.per_curl) for n in names for s in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(judge, tasks))
    picked_total = 0
    for name in names:
        rows = [r for r in results if r["object"] == name]
        picked = sum(r["held"].get("pick", False) for r in rows)
        picked_total += picked
        cells = ", ".join(f"{r['epsilon']:.3f} {'P' if r['held'].get('pick') else '-'}"
                          f"{'D' if r['held'].get('dexgraspbench') else '-'}" for r in rows)
        print(f"{name:22s} picked {picked}/{len(rows)}  [{cells}]")
        for r in rows:
            if r.get("error"):
                print(f"  seed {r['seed']} failed: {r['error']}")
    objects = sum(any(r["held"].get("pick") for r in results if r["object"] == n) for n in names)
    print(f"{len(names)} objects x {args.seeds} seeds: {picked_total} of {len(tasks)} grips "
          f"picked; {objects} objects picked on at least one seed; "
          f"{sum(r['wall_s'] for r in results):.0f} s of worker time")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
