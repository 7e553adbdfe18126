"""Reading results back and presenting them: per-object summaries (read from each
run's ``hypotheses.json``, so a report cannot drift from its data), the paper-style
plots, and the report sections shared by every experiment."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..runs.store import loops_of, records_of  # noqa: E402

# A final palm farther than this from the target means the approach was blocked
# (the open fingertips reach 10 cm beyond the palm).
BLOCKED_DISTANCE = 0.10


def summarise(out: Path) -> dict:
    """Numbers of one object's run, read back from its hypotheses.json."""
    doc = json.loads((out / "hypotheses.json").read_text())
    hyps = [h for h in records_of(doc) if h.segment is not None]
    simulated = [h for h in hyps if h.simulated]
    gli = np.array([h.max_linking for h in simulated])
    rejected = [h for h in hyps if not h.accepted]
    return {
        "loops": len(doc["loops"]),
        "graspable_loops": sum(1 for lp in loops_of(doc) if lp.accepted),
        "betti": doc["betti"],
        "initial_poses": len(hyps),
        "rejected": len(rejected),
        "failed": sum(1 for h in hyps if h.failed),
        "simulated": len(simulated),
        "gli": gli.tolist(),
        "median_gli": float(np.median(gli)) if len(gli) else None,
        "share_075": float((gli >= 0.75).mean()) if len(gli) else None,
        "share_100": float((gli >= 1.0).mean()) if len(gli) else None,
        "count_100": int((gli >= 1.0).sum()),
        # Read from the hypotheses, so a resumed run still reports the work it took:
        # the planning plus each simulated hypothesis's wall time, summed over workers.
        "wall_s": doc["timings"]["plan"] + sum(h.wall_time for h in simulated),
        # Why grasps fail: the hand stopped short of the target (blocked by other
        # parts on the way), or reached it but did not wrap around.
        "caged": [h.caged_without_friction for h in simulated],
        "failures": int((gli < 0.75).sum()),
        "failures_blocked": int(sum(1 for h in simulated if h.max_linking < 0.75
                                    and (h.palm_to_target_m or 0.0) > BLOCKED_DISTANCE)),
        # Reached the target and wound round it (projected windings >= 0.9), yet the
        # linking of the open control curves with the whole loop stayed low.
        "failures_wound": int(sum(1 for h in simulated if h.max_linking < 0.75
                                  and (h.palm_to_target_m or 0.0) <= BLOCKED_DISTANCE
                                  and min(h.windings) >= 0.9)),
    }



def box_plot(labels, data, path: Path, title: str, *, xlabel: str) -> None:
    """A box plot of max GLI per group, styled like the paper's figures, saved as PNG."""
    fig, ax = plt.subplots(figsize=(max(7.0, 0.45 * len(labels)), 3.6))
    present = [d if len(d) else [np.nan] for d in data]
    ax.boxplot(present, whis=(0, 100), widths=0.5)
    ax.set_xticks(range(1, len(labels) + 1), labels)
    for i, d in enumerate(data, start=1):
        ax.scatter(np.full(len(d), i) + np.random.default_rng(i).uniform(-0.12, 0.12, len(d)),
                   d, s=8, alpha=0.5, color="tab:blue")
    ax.axhline(0.75, ls="--", color="tab:orange", lw=1, label="0.75 (good)")
    ax.axhline(1.0, ls="--", color="tab:red", lw=1, label="1.0 (caging)")
    ax.set_ylabel("max Gauss linking")
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def roc_plot(scores: dict, labels, path: Path, title: str) -> None:
    """ROC curves of several scores against the same labels, AUROC in the legend.

    Args:
        scores: {name: (n,) scores}; labels: (n,) bools.
    """
    from .statistics import auroc, roc_curve

    fig, ax = plt.subplots(figsize=(4.6, 4.2))
    for name, values in scores.items():
        fpr, tpr = roc_curve(values, labels)
        area = auroc(values, labels)
        ax.plot(fpr, tpr, lw=1.5, label=f"{name} (AUROC {fmt(area)})")
    ax.plot([0, 1], [0, 1], ls=":", color="grey", lw=1)
    ax.set_xlabel("false positive rate")
    ax.set_ylabel("true positive rate")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def trace_plot(traces: dict, path: Path, title: str) -> None:
    """One grasp over time: the windings and the linking of both control curves, the
    plane distance d, the aim offset r and the collision potential c, and the phase.

    Args:
        traces: ``GraspResult.traces`` ({name: {"t": (n,), "values": (n, size)}} for
            gamma, linking and phase).
    """
    t_g, gamma = np.asarray(traces["gamma"]["t"]), np.asarray(traces["gamma"]["values"])
    t_l, link = np.asarray(traces["linking"]["t"]), np.asarray(traces["linking"]["values"])
    t_p, phase = np.asarray(traces["phase"]["t"]), np.asarray(traces["phase"]["values"])[:, 0]
    fig, axes = plt.subplots(3, 1, figsize=(7, 6.4), sharex=True,
                             gridspec_kw={"height_ratios": [3, 2, 1]})
    top, mid, low = axes
    for j, colour in enumerate(("tab:blue", "tab:green")):
        top.plot(t_g, gamma[:, j], color=colour, ls="--", label=f"winding w{j + 1}")
        top.plot(t_l, link[:, j], color=colour, label=f"GLI alpha_{j + 1}")
    top.axhline(1.0, ls=":", color="tab:red", lw=1)
    top.set_ylabel("winding / linking")
    top.legend(fontsize=8, ncol=2, loc="lower right")
    mid.plot(t_g, 100 * gamma[:, 2], label="d (cm)")
    mid.plot(t_g, 100 * gamma[:, 4], label="r (cm)")
    mid.plot(t_g, gamma[:, 3], label="c")
    mid.legend(fontsize=8, ncol=3)
    low.step(t_p, phase, where="post", color="black")
    low.set_yticks(range(6), ["track", "approach", "F1", "F2", "F3", "done"], fontsize=7)
    low.set_xlabel("simulated time (s)")
    top.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def pose_bars(labels, generated, rejected, path: Path, *, title: str) -> None:
    """Bars of initial, rejected and simulated poses per group, saved as PNG."""
    fig, ax = plt.subplots(figsize=(7, 3.2))
    x = np.arange(len(labels))
    ax.bar(x - 0.2, generated, 0.4, label="initial poses")
    ax.bar(x + 0.2, rejected, 0.4, label="rejected (obstructed)")
    ax.set_xticks(x, labels)
    ax.set_ylabel("count")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fmt(x, pct=False):
    """A figure for a report: two decimals, or a dash when there is none."""
    if x is None:
        return "n/a"
    return f"{100 * x:.0f} %" if pct else (f"{x:.2f}" if isinstance(x, float) else str(x))



def shortfall_lines(summaries: dict, names) -> list[str]:
    """Per object: does a majority reach GLI >= 0.75, and if not, by how much and why."""
    lines = ["## Against the paper's claim", "",
             "The paper reports a majority (\"large share\") of grasps with high linking.",
             "Ours:", ""]
    for n in names:
        m = summaries[n]
        if not m["simulated"]:
            lines.append(f"- {n}: no hypothesis simulated: {m['rejected']} of "
                         f"{m['initial_poses']} initial poses were rejected by the obstruction "
                         "test (the approach line meets the object farther than the clearance "
                         "from the target).")
            continue
        share = m["share_075"]
        if share > 0.5:
            verdict = "majority reached"
        elif share == 0.5:
            verdict = "exactly half: no majority"
        else:
            verdict = f"short of a majority by {100 * (0.5 - share):.0f} points"
        line = (f"- {n}: {100 * share:.0f} % of {m['simulated']} simulated grasps have max GLI "
                f">= 0.75 ({verdict})")
        if m["failures"]:
            wound = m.get("failures_wound", 0)
            rest = m["failures"] - m["failures_blocked"] - wound
            line += (f"; of the {m['failures']} below 0.75, {m['failures_blocked']} stopped with "
                     f"the palm more than {100 * BLOCKED_DISTANCE:.0f} cm from the target "
                     f"(blocked on the way by other parts of the object), {wound} reached it and "
                     "wound round it (projected windings >= 0.9) but kept a low linking with the "
                     f"whole loop (a small loop beside the open control curves), {rest} reached "
                     "it without winding round it")
        lines.append(line + ".")
    return lines + [""]


def linking_vs_caging(gli: np.ndarray, caged: np.ndarray) -> dict:
    """How well GLI thresholds predict a frictionless physics cage.

    Args:
        gli: (n,) max linking per grasp; caged: (n,) bool, caged without friction.
    """
    out = {"grasps": int(len(gli)), "caged": int(caged.sum())}
    for thr in (0.75, 1.0):
        pred = gli >= thr
        tp = int((pred & caged).sum())
        out[f"precision_{thr}"] = tp / pred.sum() if pred.sum() else None
        out[f"recall_{thr}"] = tp / caged.sum() if caged.sum() else None
    return out


def cage_section(summaries: dict, names, out: Path,
                 plot_name: str = "cage_rate_by_linking.png") -> list[str]:
    """The report's cage-test section: how well GLI predicts a frictionless cage, with its plot."""
    gli, caged = [], []
    for n in names:
        for g, c in zip(summaries[n]["gli"], summaries[n]["caged"]):
            if c is not None:
                gli.append(g)
                caged.append(bool(c))
    if not gli:
        return []
    gli, caged = np.array(gli), np.array(caged)
    stats = linking_vs_caging(gli, caged)
    bins = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.5])
    idx = np.clip(np.digitize(gli, bins) - 1, 0, len(bins) - 2)
    rate = [caged[idx == k].mean() if (idx == k).any() else np.nan for k in range(len(bins) - 1)]
    count = [int((idx == k).sum()) for k in range(len(bins) - 1)]
    fig, ax = plt.subplots(figsize=(6, 3.2))
    centres = (bins[:-1] + bins[1:]) / 2
    ax.bar(centres, rate, width=np.diff(bins) * 0.9)
    for c, r, k in zip(centres, rate, count):
        ax.text(c, (0 if np.isnan(r) else r) + 0.02, f"n={k}", ha="center", fontsize=8)
    ax.set_xlabel("max Gauss linking")
    ax.set_ylabel("share caged (no friction)")
    ax.set_ylim(0, 1.1)
    ax.set_title("Linking vs a physics cage")
    fig.tight_layout()
    fig.savefig(out / plot_name, dpi=120)
    plt.close(fig)

    def pct(x):
        return "n/a" if x is None else f"{100 * x:.0f} %"

    return ["## Linking vs a physics cage", "",
            f"{stats['grasps']} final grasps were cage-tested (hand frozen, object free, "
            "gravity along six directions, three impulses and a wrist shake, no friction); "
            f"{stats['caged']} held.", "",
            "| predictor | precision | recall |", "|---|---|---|",
            f"| GLI >= 0.75 | {pct(stats['precision_0.75'])} | {pct(stats['recall_0.75'])} |",
            f"| GLI >= 1.0 | {pct(stats['precision_1.0'])} | {pct(stats['recall_1.0'])} |",
            "", f"![cage rate by linking]({plot_name})", ""]


def common_notes() -> str:
    """The notes every report ends with: how the runs were set up."""
    return "\n".join([
        "## How to read this",
        "",
        "- The built-in objects are procedural stand-ins (the AIM@SHAPE meshes are not "
        "available), built with the paper's loop counts and 2.5 cm bars, rings and handles "
        "(the paper's proportions: a 1 cm mug handle scaled x2.5); the third-party objects "
        "come as their packages ship them, at one stated scale each.",
        "- Initial poses are the segments of the exact shortest loops (our loops are exact, "
        "ShortLoop's approximate; the segment count follows from the complex's edge length), "
        "so counts differ from the paper's with the stand-ins' sizes.",
        "- The hand is a simulated BH8-280 in Drake (hydroelastic contact, SAP), driven by the "
        "paper's Jacobian-transpose controller in topology coordinates, then auto-grasp. "
        "Linking is the Gauss linking integral of each open control curve with the closed loop; "
        "max GLI is the larger of the two.",
        "- Rejections are the obstruction test with the clearance above (the paper's 30 cm "
        "can never reject on objects of this size).",
    ]) + "\n"


def results_table(axis: str, names: list[str], summaries: dict, paper: dict) -> list[str]:
    """The per-object table of an object set, ours beside the paper's.

    Args:
        axis: the first column's header ("object", "scale").
        names: row labels, in order.
        summaries: per label, :func:`summarise`'s dict.
        paper: per label, the paper's figures as text: any of "loops", "initial_poses",
            "rejected", "notes" ("-" where it gives none).
    """
    rows = [f"| {axis} | loops (ours) | loops (paper) | initial poses (ours) | (paper) | "
            "rejected (ours) | (paper) | simulated | median max GLI | GLI >= 0.75 | "
            "GLI >= 1.0 | wall (summed) | paper notes |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in names:
        m, p = summaries[n], paper.get(n, {})
        rows.append(
            f"| {n} | {m['loops']} | {p.get('loops', '-')} | {m['initial_poses']} "
            f"| {p.get('initial_poses', '-')} | {m['rejected']} | {p.get('rejected', '-')} "
            f"| {m['simulated']} | {fmt(m['median_gli'])} | {fmt(m['share_075'], True)} "
            f"| {fmt(m['share_100'], True)} ({m['count_100']}) | {m['wall_s']:.0f} s "
            f"| {p.get('notes', '')} |")
    return rows
