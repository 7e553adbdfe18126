"""The caging benchmark's pooled figures: shares with their Wilson intervals, the grips',
the scores' AUROCs against the frictionless cage test (maths on a benchmark's rows;
:mod:`.caging_report` words and draws them)."""

from __future__ import annotations

import numpy as np

from ..reports.statistics import auroc, lexicographic_scores, wilson_interval

#: The benchmark's two validations, by the name their results have in a record.
PROTOCOLS = ("cage", "dexgraspbench")
#: The pick test, in a benchmark run with the table (``--table``).
PICK = "pick"
HEADERS = {"cage": "frictionless cage", "dexgraspbench": "DexGraspBench",
           "pick": "picked from the table"}


def protocols_of(rows: list[dict]) -> tuple[str, ...]:
    """The protocols a benchmark's rows hold: the two, and the pick test where it ran."""
    return PROTOCOLS + ((PICK,) if any(PICK in r for r in rows) else ())


def pooled(rows: list[dict]) -> dict:
    """Pooled figures over objects and grasps, each share with its Wilson 95 % interval."""
    done = [r for r in rows if r["status"] == "done"]
    n_obj = len(rows)
    sims = sum(r["simulated"] for r in done)
    out = {"objects": n_obj, "packages": sorted({r["package"] for r in rows}),
           "simulated": sims, "objects_with_grasps": sum(1 for r in done if r["simulated"])}
    for p in protocols_of(done):
        runs = [r for r in done if p in r]
        solved = sum(1 for r in runs if r[p]["solved"])
        any_ = sum(1 for r in runs if r[p]["any"])
        held = sum(r[p]["held"] for r in runs)
        modes = {m: sum(r[p]["modes"][m] for r in runs)
                 for m in ("held", "blocked", "unlinked", "escaped")}
        by_gli = sum(1 for r in runs if r[p]["solved_by_gli"])
        out[p] = {"solved": solved, "any": any_, "held": held,
                  "solved_share": _share(solved, n_obj), "any_share": _share(any_, n_obj),
                  "solved_by_gli_share": _share(by_gli, n_obj),
                  "held_share": _share(held, sims), "modes": modes}
    pairs = [tuple(x) for r in done for x in r["gli_caged"]]
    linked = [caged for gli, caged in pairs if gli >= 1.0]
    out["gli_precision"] = {"predicted": len(linked), "caged": sum(linked),
                            "share": _share(sum(linked), len(linked))}
    out["auroc"] = score_aurocs(done)
    out["not_run"] = {r["object"]: r.get("why_nothing") for r in rows if not r["simulated"]}
    out["grip"] = grip_figures(done, n_obj)
    confirmed = [r["confirmation"] for r in done if (r.get("confirmation") or {}).get("tested")]
    out["confirmation"] = {"objects": len(confirmed),
                           "tested": sum(c["tested"] for c in confirmed),
                           "caged": sum(1 for c in confirmed if c["caged"]),
                           "sim_s": float(sum(c["sim_s"] for c in confirmed)),
                           "test": next((c["test"] for c in confirmed if "test" in c), "cage")}
    searches = [r["search"] for r in done if r.get("search")]
    out["search"] = {"objects": len(searches), "run": sum(s["run"] for s in searches),
                     "spent_s": float(sum(s["spent"] for s in searches)),
                     "stopped_held": sum(1 for s in searches if s["stopped"] == "held"),
                     "after_confirmation": sum(1 for s in searches
                                               if s.get("why") == "no confirmed cage"),
                     "budget": searches[0]["budget"] if searches else None}
    firsts = [r["first_hold"] for r in done if r.get("first_hold")]
    out["first_hold"] = {"objects": len(firsts),
                         "median_wall_s": float(np.median([f["wall_s"] for f in firsts]))
                         if firsts else None,
                         "median_sim_s": float(np.median([f["sim_s"] for f in firsts]))
                         if firsts else None}
    return out


def grip_figures(done: list[dict], n_obj: int) -> dict:
    """The force-closure grips of the objects the runs found no cage on: how many, how many
    hold DexGraspBench's test (and the pick test, where it ran), and those protocols' solved
    shares with them: an object with a grip is solved when the grip holds (it ranks first
    where the run found no cage), any other when its best-ranked grasp does. They never
    count for the cage test."""
    grips = [r["grip"] for r in done if r.get("grip")]
    out = {"objects": len(grips), "simulated": sum(1 for g in grips if g["simulated"]),
           "median_sim_s": float(np.median([g["sim_s"] for g in grips])) if grips else None,
           "with_hypotheses": sum(1 for r in done if r.get("grip") and r.get("simulated")),
           "top_down": sum(1 for g in grips if g.get("top_down")),
           "top_down_picked": sum(1 for g in grips
                                  if g.get("top_down") and g["held"].get("pick"))}
    ran_pick = any("pick" in r for r in done)
    for protocol in ("dexgraspbench",) + (("pick",) if ran_pick else ()):
        held = sum(1 for g in grips if g["held"].get(protocol))
        solved = sum(1 for r in done if _answer_holds(r, protocol))
        out.update({f"{protocol}_held": held, f"{protocol}_solved_with_grips": solved,
                    f"{protocol}_solved_with_grips_share": _share(solved, n_obj)})
    return out


def _answer_holds(row: dict, protocol: str) -> bool:
    """Whether the run's first-ranked grasp holds ``protocol``: its simulated grip where it
    has one, else its best-ranked hypothesis."""
    grip = row.get("grip") or {}
    if grip.get("simulated"):
        return bool(grip["held"].get(protocol))
    return bool(row.get(protocol, {}).get("solved"))


def cage_scores(rows: list[dict]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The scores of every simulated grasp of ``rows`` and whether each was caged: Procedure
    1's ranking (escape load, then GLI) and the escape load alone where every grasp was
    scored, and GLI. Returns ({name: (n,)}, caged (n,))."""
    load = [x[0] for r in rows for x in r["load_caged"]]
    gli = np.array([g for r in rows for g, _ in r["gli_caged"]], float)
    caged = np.array([c for r in rows for _, c in r["gli_caged"]], bool)
    scores = {"max GLI": gli}
    if load and None not in load:
        scores = {"escape load, then GLI": lexicographic_scores(list(zip(load, gli))),
                  "escape load": np.array(load, float), **scores}
    return scores, caged


def score_aurocs(rows: list[dict]) -> dict:
    """AUROC against the frictionless cage test, over every simulated grasp of ``rows``
    and over the linked ones (GLI >= 1), of each of :func:`cage_scores`."""
    scores, caged = cage_scores(rows)
    linked = scores["max GLI"] >= 1.0
    return {"grasps": len(caged), "linked": int(linked.sum()),
            "all": {k: auroc(v, caged) for k, v in scores.items()},
            "linked_only": {k: auroc(v[linked], caged[linked]) for k, v in scores.items()}}


def _share(k: int, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "share": k / n if n else None, "low": lo, "high": hi}
