"""Objects solved against the budget per object, as anytime planners report (issue 35): had
the run stopped after B simulated seconds on an object, would its answer hold?

Each object's hypotheses are walked in the order its run took them (the planned ones, then
the grasp search's variants), each costing what the run spent on it (every finish and escape
load, ``HypothesisRecord.run_cost``); then the confirmation of the top-ranked grasps at the
cost of its cage tests, and last the force-closure grip, where there is one, at the cost of
its search. At budget B the answer is the best of the hypotheses done by then, by score
(``evaluation.ranking.by_score``) before the confirmation and as the run ranks them
(``evaluation.ranking.ranked``) after it; it solves the object for a protocol if it holds
under it. The grip counts for DexGraspBench only, and only once the run reaches it: then it
is the answer (a run has one only where it found no cage, and ranks it first there).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..evaluation.ranking import by_score, ranked  # noqa: E402

#: The budgets (simulated s per object) the report's line gives.
REPORTED_BUDGETS = (15.0, 30.0, 60.0, 120.0, 240.0)


def anytime_points(records: list, grip=None) -> list[list]:
    """[[simulated s spent, cage solved, DexGraspBench solved], ...], one per step of an
    object's run (``records``: its simulated hypotheses in run order; ``grip``: its
    force-closure grip or None)."""
    out, spent = [], 0.0
    for k, record in enumerate(records, 1):
        spent += record.run_cost()[0]
        best = by_score(records[:k])[0]  # the confirmation comes after them all
        out.append([spent, best.held("cage"), best.held("dexgraspbench")])
    confirming = sum(r.confirmation_cost() for r in records)
    if confirming:
        best = ranked(records)[0]
        out.append([spent + confirming, best.held("cage"), best.held("dexgraspbench")])
        spent += confirming
    if grip is not None and grip.simulated:
        spent += grip.run_cost()[0]
        cage = out[-1][1] if out else False
        out.append([spent, cage, grip.held("dexgraspbench")])
    return out


def solved_at(rows: list[dict], budgets, protocol: int) -> np.ndarray:
    """(len(budgets),) objects solved at each budget: ``protocol`` 1 for the cage test, 2
    for DexGraspBench (the columns of :func:`anytime_points`)."""
    counts = np.zeros(len(budgets), int)
    for row in rows:
        steps = row.get("anytime") or []
        for i, budget in enumerate(budgets):
            done = [s for s in steps if s[0] <= budget]
            counts[i] += bool(done and done[-1][protocol])
    return counts


def budget_plot(out: Path, rows: list[dict]) -> Path:
    """``solved_vs_budget.png``: objects solved against the budget per object, both
    protocols, with the full runs' budgets marked."""
    ends = [r["anytime"][-1][0] for r in rows if r.get("anytime")]
    top = max(ends, default=REPORTED_BUDGETS[-1])
    budgets = np.geomspace(1.0, top, 200)
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for protocol, name, colour in ((1, "frictionless cage", "C0"), (2, "DexGraspBench", "C1")):
        ax.step(budgets, solved_at(rows, budgets, protocol), where="post", color=colour,
                label=name)
    if ends:
        ax.axvline(float(np.median(ends)), color="grey", ls=":", lw=1,
                   label=f"median full run ({np.median(ends):.0f} s)")
    ax.set_xscale("log")
    ax.set_xlabel("budget per object (simulated s)")
    ax.set_ylabel(f"objects solved (of {len(rows)})")
    ax.set_ylim(0, len(rows))
    ax.legend(loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / "solved_vs_budget.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def budget_lines(rows: list[dict], plot: Path) -> list[str]:
    """The report's lines on the curve: objects solved at a few budgets, and the plot."""
    if not any(r.get("anytime") for r in rows):
        return []
    ends = [r["anytime"][-1][0] for r in rows if r.get("anytime")]
    cage, dgb = (solved_at(rows, REPORTED_BUDGETS, p) for p in (1, 2))
    cells = ", ".join(f"{b:g} s: {c} / {d}" for b, c, d in zip(REPORTED_BUDGETS, cage, dgb))
    return [f"Objects solved (frictionless cage / DexGraspBench) had each run stopped after a "
            f"budget of simulated seconds per object, in the run's order: {cells}; the full "
            f"runs spent a median {np.median(ends):.0f} s (max {max(ends):.0f} s) per object "
            f"([curve]({plot.name})).", ""]
