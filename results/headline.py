"""The headline table of results/README.md, generated from the committed summary files.

    python results/headline.py            # print the tables
    python results/headline.py --write    # replace them in results/README.md and README.md

Every figure comes from a file in results/ (summary.json, ablation.json, baselines.json, the
adult chair's hypotheses.csv), so neither README can drift from the runs; tests/test_results.py
checks that the committed tables are the ones these files give. Standard library only.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

RESULTS = Path(__file__).resolve().parent
README = RESULTS / "README.md"
PROJECT_README = RESULTS.parent / "README.md"
START, END = "<!-- headline:start -->", "<!-- headline:end -->"
SHORT_START, SHORT_END = "<!-- readme:start -->", "<!-- readme:end -->"



def _objects(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "provenance"}


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _cage_counts(summary: dict) -> tuple[int, int]:
    """(grasps caged, grasps cage-tested) over a summary's objects."""
    flags = [c for m in _objects(summary).values() for c in m.get("caged", []) if c is not None]
    return sum(flags), len(flags)


def _sweep_cell(view: dict) -> str:
    """The partial view's sweep: in how many views (first seed) each scale finds the handle's
    loop (as experiments.partial_view.sweep_figures counts)."""
    cells = {}
    for row in view.get("sweep", []):
        scale = row.get("max_edge", "spacing")
        seeds = cells.setdefault(scale, {})
        seeds.setdefault(row.get("seed", 0), []).append(bool(row["handle_found"]))
    return "".join(f"; sweep at {scale}: the handle in {sum(first)} of {len(first)} views"
                   for scale, seeds in cells.items() for first in [seeds[min(seeds)]])


def _share_row(summary: dict) -> str:
    parts = []
    for name, m in _objects(summary).items():
        if m["simulated"]:
            parts.append(f"{name} {_pct(m['share_075'])} of {m['simulated']}")
        else:
            parts.append(f"{name}: nothing simulated ({m['rejected']} of "
                         f"{m['initial_poses']} approaches obstructed)")
    caged, tested = _cage_counts(summary)
    return "; ".join(parts) + (f"; {caged} of {tested} grasps caged" if tested else "")


def _load(name: str) -> dict:
    return json.loads((RESULTS / name).read_text())


def rows() -> list[tuple[str, str]]:
    """(set, figures) rows of the table."""
    out = []
    five = _load("five_objects/summary.json")
    loops = ", ".join(f"{n} {m['loops']}" for n, m in _objects(five).items())
    out.append(("five objects", f"{_share_row(five)}; loops: {loops}"))
    out.append(("third-party objects", _share_row(_load("real_objects/summary.json"))))
    out.append(("third-party, approach fallback",
                _share_row(_load("real_objects_fallback/summary.json"))))
    cups = _objects(_load("cup_scale/summary.json"))
    out.append(("cup scale", "; ".join(
        f"{n.removeprefix('cup_')} %: {m['loops']} loop(s), {_pct(m['share_075'])} of "
        f"{m['simulated']}" for n, m in cups.items())))
    view = _load("partial_view/summary.json")
    variants = view["variants"]
    out.append(("partial view", f"{view['points']} points, {view['loops']} loop(s), the handle "
                + ("found" if view["handle_loop"] is not None else "not found") + "; " + "; ".join(
                    f"potential on the {k}: GLI >= 1.0 in {v['count_100']} of {v['simulated']}"
                    for k, v in variants.items()) + _sweep_cell(view)))
    ablation = _load("controller_ablation/ablation.json")
    out.append(("controller ablation", "GLI >= 0.75 / >= 1.0 / caged: " + ", ".join(
        f"{row} {_pct(t['all']['share_075'])} / {_pct(t['all']['share_100'])} / "
        f"{_pct(t['all']['cage_rate'])}" for row, t in ablation.items() if row != "provenance")))
    with (RESULTS / "chair_adult" / "hypotheses.csv").open() as fh:
        chair = [r for r in csv.DictReader(fh)]
    gli = [float(r["max_linking"]) for r in chair if r["max_linking"]]
    loops_kept = len({r["loop"] for r in chair})
    out.append(("chair x1.6", f"{loops_kept} loops; {_pct(sum(g >= 0.75 for g in gli) / len(gli))}"
                f" of {len(gli)} reach GLI >= 0.75"))
    baselines = _load("baselines/baselines.json")
    methods = {m: t for m, t in baselines.items() if m not in ("provenance", "graspit")}
    text = "caged without friction, pooled: " + ", ".join(
        f"{method} {_pct(t['all']['cage_rate'])} of {t['all']['simulated']}"
        for method, t in methods.items())
    if all("top_holds" in t["all"] for t in methods.values()):
        text += "; top-ranked grasp holds on: " + ", ".join(
            f"{m} {t['all']['top_holds']} of {t['all']['objects']}" for m, t in methods.items())
    if "graspit" in baselines:
        g = baselines["graspit"]["all"]
        text += (f"; GraspIt!-style best-scored grasp holds on {g['top_holds']} of "
                 f"{g['objects']} ({g['attempts']} attempts)")
    out.append(("baselines", text))
    def share(x: dict) -> str:
        return f"{x['k']} of {x['n']} ({_pct(x['share'])}, 95 % CI {_pct(x['low'])}-" \
               f"{_pct(x['high'])})"

    bench = RESULTS / "benchmark" / "summary.json"
    if bench.exists():
        b = _load("benchmark/summary.json")["pooled"]
        out.append(("caging benchmark", f"{b['objects']} third-party objects, "
                    f"{b['simulated']} grasps; solved (best-ranked grasp holds): cage "
                    f"{share(b['cage']['solved_share'])}, DexGraspBench "
                    f"{share(b['dexgraspbench']['solved_share'])}; grasps held: cage "
                    f"{share(b['cage']['held_share'])}, DexGraspBench "
                    f"{share(b['dexgraspbench']['held_share'])}; GLI >= 1.0 precision "
                    f"{share(b['gli_precision']['share'])}" + (
                        "; AUROC against the cage test: escape load then GLI (the ranking) "
                        f"{b['auroc']['all']['escape load, then GLI']:.3f}, GLI "
                        f"{b['auroc']['all']['max GLI']:.3f}"
                        if "escape load, then GLI" in b.get("auroc", {}).get("all", {})
                        else "")))
    if (RESULTS / "benchmark_table" / "summary.json").exists():
        b = _load("benchmark_table/summary.json")["pooled"]
        out.append(("caging benchmark on a table", f"{b['objects']} objects, "
                    f"{b['simulated']} grasps; solved (best-ranked grasp holds): cage "
                    f"{share(b['cage']['solved_share'])}, DexGraspBench "
                    f"{share(b['dexgraspbench']['solved_share'])}, picked from the table "
                    f"{share(b['pick']['solved_share'])}" + (
                        "; with the force-closure grips: picked "
                        f"{share(b['grip']['pick_solved_with_grips_share'])}, DexGraspBench "
                        f"{share(b['grip']['dexgraspbench_solved_with_grips_share'])}"
                        if "pick_solved_with_grips_share" in (b.get("grip") or {}) else "")))
    if (RESULTS / "benchmark_shadow" / "summary.json").exists():
        b = _load("benchmark_shadow/summary.json")["pooled"]
        out.append(("caging benchmark with the Shadow hand", f"{b['objects']} objects, "
                    f"{b['simulated']} grasps; solved (best-ranked grasp holds): cage "
                    f"{share(b['cage']['solved_share'])}, DexGraspBench "
                    f"{share(b['dexgraspbench']['solved_share'])}; grasps held: cage "
                    f"{share(b['cage']['held_share'])}, DexGraspBench "
                    f"{share(b['dexgraspbench']['held_share'])}"))
    return out


def _caged(summary: dict) -> str:
    caged, tested = _cage_counts(summary)
    return f"{caged} of {tested} grasps caged without friction"


def short_rows() -> list[tuple[str, str]]:
    """(set, figures) rows of the project README's short table."""
    five = _load("five_objects/summary.json")
    loops = ", ".join(f"{n} {m['loops']}" for n, m in _objects(five).items())
    out = [("five objects", f"{_caged(five)}; loops: {loops}"),
           ("third-party objects", _caged(_load("real_objects/summary.json")))]
    baselines = _load("baselines/baselines.json")
    methods = {m: t["all"] for m, t in baselines.items() if m not in ("provenance", "graspit")}
    sizes = {t["simulated"] for t in methods.values()}
    each = f" of {sizes.pop()} each" if len(sizes) == 1 else ""
    text = ", ".join(f"{m} {_pct(t['cage_rate'])}" + ("" if each else f" of {t['simulated']}")
                     for m, t in methods.items()) + each
    if "graspit" in baselines and "top_holds" in methods.get("ours", {}):
        g = baselines["graspit"]["all"]
        text += (f"; GraspIt!-style best-scored grasp holds on {g['top_holds']} of "
                 f"{g['objects']} objects, ours' top-ranked on {methods['ours']['top_holds']}")
    out.append(("baselines, caged without friction", text))
    if (RESULTS / "benchmark" / "summary.json").exists():
        b = _load("benchmark/summary.json")["pooled"]
        cage, dex = b["cage"]["solved_share"], b["dexgraspbench"]["solved_share"]
        out.append((f"caging benchmark ({b['objects']} third-party objects)",
                    f"solved (best-ranked grasp holds): cage {cage['k']} "
                    f"({_pct(cage['share'])}), DexGraspBench {dex['k']} ({_pct(dex['share'])})"))
    if (RESULTS / "benchmark_table" / "summary.json").exists():
        b = _load("benchmark_table/summary.json")["pooled"]
        pick = b["pick"]["solved_share"]
        with_grips = (b.get("grip") or {}).get("pick_solved_with_grips_share")
        out.append(("the same on a table", f"best-ranked grasp picked from the table: "
                    f"{pick['k']} ({_pct(pick['share'])})" + (
                        f"; the run's answer (its force-closure grip where no grasp is "
                        f"picked) {with_grips['k']} ({_pct(with_grips['share'])})"
                        if with_grips else "")))
    if (RESULTS / "benchmark_shadow" / "summary.json").exists():
        b = _load("benchmark_shadow/summary.json")["pooled"]
        cage, dex = b["cage"]["solved_share"], b["dexgraspbench"]["solved_share"]
        out.append(("the same with the Shadow hand (`--hand shadow`)",
                    f"solved: cage {cage['k']} ({_pct(cage['share'])}), DexGraspBench "
                    f"{dex['k']} ({_pct(dex['share'])})"))
    return out


def _table(start: str, end: str, table_rows) -> str:
    lines = [start, "", "| set | figures |", "|---|---|"]
    lines += [f"| {name} | {text} |" for name, text in table_rows]
    return "\n".join(lines + ["", end])


def table() -> str:
    """results/README.md's headline table."""
    return _table(START, END, rows())


def short_table() -> str:
    """The project README's table."""
    return _table(SHORT_START, SHORT_END, short_rows())


def _replace(path: Path, start: str, end: str, text: str) -> bool:
    readme = path.read_text()
    if start not in readme or end not in readme:
        print(f"{path} has no {start} ... {end} block", file=sys.stderr)
        return False
    head, rest = readme.split(start, 1)
    path.write_text(head + text + rest.split(end, 1)[1])
    print(f"wrote the table of {path}")
    return True


def main(argv: list[str]) -> int:
    if "--write" not in argv:
        print(table() + "\n\n" + short_table())
        return 0
    ok = _replace(README, START, END, table())
    ok = _replace(PROJECT_README, SHORT_START, SHORT_END, short_table()) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
