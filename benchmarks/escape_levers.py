"""Cheaper escape loads, measured against the reference (issue 36's levers), from committed
records.

For the cage-tested grasps of a committed folder (as ``benchmarks/escape_load.py`` reads
them), each grasp's escape load is computed the reference way (``GraspTester`` at the 4 ms
step, fingers locked, the base on its PD drives) and by each lever, back to back on the same
grasp, and the script prints per lever: the wall time against the reference's (sum and
median of the per-grasp ratios), the share of grasps whose full-load verdict (4 x g held or
not) agrees, the share whose load is equal, and the AUROC of the load against the reference
cage test's verdict beside the reference's.

Levers:
- ``step8``: an 8 ms plant step for the test plant;
- ``locked-base``: the hand's base joints locked as well as its fingers (a frozen hand);
- ``similar``, ``lagged``: Drake's other SAP-family discrete contact approximations;
- ``in-turns``: the six ramps advanced a check at a time in turns, all stopped at the first
  escape (the order that releases first, for free).

    python benchmarks/escape_levers.py [--folder results/controller_ablation] [--limit 30]
                                       [--levers step8 locked-base similar lagged in-turns]
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np
from escape_load import cage_tested
from pydrake.systems.analysis import Simulator

from drake_holegrasp.evaluation.perturbation_run import PerturbationRun
from drake_holegrasp.evaluation.protocols import escape_load_of, escape_load_protocol
from drake_holegrasp.evaluation.results import ProtocolResult
from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
from drake_holegrasp.hand.layout import BASE_JOINTS
from drake_holegrasp.objects import THIRD_PARTY_OBJECTS, load_third_party, make_object
from drake_holegrasp.reports.statistics import auroc

LEVERS = ("step8", "locked-base", "similar", "lagged", "in-turns")


class LockedBaseTester(GraspTester):
    """The tester with the hand's base joints locked too (the fingers already are)."""

    def _start(self, protocol, pert, grasp):
        setup, pc = super()._start(protocol, pert, grasp)
        for name in BASE_JOINTS:
            setup.scene.plant.GetJointByName(name, setup.scene.hand.instance).Lock(pc)
        setup.simulator.Initialize()
        return setup, pc


class InTurnsTester(GraspTester):
    """The six ramps on six simulators of the one diagram, a check at a time in turns."""

    def escape_load(self, protocol, grasp):
        t0 = time.perf_counter()
        setup = self._setup(protocol)
        runs = []
        for k, pert in enumerate(protocol.perturbations):
            if k not in self._lanes:
                self._lanes[k] = Simulator(setup.diagram)
            setup.simulator = self._lanes[k]
            self._start(protocol, pert, grasp)
            runs.append(PerturbationRun(protocol, pert, setup, simulator=setup.simulator,
                                        loop=grasp.loop, early=False))
        while not all(r.done for r in runs):
            for run in (r for r in runs if not r.done):
                run.advance()
                if run.escape is not None:
                    for other in runs:
                        other.stop_at(run.escape)
        result = ProtocolResult(protocol.name, [r.outcome() for r in runs],
                                simulated_time=sum(r.t for r in runs))
        result.wall_time = time.perf_counter() - t0
        return escape_load_of(result, protocol), result

    def __init__(self, mesh):
        super().__init__(mesh)
        self._lanes: dict = {}


def lever_tester(lever: str, mesh) -> GraspTester:
    if lever == "step8":
        return GraspTester(mesh, time_step=0.008)
    if lever == "locked-base":
        return LockedBaseTester(mesh)
    if lever in ("similar", "lagged"):
        return GraspTester(mesh, contact_approximation=lever)
    return InTurnsTester(mesh)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default="results/controller_ablation")
    parser.add_argument("--limit", type=int, default=30, help="grasps")
    parser.add_argument("--levers", nargs="+", default=list(LEVERS), choices=LEVERS)
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.WARNING)
    protocol = escape_load_protocol()
    full = float(np.linalg.norm(protocol.perturbations[0].force)) / 9.81
    testers: dict = {}
    rows: list = []
    for name, loops, r in cage_tested(Path(args.folder)):
        if len(rows) >= args.limit:
            break
        if name not in testers:
            mesh = load_third_party(name) if name in THIRD_PARTY_OBJECTS else make_object(name)
            testers[name] = {"reference": GraspTester(mesh),
                             **{lv: lever_tester(lv, mesh) for lv in args.levers}}
        held = HeldGrasp.of(r, loops[r.loop])
        row = {"caged": bool(r.caged_without_friction)}
        for key, tester in testers[name].items():
            t0 = time.perf_counter()
            row[key] = (tester.escape_load(protocol, held)[0], time.perf_counter() - t0)
        rows.append(row)
    caged = np.array([row["caged"] for row in rows])
    ref = np.array([row["reference"][0] for row in rows])
    ref_wall = np.array([row["reference"][1] for row in rows])
    print(f"{len(rows)} grasps of {args.folder}; reference: AUROC {auroc(ref, caged):.3f}, "
          f"median wall {np.median(ref_wall):.2f} s")
    for lever in args.levers:
        load = np.array([row[lever][0] for row in rows])
        wall = np.array([row[lever][1] for row in rows])
        agree = np.mean((load >= full - 1e-9) == (ref >= full - 1e-9))
        print(f"{lever:12s} time x{wall.sum() / ref_wall.sum():.2f} (median per grasp "
              f"x{np.median(wall / ref_wall):.2f}); full-load verdict agrees on "
              f"{100 * agree:.1f} %, load equal on {100 * np.mean(np.abs(load - ref) < 1e-6):.1f} "
              f"%; AUROC {auroc(load, caged):.3f}")


if __name__ == "__main__":
    main()
