"""The graded cage score against the reference cage test, from committed records.

Reads the cage-tested grasps of a committed results folder (by default the controller
ablation's, whose records carry the reference frictionless cage test,
``GraspTester.cage_test``), recomputes each grasp's escape load
(evaluation.protocols.escape_load_protocol on one grasp tester per object) from its final
state, and prints the AUROC of the escape load and of max GLI against the reference verdict,
with the median wall and simulated time of the score. ``--compare-step`` scores every grasp at
a second plant step too and compares the verdicts; ``--compare-duration`` with shorter (or
longer) ramps to the same load.

    python benchmarks/escape_load.py [--folder results/controller_ablation] [--limit N]
                                     [--compare-step 0.008] [--compare-duration 0.2]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from drake_holegrasp.evaluation.protocols import escape_load_protocol
from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
from drake_holegrasp.objects import THIRD_PARTY_OBJECTS, load_third_party, make_object
from drake_holegrasp.reports.statistics import auroc
from drake_holegrasp.runs.store import loops_of, records_of


def cage_tested(folder: Path):
    """(object name, loops by index, record) of every cage-tested simulated record."""
    for path in sorted(folder.glob("**/hypotheses.json")):
        doc = json.loads(path.read_text())
        loops = {lp.loop: np.asarray(lp.points) for lp in loops_of(doc) if lp.points}
        for r in records_of(doc):
            if r.cage is not None and r.final_state:
                yield path.parent.name, loops, r


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default="results/controller_ablation")
    parser.add_argument("--limit", type=int, default=None, help="at most N grasps")
    parser.add_argument("--compare-step", type=float, default=None, metavar="DT",
                        help="also score every grasp at this plant step (s) and compare the "
                             "verdicts (the full load held or not) and the AUROC")
    parser.add_argument("--compare-duration", type=float, default=None, metavar="S",
                        help="also score every grasp with ramps this long (s; the same full "
                             "load) and compare the verdicts and the AUROC")
    args = parser.parse_args()
    protocol = escape_load_protocol()
    second = (escape_load_protocol(duration=args.compare_duration) if args.compare_duration
              else protocol)
    testers: dict[str, GraspTester] = {}
    coarse: dict[str, GraspTester] = {}
    rows, other = [], []
    for name, loops, r in cage_tested(Path(args.folder)):
        if args.limit is not None and len(rows) >= args.limit:
            break
        if name not in testers:
            mesh = load_third_party(name) if name in THIRD_PARTY_OBJECTS else make_object(name)
            testers[name] = GraspTester(mesh)
        t0 = time.perf_counter()
        load, runs = testers[name].escape_load(protocol, HeldGrasp.of(r, loops[r.loop]))
        rows.append((load, r.max_linking, r.caged_without_friction,
                     time.perf_counter() - t0, runs.simulated_time))
        if args.compare_step or args.compare_duration:
            if name not in coarse:
                coarse[name] = (GraspTester(testers[name].mesh, time_step=args.compare_step)
                                if args.compare_step else testers[name])
            t0 = time.perf_counter()
            other.append((coarse[name].escape_load(second, HeldGrasp.of(r, loops[r.loop]))[0],
                          time.perf_counter() - t0))
        if len(rows) % 20 == 0:
            print(f"{len(rows)} grasps scored", flush=True)
    load, gli, caged, wall, sim = (np.array(c) for c in zip(*rows))
    print(f"{len(rows)} grasps from {args.folder}, {int(caged.sum())} caged (reference test)")
    print(f"AUROC against the reference cage test: escape load {auroc(load, caged):.3f}, "
          f"max GLI {auroc(gli, caged):.3f}")
    print(f"escape load per grasp: median wall {np.median(wall):.2f} s (p90 "
          f"{np.percentile(wall, 90):.2f}), median simulated {np.median(sim):.2f} s")
    for level in (1.0, 2.0, 4.0):
        held = load >= level - 1e-9
        print(f"  escape load >= {level:g} g: {int(held.sum())} grasps, "
              f"{int((held & caged).sum())} caged")
    if other:
        load2, wall2 = (np.array(c) for c in zip(*other))
        full = protocol.perturbations[0].force
        full = float(np.linalg.norm(full)) / 9.81
        same = np.mean((load >= full - 1e-9) == (load2 >= full - 1e-9))
        what = (f"at a {args.compare_step * 1e3:g} ms step" if args.compare_step else
                f"with {args.compare_duration:g} s ramps")
        print(f"{what}: the full-load verdict agrees on "
              f"{100 * same:.1f} % of {len(load)}, AUROC {auroc(load2, caged):.3f}, median "
              f"wall {np.median(wall2):.2f} s ({np.median(wall2) / np.median(wall):.2f} x), "
              f"largest load change {np.abs(load2 - load).max():.2f} g")


if __name__ == "__main__":
    main()
