"""Procedure 1 over a set of objects: files, folders or globs of meshes and point clouds.

Every object is read and planned first (so one progress bar counts every hypothesis),
then simulated on one engine. Each object's results go to ``<out>/<name>/`` and are
resumable; an object that cannot be read or planned is recorded as failed and the
batch goes on. ``summary.csv``, ``summary.json``, ``report.md`` and plots compare the
objects.
"""

from __future__ import annotations

import csv
import glob
import hashlib
import io
import json
import logging
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from ..config import override, table_under  # noqa: E402
from ..errors import InputFileError, one_line  # noqa: E402
from ..evaluation.ranking import ranked  # noqa: E402
from ..evaluation.records import HypothesisRecord  # noqa: E402
from ..objects import BUILTIN_OBJECTS, THIRD_PARTY_OBJECTS  # noqa: E402
from ..objects.cache import write_atomically  # noqa: E402
from ..objects.io import MESH_SUFFIXES, is_object_name  # noqa: E402
from ..objects.object_pose import POSE_FILE  # noqa: E402
from ..objects.sampling import DENSE_POINTS_CAP, PAPER_NOISE  # noqa: E402
from ..provenance import provenance, provenance_line  # noqa: E402
from ..reports.index_page import write_index  # noqa: E402
from ..reports.report import fmt, summarise  # noqa: E402
from ..runs.executors import Executor  # noqa: E402
from .config import Procedure1Config  # noqa: E402
from .manifest import ObjectEntry, read_entry  # noqa: E402
from .plan import plan_procedure1  # noqa: E402
from .run import run_planned  # noqa: E402

log = logging.getLogger(__name__)

CLOUD_SUFFIXES = (".npy", ".xyz", ".txt", ".pcd")
MODEL_FILE_SUFFIXES = (".sdf", ".urdf")
SUMMARY_FIELDS = ("object", "status", "error", "scale", "units", "object_pose", "points",
                  "sampling", "loops", "initial_poses", "rejected", "simulated", "failed",
                  "share_075", "share_100", "cage_rate", "wall_s", "why_nothing", "picked",
                  "best_picked", "not_run", "best", "best_load_g", "best_caged",
                  "best_dexgraspbench", "grip", "grip_dexgraspbench")


def expand_inputs(inputs: list[str]) -> list[str]:
    """Object names, files, folders (every mesh or cloud file inside, recursively) and
    globs, in order, each once. A pattern or folder that matches nothing is an error."""
    suffixes = set(MESH_SUFFIXES) | set(CLOUD_SUFFIXES) | set(MODEL_FILE_SUFFIXES)
    found: list[str] = []
    for spec in inputs:
        if is_object_name(spec):
            found.append(spec)
            continue
        path = Path(spec)
        if path.is_dir():
            matches = sorted(str(p) for p in path.rglob("*") if p.suffix.lower() in suffixes)
        elif any(c in spec for c in "*?["):
            matches = sorted(glob.glob(spec, recursive=True))
        elif path.is_file():
            matches = [spec]  # an unreadable one is reported as a failed object
        else:
            raise InputFileError(f"{spec}: no such file or folder, and not a built-in object "
                                 f"({', '.join(sorted(BUILTIN_OBJECTS))}) or a third-party "
                                 f"one ({', '.join(sorted(THIRD_PARTY_OBJECTS))})")
        if not matches:
            raise InputFileError(f"{spec}: matches no mesh or point cloud file "
                                 f"({', '.join(sorted(suffixes))})")
        found += matches
    return list(dict.fromkeys(found))


def _names(specs: list[str]) -> list[str]:
    """Output folder names: the file stems; files whose stems collide (``a/mug.obj`` and
    ``b/mug.obj``) each get a digest of their absolute path, so a name does not depend on
    the order of the arguments."""
    def stem(spec: str) -> str:
        return spec if is_object_name(spec) else Path(spec).stem

    counts: dict[str, int] = {}
    for spec in specs:
        counts[stem(spec)] = counts.get(stem(spec), 0) + 1
    return [stem(s) if counts[stem(s)] == 1 else
            f"{stem(s)}_{hashlib.sha1(str(Path(s).resolve()).encode()).hexdigest()[:8]}"
            for s in specs]


@dataclass
class _Planned:
    name: str
    spec: str
    src: object
    mesh: object
    plan: object
    config: Procedure1Config


def run_batch(inputs: list[str], out: str | Path, config: Procedure1Config, executor: Executor,
              *, points: int | None = None, noise: float = PAPER_NOISE, seed: int = 0,
              scale: float = 1.0, points_cap: int = DENSE_POINTS_CAP, progress: bool = True,
              units: str | None = None, voxel: float | None = None,
              max_points: int | None = None, package_paths: tuple | list = (),
              strict_paths: bool = False, table_under_each: bool = False,
              entries: list[ObjectEntry] | None = None,
              pose: str | tuple = POSE_FILE) -> Path:
    """Procedure 1 on every object of ``inputs`` (see :func:`expand_inputs`) and of
    ``entries`` (a manifest's, :func:`~.manifest.load_manifest`: each with its own name,
    units, scale and mass or density); the input options are those of
    objects.resolve_input, for every input (``points`` None: as many as show every hole
    the run's finger passes, at most ``points_cap``); ``table_under_each``: each object on
    a table under its own lowest point; ``pose``: how every input (not a manifest's entry,
    which says its own) is turned into the world.

    Returns:
        The path of ``report.md``.

    Raises:
        InputFileError: an input that names nothing, or no object could be run (the report
            is written first).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    objects = _batch_objects(inputs, entries, units=units, scale=scale, pose=pose)
    read = {"num_points": points, "noise": noise, "seed": seed, "voxel": voxel,
            "max_points": max_points, "package_paths": package_paths, "points_cap": points_cap,
            "strict_paths": strict_paths, "finger": config.grasp.planning.finger_thickness}
    rows: dict[str, dict] = {}
    planned: list[_Planned] = []
    for entry in objects:
        try:
            planned.append(_plan_one(entry, config, read, table_under_each))
        except Exception as exc:  # noqa: BLE001  (any object's failure is recorded, not fatal)
            log.warning("%s: not run: %s", entry.file, one_line(exc))
            rows[entry.name] = {"object": entry.name, "status": "failed",
                                "error": one_line(exc)}
    total = sum(len(p.plan.tasks) for p in planned)
    with tqdm(total=total, desc=f"{len(planned)} objects", unit="grasp",
              disable=not progress) as bar:
        for p in planned:
            try:
                result = run_planned(p.plan, p.src.points, p.mesh, out / p.name,
                                     config=override(p.config, object_mass=p.src.mass),
                                     executor=executor, progress=bar, label=p.name,
                                     X_WO=p.src.X_WO)
            except Exception as exc:  # noqa: BLE001  (a folder conflict, say: the batch goes on)
                log.warning("%s: not run: %s", p.spec, one_line(exc))
                rows[p.name] = {"object": p.name, "status": "failed", "error": one_line(exc)}
                continue
            write_index(out / p.name, p.name)  # the object's own page, linked from the report
            rows[p.name] = _object_row(p.name, out / p.name)
            rows[p.name].update(scale=p.src.scale, units=p.src.units,
                                object_pose=p.src.pose.how,
                                points=len(p.src.points), sampling=p.src.sampling or "",
                                why_nothing=result.why_nothing() or "",
                                not_run=result.not_run)
    ordered = [rows[e.name] for e in objects if e.name in rows]
    write_batch_summary(out, ordered, config)
    if not any(r["status"] == "done" for r in ordered):
        raise InputFileError(f"no object of the batch could be run ({len(ordered)} failed to "
                             f"read, plan or run; why: {out / 'report.md'})")
    return out / "report.md"


def _batch_objects(inputs: list[str], entries, *, units: str | None,
                   scale: float, pose: str | tuple = POSE_FILE) -> list[ObjectEntry]:
    """The inputs (with the command's units and scale) and the manifest's entries, as one
    list of entries with distinct names."""
    specs = expand_inputs(inputs) if inputs else []
    objects = [ObjectEntry(spec, name, units, scale, pose=pose) for name, spec in
               zip(_names(specs), specs)] + list(entries or [])
    names = [o.name for o in objects]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputFileError(f"two objects of the batch are named {', '.join(twice)}: give "
                             "each its own name (a manifest's name:)")
    return objects


def _plan_one(entry: ObjectEntry, config: Procedure1Config, read: dict,
              table_under_each: bool) -> _Planned:
    """Read one object as its entry says (its mass and density into the tests), make its
    contact mesh and plan it."""
    src, mesh, own = read_entry(
        entry, config, num_points=read["num_points"], noise=read["noise"], seed=read["seed"],
        voxel=read["voxel"], max_points=read["max_points"],
        package_paths=read["package_paths"], strict_paths=read["strict_paths"],
        points_cap=read["points_cap"], finger_thickness=read["finger"])
    if table_under_each:
        own = override(own, table=table_under(mesh.vertices))
    return _Planned(entry.name, entry.file, src, mesh,
                    plan_procedure1(src.points, own, entry.name), own)


def _object_row(name: str, folder: Path) -> dict:
    """One object's summary row; its wall time is the work its hypotheses took (planning and
    each simulation, summed), so a resumed batch reports the whole run's, not the rerun's."""
    m = summarise(folder)
    doc = json.loads((folder / "hypotheses.json").read_text())
    caged = [c for c in m["caged"] if c is not None]
    sims = ranked([r for r in map(HypothesisRecord.from_json, doc["hypotheses"])
                   if r.simulated])
    picks = [r.held("pick") for r in sims if r.validation and "pick" in r.validation]
    return {**_verdicts(sims, doc.get("force_closure")),
            "object": name, "status": "done", "error": "", "loops": m["loops"],
            "initial_poses": m["initial_poses"], "rejected": m["rejected"],
            "simulated": m["simulated"], "failed": m["failed"], "share_075": m["share_075"],
            "share_100": m["share_100"], "cage_rate": float(np.mean(caged)) if caged else None,
            "wall_s": m["wall_s"], "betti": doc["betti"],
            "picked": sum(picks) if picks else None,
            "best_picked": picks[0] if picks and len(picks) == len(sims) else None}


def _verdicts(ranked_sims: list[HypothesisRecord], grip: dict | None) -> dict:
    """The best-ranked grasp of an object and what the benchmark's protocols found of it
    (None where they were not run), and its force-closure grip if it has one."""
    best = ranked_sims[0] if ranked_sims else None
    grip_record = HypothesisRecord.from_json(grip) if grip else None

    def verdict(record, protocol):
        if record is None or not record.validation or protocol not in record.validation:
            return None
        return record.held(protocol)

    return {"best": best.key if best else None, "best_load_g": best.load_g if best else None,
            "best_caged": verdict(best, "cage"),
            "best_dexgraspbench": verdict(best, "dexgraspbench"),
            "grip": grip_record.key if grip_record and grip_record.simulated else None,
            "grip_dexgraspbench": verdict(grip_record, "dexgraspbench")}


def write_batch_summary(out: Path, rows: list[dict], config: Procedure1Config) -> None:
    """summary.csv, summary.json, plots and report.md of a batch."""
    write_atomically(out / "summary.json", json.dumps(
        {"config": config.to_json(), "provenance": provenance(), "objects": rows}, indent=1))
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, SUMMARY_FIELDS, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    write_atomically(out / "summary.csv", table.getvalue())
    done = [r for r in rows if r["status"] == "done"]
    plots = _batch_plots(out, done, config.test.cage)
    failed = [r for r in rows if r["status"] == "failed"]
    not_run = sum(r.get("not_run") or 0 for r in done)
    lines = [f"# Batch: {len(rows)} objects", "",
             f"{len(done)} run, {len(failed)} failed to read or plan; "
             f"{sum(r['simulated'] for r in done)} hypotheses simulated, "
             f"{sum(r['failed'] for r in done)} failed (error, timeout or dead worker)"
             + (f"; {not_run} accepted hypotheses not run (--max-hypotheses: "
                + ", ".join(f"{r['object']} {r['not_run']}" for r in done if r.get("not_run"))
                + ")" if not_run else "")
             + f"; {_minutes(sum(r.get('wall_s') or 0.0 for r in done))} of wall time over "
               "the objects run (their wall column summed).", "",
             provenance_line(), "", *_table_lines(out, done), *_solved_lines(done)]
    idle = [r for r in done if not r["simulated"]]
    if idle:
        lines += ["", "## Objects with nothing simulated", "",
                  *[f"- {r['object']}: {r.get('why_nothing') or 'see its hypotheses.csv'}"
                    + _grip_words(r) for r in idle]]
    lines += ["", *[f"![{p.stem}]({p.name})" for p in plots], ""]
    if failed:
        lines += ["## Objects not run", "", *[f"- {r['object']}: {r['error']}" for r in failed],
                  ""]
    write_atomically(out / "report.md", "\n".join(lines) + "\n")


def _solved_lines(done: list[dict]) -> list[str]:
    """With --validate: on how many objects the best-ranked grasp holds, per protocol, with
    its Wilson 95 % interval (empty without validation)."""
    from ..reports.statistics import wilson_interval

    cells = []
    for key, name in (("best_caged", "the frictionless cage"),
                      ("best_dexgraspbench", "DexGraspBench")):
        judged = [r for r in done if r.get(key) is not None]
        if not judged:
            continue
        held = sum(1 for r in judged if r[key])
        lo, hi = wilson_interval(held, len(done))
        cells.append(f"{name} {held}/{len(done)} [{100 * lo:.0f}, {100 * hi:.0f}] %")
    if not cells:
        return []
    return ["", "The best-ranked grasp holds (objects run, Wilson 95 % interval): "
            + "; ".join(cells) + "."]


def _minutes(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def _grip_words(row: dict) -> str:
    """What a row's force-closure grip adds to its line (empty without one)."""
    if not row.get("grip"):
        return ""
    held = row.get("grip_dexgraspbench")
    return ("; force-closure grip FC (not a cage)"
            + ("" if held is None else f", {'held' if held else 'not held'} by DexGraspBench"))


def _table_lines(out: Path, done: list[dict]) -> list[str]:
    """The batch report's table: one row per object run, with the best-ranked grasp and, in
    a run with --validate or --pick, what the protocols found of it."""
    pick = any(r.get("picked") is not None for r in done)  # a run with --pick
    validated = any(r.get("best_caged") is not None for r in done)  # with --validate
    lines = ["| object | points | loops | initial poses | rejected | simulated | failed | "
             "GLI >= 0.75 | GLI >= 1.0 | caged | best-ranked (escape load) | "
             + ("holds: cage / DGB | " if validated else "")
             + ("best-ranked picked (picked) | " if pick else "") + "wall |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if validated else "")
             + ("---|" if pick else "")]
    for r in done:
        page = out / r["object"] / "index.html"
        name = f"[{r['object']}]({r['object']}/index.html)" if page.exists() else r["object"]
        best = "-" if not r.get("best") else (
            f"{r['best']} ({r['best_load_g']:g} x g)" if r.get("best_load_g") is not None
            else r["best"])
        holds = "" if not validated else "| " + " / ".join(
            "-" if v is None else "yes" if v else "no"
            for v in (r.get("best_caged"), r.get("best_dexgraspbench"))) + " "
        picked = ("" if not pick else "| - " if r.get("picked") is None else
                  f"| {'yes' if r['best_picked'] else 'no'} ({r['picked']}) ")
        lines.append(f"| {name} | {r.get('points', '')} | {r['loops']} | "
                     f"{r['initial_poses']} | {r['rejected']} "
                     f"| {r['simulated']} | {r['failed']} | {fmt(r['share_075'], True)} "
                     f"| {fmt(r['share_100'], True)} | {fmt(r['cage_rate'], True)} "
                     f"| {best} {holds}{picked}| {r['wall_s']:.0f} s |")
    return lines


def _batch_plots(out: Path, rows: list[dict], cage: bool) -> list[Path]:
    if not rows:
        return []
    names = [r["object"] for r in rows]
    series = [("share_075", "share of grasps with GLI >= 0.75", True),
              ("wall_s", "wall time per object (s)", False)]
    if cage:
        series.append(("cage_rate", "share caged (no friction)", True))
    paths = []
    for key, label, is_share in series:
        fig, ax = plt.subplots(figsize=(max(5, 0.5 * len(names) + 2), 3.2))
        values = [np.nan if r[key] is None else r[key] for r in rows]
        ax.bar(range(len(names)), values)
        ax.set_xticks(range(len(names)), names, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(label)
        if is_share:
            ax.set_ylim(0, 1.05)
        fig.tight_layout()
        path = out / f"{key}_by_object.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
