"""The arm against the pick test: on each object of a benchmark run with the table
(``experiment benchmark --table``), the best-ranked grasp the pick test passed is executed by
the arm (evaluation.arm_pick.execute_grasp: the KUKA iiwa with the BH8-280, inverse kinematics
from a place on the table whose path keeps the arm's links 1 cm from the table and the
object) and judged by the same rule; prints each object's verdict, rise, in-hand motion and
the arm's closest pass, and the counts.

It reads each object's ``grasps.json``, which a run writes and the committed results folders
do not keep (run the benchmark with ``--table`` into the folder first).

Measured (2026-12-24, a local rerun of results/benchmark_table at commit 10d64c3): of 10
objects with a grasp the pick test passed, the arm picks 7; the other 3 (hockey-goal rim,
microwave door, plug wall) come up 0.18 m with the hand but move 2.3-4.0 cm in it (the rule's
limit is 2 cm); no grasp was out of the arm's reach.

Measured (2026-12-25, results/benchmark_table at 8fcd3fb, the arm's path now kept 1 cm clear
of the table and the object): of 16 objects with a grasp the pick test passed, the arm picks 7
(diff stand, kettle, mug, plug wall, window frame, both sashes); the counter top's grasp is out
of reach from every place tried; the other 8 come up 0.10-0.19 m but move 2.6-9.7 cm in the
hand (bike frame, hinge door, hockey rim, microwave door, racecar chassis, soccer goal) or stay
on the table (torus, hoop). Every reached path kept 11-147 mm from the table and over 2 cm from
the object. The arm replays the exported grasp as a straight approach from the pre-grasp and a
re-closing at the grasp's base pose, which is not the path the simulated hand took when the
controller moved it (the torus's hand travelled 0.47 m in its start frame); closing the fingers
one at a time, as the auto-grasp does, and commanding the spread the run commanded instead of
the measured one changed none of the 16 verdicts. Replaying the simulated path instead
(``--follow simulated``, on 11 of those objects rerun with the path kept) picks the same 3 of
them and loses the hockey rim to the arm's reach. Of the 8 failures one is the object's rest
pose: pybullet's torus stands on its rim in its model's frame and falls flat (its centre 7.6
cm down, 90 degrees over) within 2 s on the table alone, before the arm arrives; the other
objects stand still there.

Measured (2026-12-25, the table benchmark rerun at da1c51e, the arm as fixed after 62c980b:
judged by the pick test's own rule, the in-hand motion counted from 0.5 s after the lift, and
the test's 2 s hold and wrist shake added): of 16 objects with a grasp the pick test passed
(four of them force-closure grips, ranked first where the run found no cage), the arm picks
12; the counter top is out of reach; the bicycle frame and hockey rim move 83.1 and 22.0 mm in
the hand under the shake; the hoop's grip leaves it on the table. With ``--follow
simulated``: 11 of 16 (the hockey rim out of reach as well, and the torus, which falls flat on
the table by itself, falls before the slower replay closes on it). The earlier figures counted
the sag into a cage as the object leaves the table (73-86 mm on the doors and frames, which the
pick test allows up to its 10 cm lag) as a slip.

Measured (2026-12-25, results/benchmark_table rerun at 5496ba8: the pick test confirms a table
run's top grasps, the approach stops at the table, top-down grips): of 19 objects with a grasp
the pick test passed (five of them force-closure grips, four of those top-down), the arm picks
14 (diff stand, hinge door, kettle, microwave door, mug, peg ring, racecar chassis, round nut,
soccer goal, square nut, torus, window frame, both sashes); the counter top is out of reach;
the bicycle frame, hockey rim and plug wall (its grip) move 83.1, 22.0 and 32.8 mm in the hand;
the hoop's grip leaves it on the table.

Measured (2026-12-25, results/benchmark_table with every object in its settled pose, df57436:
the torus laid flat off its rim, the hoop and the handlebar turned 6 deg): of 19 objects with a
grasp the pick test passed, the arm picks 15: the same 14 objects as above (the torus now
lying flat: L00S012, 10.1 mm in the hand) and the hoop (hypothesis L00S005, which the pick test
passed; its grip no longer does); the same four fail as above.

Measured (2026-12-25, results/benchmark_table at 18cf128: top-down grips close together with
the fingertips kept level, and pinch a band where the object is wider than the open hand): of
23 objects with a grasp the pick test passed, the arm picks 18: the 15 above and the button
ring, the stop-button rim and the ring gear (their grips); not picked: the bicycle frame, the
hockey rim and the plug wall as above, and the burner rim's grip, whose palm came down 3 cm
while its fingers closed: arriving at its final pose with the fingers open puts them in the
table. With ``--follow simulated`` (the fingers closing along the simulated path) the arm
picks 19: the burner rim too, and the hockey rim's path is out of reach (as before).

    python benchmarks/arm_pick.py [--folder results/benchmark_table] [--follow simulated]
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform

from drake_holegrasp.evaluation.arm_model import ReachError
from drake_holegrasp.evaluation.arm_pick import execute_grasp
from drake_holegrasp.evaluation.arm_planning import FOLLOW_MODES
from drake_holegrasp.objects.caging_set import benchmark_object, load_benchmark_mesh


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default="results/benchmark_table")
    parser.add_argument("--follow", default="straight", choices=FOLLOW_MODES,
                        help="the straight approach, or each grasp's simulated path replayed")
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.ERROR)
    counts = {"picked": 0, "not picked": 0, "unreachable": 0}
    for path in sorted(Path(args.folder).glob("*/grasps.json")):
        doc = json.loads(path.read_text())
        passed = [g for g in doc["grasps"] if (g["quality"].get("held") or {}).get("pick")]
        if not passed or doc.get("table") is None:
            continue
        grasp, name = passed[0], path.parent.name
        t0 = time.perf_counter()
        try:
            # the mesh in its file's frame, placed as the run turned it (--object-pose)
            pick = execute_grasp(grasp, load_benchmark_mesh(benchmark_object(name)),
                                 table=doc["table"]["height"], follow=args.follow,
                                 X_WO=RigidTransform(np.asarray(doc["X_WO"], float)))
        except ReachError as exc:
            counts["unreachable"] += 1
            print(f"{name:22s} {grasp['key']}: {exc}")
            continue
        verdict = "picked" if pick.picked else "not picked"
        counts[verdict] += 1
        gap = pick.plan.clearance
        print(f"{name:22s} {grasp['key']} (rank {grasp['rank']}): {verdict}, rose "
              f"{pick.rise:.3f} m, sagged {1000 * pick.sag:.0f} mm into the hand as it left the "
              f"table, then moved {1000 * pick.in_hand_motion:.1f} mm in it; the "
              f"arm {1000 * gap.table:.0f} mm from the table, "
              + (f"{1000 * gap.object:.0f} mm" if gap.object < float("inf") else "over 20 mm")
              + f" from the object ({time.perf_counter() - t0:.1f} s)")
    print(f"{sum(counts.values())} objects with a grasp the pick test passed: "
          + ", ".join(f"{k} {v}" for k, v in counts.items()))


if __name__ == "__main__":
    main()
