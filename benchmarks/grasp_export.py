"""Do exported grasps reproduce their records? The committed five-object runs' grasps, each
exported as grasps.json has it (hand.grasp_export), written to JSON text, read back and set
on a fresh hand: its linking with the loop against the record's (within 0.01), and for
``--escape N`` grasps per object, evenly spaced, the escape load's verdict (the full 4 g held
or not) against the record's.

The loops are recomputed from the object as the runs sampled it (2100 points, 0.3 cm noise,
seed 0); the record's own state, set directly, is the oracle that they are the runs' loops.

    python benchmarks/grasp_export.py [--escape 4] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OBJECTS = ("cup", "toy", "scissors", "double_torus", "chair")
TOLERANCE = 0.01


def _linking(X, p, distal, loop_points) -> np.ndarray:
    from drake_holegrasp.hand.planning import hand_alone
    from drake_holegrasp.topology.linking import gauss_linking

    hand, context = hand_alone()
    hand.set_start(context, X)
    hand.set_positions(context, p, distal)
    return np.array([gauss_linking(c, loop_points, False, True)
                     for c in hand.control_curves(context)])


def check_object(name: str, escape: int) -> dict:
    from drake_holegrasp.config import GraspConfig
    from drake_holegrasp.evaluation.protocols import ValidationParams
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.hand.grasp_export import export_grasp, held_state
    from drake_holegrasp.hand.plant import final_grasp
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.runs.store import read_records
    from drake_holegrasp.topology import compute_loop_set

    records = [r for r in read_records(ROOT / "results" / "five_objects" / name /
                                       "hypotheses.jsonl") if r.simulated]
    src = resolve_input(name, 2100, 0.003, 0)
    loops = compute_loop_set(src.points, GraspConfig().loops).loops
    p_start = GraspConfig().controller.initial_state()
    direct_ok = export_ok = 0
    worst = 0.0
    for r in records:
        points = loops[r.loop].points
        direct = _linking(*final_grasp(r), points)
        doc = json.loads(json.dumps(export_grasp(r, p_start=p_start)))
        exported = _linking(*held_state(doc), points)
        direct_ok += bool(np.allclose(direct, r.linking, atol=TOLERANCE))
        export_ok += bool(np.allclose(exported, r.linking, atol=TOLERANCE))
        worst = max(worst, float(np.abs(exported - direct).max()))
    picked = [records[i] for i in np.linspace(0, len(records) - 1, min(escape, len(records)))
              .round().astype(int)] if escape else []
    tester, params = GraspTester(src.mesh), ValidationParams()
    same = 0
    t0 = time.perf_counter()
    for r in picked:
        doc = json.loads(json.dumps(export_grasp(r, p_start=p_start)))
        X, p, distal = held_state(doc)
        load, _ = tester.escape_load(params.escape_load(),
                                     HeldGrasp(X, p, distal, loops[r.loop].points))
        same += (load >= params.escape_max_load) == (r.load_g >= params.escape_max_load)
    return {"object": name, "grasps": len(records), "direct_within": direct_ok,
            "exported_within": export_ok, "max_export_vs_direct": worst,
            "escape_checked": len(picked), "escape_same_verdict": same,
            "escape_wall_s": time.perf_counter() - t0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--escape", type=int, default=4, help="escape loads per object")
    parser.add_argument("--json", type=Path, help="write the figures as JSON")
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.WARNING)
    rows = []
    print("object        grasps  linking within 0.01 (record set directly / exported)  "
          "max |exported - direct|  escape verdict same")
    for name in OBJECTS:
        row = check_object(name, args.escape)
        rows.append(row)
        print(f"{name:13s} {row['grasps']:6d}  {row['direct_within']:6d} / "
              f"{row['exported_within']:<6d}{'':39s}{row['max_export_vs_direct']:.1e}"
              f"{'':16s}{row['escape_same_verdict']} of {row['escape_checked']}", flush=True)
    total = {k: sum(r[k] for r in rows) for k in ("grasps", "direct_within",
                                                  "exported_within", "escape_checked",
                                                  "escape_same_verdict")}
    print(f"all: linking reproduced for {total['exported_within']} of {total['grasps']} "
          f"exported grasps ({total['direct_within']} set directly); escape-load verdict the "
          f"same for {total['escape_same_verdict']} of {total['escape_checked']}")
    if args.json:
        args.json.write_text(json.dumps({"objects": rows, "total": total}, indent=1))


if __name__ == "__main__":
    main()
