"""Why linked grasps escape: where the loop sits in the hand when the cage test starts,
and how it leaves, for every grasp that linked (max GLI >= 1) but failed the frictionless
cage test, beside the same figures of the linked grasps that held.

Per grasp, from its record (final hand state, start pose, loop, cage outcomes):

- palm to loop: the nearest loop point to the palm centre (m);
- enclosing fingers: the control curves alpha_j (Fj, palm, F3) linking the loop by 0.5 or
  more: "F1-F3 and F2-F3" when both pairs close round it;
- finger gaps: each finger's clearance from the bar (nearest distance from its link axis
  to the loop, which runs on the bar's surface, minus the finger's radius); the loosest
  finger's gap is the room the bar has before that finger stops it;
- how it left: the first failing perturbation, whether the loop unlinked from the
  fingers or left the ball around the palm, and when.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np

from ..evaluation.records import HypothesisRecord
from ..evaluation.results import Outcome
from ..runs.store import loops_of, records_of

#: A grasp is "linked" from this max GLI on (the paper's caging threshold).
LINKED = 1.0
_AXIS_SAMPLES = 8


def _hand(name: str = "bh8_280"):
    """(Hand, a context of its plant) of that hand alone, for its forward kinematics (the
    planning's cached plant; each grasp sets its own start frame and state in it)."""
    from ..hand.planning import hand_alone

    return hand_alone(name)


def _finger_axes(hand, context) -> np.ndarray:
    """(3, m, 3) points along each finger's link axes (knuckle -> distal joint -> tip)."""
    plant = hand.plant
    world = plant.world_frame()
    out = []
    for f in ("f1", "f2", "f3"):
        joints = [plant.CalcPointsPositions(context, hand.frame(name), np.zeros((3, 1)),
                                            world)[:, 0]
                  for name in (f"{f}_proximal_link", f"{f}_distal_link", f"{f}_tip")]
        t = np.linspace(0.0, 1.0, _AXIS_SAMPLES)[:, None]
        out.append(np.vstack([a + t * (b - a) for a, b in zip(joints[:-1], joints[1:])]))
    return np.array(out)


def grasp_geometry(record: HypothesisRecord, loop: np.ndarray, kinematics=None) -> dict:
    """Where the loop sits in the final hand of one record (see the module docstring)."""
    hand, context = kinematics or _hand()
    hand.set_final_grasp(context, record)
    palm = hand.palm_centre_and_normal(context)[0]
    axes = _finger_axes(hand, context)
    dist = np.linalg.norm(axes[:, :, None] - loop[None, None], axis=-1).min(axis=(1, 2))
    gaps = np.maximum(dist - hand.spec.finger_radius, 0.0)
    enclosing = [f"F{j + 1}-F3" for j, v in enumerate(record.linking or []) if abs(v) >= 0.5]
    return {"palm_to_loop": float(np.linalg.norm(loop - palm, axis=1).min()),
            "enclosing": " and ".join(enclosing) if enclosing else "none",
            "finger_gaps": gaps.tolist(), "loosest_gap": float(gaps.max())}


def frictionless_cage(record: HypothesisRecord) -> tuple[bool, list[Outcome]] | None:
    """The frictionless cage verdict of a record and its outcomes: Procedure 1's reference
    cage test or the benchmark's validation (None if neither ran)."""
    if record.cage is not None:
        return record.cage.caged_without_friction, record.cage.without_friction.outcomes
    found = (record.validation or {}).get("cage")
    return None if found is None else (found.held, found.outcomes)


def how_it_left(outcomes: list[Outcome], min_linking: float = 0.5) -> dict:
    """The first failing perturbation: its name, "unlinked" or "left the hand", when."""
    first = next((o for o in outcomes if not o.caged), None)
    if first is None:
        return {"perturbation": None, "mode": None, "time": None}
    unlinked = first.min_linking is not None and first.min_linking < min_linking
    return {"perturbation": first.name, "mode": "unlinked" if unlinked else "left the hand",
            "time": first.escape_time}


def linked_grasps(records: list[HypothesisRecord], loops: dict,
                  kinematics=None) -> list[dict]:
    """The linked, cage-tested records of one object, each as a row (JSON-ready) of its
    geometry and verdict."""
    out = []
    for r in records:
        cage = frictionless_cage(r)
        if cage is None or r.max_linking is None or r.max_linking < LINKED:
            continue
        held, outcomes = cage
        row = {"key": r.key, "max_linking": r.max_linking, "held": bool(held),
               "fingers_in_contact": int(sum(r.fingers_in_contact or []))}
        row.update(grasp_geometry(r, loops[r.loop], kinematics))
        if not held:
            row.update(how_it_left(outcomes))
        out.append(row)
    return out


def escaped_grasps(out: Path, objects, methods) -> dict:
    """{method: [linked grasp rows, with their object]} of a baselines-style folder
    (``out/<method>/<object>/hypotheses.json``; a method "" reads ``out/<object>/``)."""
    kinematics = {}  # per hand, as each run's settings name it
    rows: dict[str, list] = {m: [] for m in methods}
    for name in objects:
        for method in methods:
            path = Path(out) / method / name / "hypotheses.json"
            if not path.exists():
                continue
            doc = json.loads(path.read_text())
            hand = (((doc.get("config") or {}).get("grasp") or {}).get("scene") or {}).get(
                "hand", "bh8_280")
            if hand not in kinematics:
                kinematics[hand] = _hand(hand)
            loops = {lp.loop: np.asarray(lp.points) for lp in loops_of(doc) if lp.points}
            for row in linked_grasps(records_of(doc), loops, kinematics[hand]):
                rows[method].append({"object": name, **row})
    return rows


def _median_mm(rows, key) -> str:
    return f"{1000 * np.median([r[key] for r in rows]):.0f}" if rows else "-"


def escape_lines(rows_by_method: dict) -> list[str]:
    """The report section: linked-but-escaped grasps against linked grasps that held."""
    rows = [r for rs in rows_by_method.values() for r in rs]
    if not rows:
        return []
    esc = [r for r in rows if not r["held"]]
    held = [r for r in rows if r["held"]]
    lines = ["## Why linked grasps escape", "",
             f"{len(esc)} of {len(rows)} linked grasps (max GLI >= {LINKED}) failed the "
             "frictionless cage test. Where the loop sat when the test started (medians) "
             "and how it left:", "",
             "| | grasps | palm to loop mm | loosest finger gap mm | fingers in contact "
             "| enclosing |", "|---|---|---|---|---|---|"]
    for label, group in (("escaped", esc), ("held", held)):
        if not group:
            continue
        contact = Counter(r["fingers_in_contact"] for r in group)
        enclosing = Counter(r["enclosing"] for r in group)
        lines.append(f"| {label} | {len(group)} | {_median_mm(group, 'palm_to_loop')} "
                     f"| {_median_mm(group, 'loosest_gap')} "
                     f"| {', '.join(f'{k}: {v}' for k, v in sorted(contact.items()))} "
                     f"| {', '.join(f'{k}: {v}' for k, v in enclosing.most_common())} |")
    if esc:
        modes = Counter(r["mode"] for r in esc)
        first = Counter(r["perturbation"] for r in esc)
        lines += ["", "How they left: " + ", ".join(f"{k} {v}" for k, v in modes.most_common())
                  + "; first failing perturbation: "
                  + ", ".join(f"{k} {v}" for k, v in first.most_common()) + ".", "",
                  "| method | object | grasp | GLI | palm to loop mm | finger gaps mm "
                  "| enclosing | left by | under | at s |", "|---" * 10 + "|"]
        for method, group in rows_by_method.items():
            for r in group:
                if r["held"]:
                    continue
                gaps = " / ".join(f"{1000 * g:.0f}" for g in r["finger_gaps"])
                lines.append(f"| {method} | {r['object']} | {r['key']} | {r['max_linking']:.2f} "
                             f"| {1000 * r['palm_to_loop']:.0f} | {gaps} | {r['enclosing']} "
                             f"| {r['mode']} | {r['perturbation']} | {r['time']:.2f} |")
    return lines
