"""Where a physics test's time goes, on the one grasp tester (evaluation.tester.GraspTester).

For cage-tested grasps of a committed results folder (their final states, as benchmarks/
escape_load.py reads them), runs the escape load (the score Procedure 1 gives every grasp)
and, with ``--protocols``, the benchmark's cage and DexGraspBench protocols, under cProfile,
and prints per grasp and in total:

- set-up: building the test diagrams (once per object and protocol setting);
- stepping: ``Simulator.AdvanceTo`` (the discrete plant's steps: contact geometry and SAP);
- of which contact geometry: ``ComputeContactSurfaces`` timed at the held pose, times the
  number of steps taken (an estimate: the surfaces at rest stand for those in motion);
- checks: the verdict checks between advances (the loop's pose, the control curves, GLI);
- the rest: resetting the context, the hold source's outputs, Python around them.

    python benchmarks/tester_profile.py [--folder results/controller_ablation/ours]
                                        [--limit 10] [--protocols]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import logging
import pstats
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import HydroelasticContactRepresentation

from drake_holegrasp.evaluation.protocols import (
    cage_protocol,
    dexgraspbench_protocol,
    escape_load_protocol,
)
from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
from drake_holegrasp.objects import THIRD_PARTY_OBJECTS, load_third_party, make_object
from drake_holegrasp.runs.store import loops_of, records_of


def cage_tested(folder: Path, limit: int):
    """(object name, held grasp) of up to ``limit`` cage-tested grasps, spread over objects."""
    found = []
    for path in sorted(folder.glob("**/hypotheses.json")):
        doc = json.loads(path.read_text())
        loops = {lp.loop: np.asarray(lp.points) for lp in loops_of(doc) if lp.points}
        found.append([(path.parent.name, HeldGrasp.of(r, loops[r.loop]))
                      for r in records_of(doc) if r.cage is not None and r.final_state])
    out = []
    while len(out) < limit and any(found):
        for grasps in found:
            if grasps and len(out) < limit:
                out.append(grasps.pop(0))
    return out


def _cumulative(stats: pstats.Stats, name: str) -> float:
    """Seconds in the functions called ``name`` (a built-in's profile name holds it)."""
    return sum(v[3] for k, v in stats.stats.items()
               if k[2] == name or k[2].startswith("<") and k[2].endswith(f".{name}>"))


def contact_geometry_ms(tester: GraspTester, protocol, grasp: HeldGrasp, calls: int = 20) -> float:
    """Milliseconds of one ComputeContactSurfaces at the grasp's held pose."""
    setup, _ = tester._start(protocol, protocol.perturbations[0], grasp)
    root = setup.simulator.get_context()
    graph = setup.scene.scene_graph
    query = graph.get_query_output_port().Eval(graph.GetMyContextFromRoot(root))
    t0 = time.perf_counter()
    for _ in range(calls):
        query.ComputeContactSurfaces(HydroelasticContactRepresentation.kPolygon)
    return 1e3 * (time.perf_counter() - t0) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default="results/controller_ablation/ours")
    parser.add_argument("--limit", type=int, default=10, help="grasps to profile")
    parser.add_argument("--protocols", action="store_true",
                        help="also the benchmark's cage and DexGraspBench protocols")
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.WARNING)
    grasps = cage_tested(Path(args.folder), args.limit)
    testers: dict[str, GraspTester] = {}
    totals = dict.fromkeys(("wall", "setup", "advance", "geometry", "checks", "simulated"), 0.0)
    steps = 0
    print(f"{len(grasps)} grasps from {args.folder}")
    print("grasp                 wall s  set-up  stepping  (contact geometry)  checks  rest   "
          "simulated s  ms/step")
    for name, grasp in grasps:
        if name not in testers:
            testers[name] = GraspTester(load_third_party(name) if name in THIRD_PARTY_OBJECTS
                                        else make_object(name))
        tester = testers[name]
        protocols = [escape_load_protocol()]
        if args.protocols:
            protocols += [cage_protocol(tester.mass), dexgraspbench_protocol()]
        profile = cProfile.Profile()
        t0 = time.perf_counter()
        profile.enable()
        simulated = 0.0
        for protocol in protocols:
            if protocol.name == "escape_load":
                simulated += tester.escape_load(protocol, grasp)[1].simulated_time
            else:
                simulated += tester.run(protocol, grasp).simulated_time
        profile.disable()
        wall = time.perf_counter() - t0
        stats = pstats.Stats(profile)
        setup, advance = _cumulative(stats, "_setup"), _cumulative(stats, "AdvanceTo")
        checks = _cumulative(stats, "_check")
        n = round(simulated / protocols[0].time_step)  # every protocol's step is the same
        geometry = contact_geometry_ms(tester, protocols[0], grasp) * n / 1e3
        rest = wall - setup - advance - checks
        print(f"{name[:20]:<20}  {wall:6.2f}  {setup:6.2f}  {advance:8.2f}  ({geometry:17.2f})  "
              f"{checks:6.2f}  {rest:5.2f}  {simulated:11.2f}  {1e3 * advance / max(n, 1):7.2f}")
        for key, value in (("wall", wall), ("setup", setup), ("advance", advance),
                           ("geometry", geometry), ("checks", checks), ("simulated", simulated)):
            totals[key] += value
        steps += n
    w = totals["wall"]
    print(f"\ntotal {w:.1f} s: set-up {100 * totals['setup'] / w:.0f} %, stepping "
          f"{100 * totals['advance'] / w:.0f} % (contact geometry about "
          f"{100 * totals['geometry'] / w:.0f} %), checks {100 * totals['checks'] / w:.0f} %, "
          f"the rest {100 * (w - totals['setup'] - totals['advance'] - totals['checks']) / w:.0f}"
          f" %; {totals['simulated']:.1f} s simulated in {steps} steps, "
          f"{1e3 * totals['advance'] / max(steps, 1):.2f} ms a step, real-time factor "
          f"{totals['simulated'] / w:.2f}")


if __name__ == "__main__":
    main()
