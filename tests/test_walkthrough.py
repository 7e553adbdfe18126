"""A new user's walk-through (issue 40's target), from the command line as a user types it: a
mesh of their own in millimetres, a URDF model with a millimetre mesh and a built-in object in
one manifest; the benchmark's protocols and a validated batch on it; every page they write
opened in headless Chromium, its links followed; and every message held against what the
issue lists a new user tripping over (a wrong or missing name list, settings said to be the
defaults when they are not, "4 g" for a load, "hole aperture" for a radius, Meshcat announced
by commands that show nothing, a takeover warning after a clean finish, counts that leave
hypotheses out, "1 hypotheses").

The quick walk (CI) runs one hypothesis per object with small search and grip budgets; the
slow one (``-m slow``) runs the benchmark's own settings and the cup."""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from conftest import RING_URDF, headless_dom

QUICK = ("test:\n  confirm_top: 1\ngrip:\n  force_closure_budget: 3.0\n"
         "search:\n  search_budget: 10.0\n")
#: What the issue found a new user reading, that no command may print or write again.
NEVER = {
    "Meshcat listening": re.compile(r"Meshcat (is )?listening", re.I),
    "a load in grams ('4 g')": re.compile(r"\b\d+(\.\d+)? g\)|escape load \d+(\.\d+)? g\b"),
    "'hole aperture' for a radius": re.compile(r"hole aperture(?! radius)"),
    "a takeover warning": re.compile(r"taking (the folder )?over", re.I),
    "'1 hypotheses'": re.compile(r"\b1 hypotheses\b"),
    "a traceback": re.compile(r"Traceback \(most recent call last\)"),
}


def holegrasp(*args: str, cwd: Path, ok: bool = True) -> str:
    """Run the command line as a user would; its stdout and stderr together."""
    proc = subprocess.run([sys.executable, "-m", "drake_holegrasp.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=1500)
    text = proc.stdout + proc.stderr
    assert (proc.returncode == 0) == ok, text[-3000:]
    return text


def the_users_folder(root: Path, built_in: str) -> Path:
    """Their files: an STL in mm, a URDF whose mesh is in mm, a manifest naming a built-in."""
    import trimesh

    from drake_holegrasp.objects import make_object

    mm = make_object("torus")
    mm.apply_scale(1000.0)
    mm.export(root / "ring_mm.stl")
    mm.export(root / "torus_mm.obj")
    trimesh.creation.box((80.0, 50.0, 30.0)).export(root / "block_mm.stl")  # no hole at all
    (root / "ring.urdf").write_text(RING_URDF)
    (root / "mine.yaml").write_text(
        "objects:\n  - {file: ring_mm.stl, units: mm, mass: 0.3, name: my_ring}\n"
        f"  - {{file: ring.urdf, name: urdf_ring}}\n  - {{file: {built_in}}}\n")
    (root / "quick.yaml").write_text(QUICK)
    return root


def walk(root: Path, *, quick: bool) -> dict[str, str]:
    """Every command of the walk, by step; what each printed."""
    budgets = ["--max-hypotheses", "1"] if quick else []
    out = {"help": holegrasp("experiment", "--help", cwd=root),
           "benchmark help": holegrasp("experiment", "benchmark", "--help", cwd=root),
           "a file by name": holegrasp("experiment", "benchmark", "--objects", "ring_mm.stl",
                                       "--out", "x", cwd=root, ok=False),
           "a name not in the manifest": holegrasp(
               "experiment", "benchmark", "--objects-from", "mine.yaml", "--objects", "mug",
               "--out", "x", cwd=root, ok=False),
           "a bad manifest": _bad_manifest(root),
           "loops": holegrasp("loops", "ring_mm.stl", "--units", "mm", cwd=root),
           "grasp": holegrasp("grasp", "ring_mm.stl", "--units", "mm", "--json", "g.json",
                              cwd=root)}
    one = ["hypotheses", "block_mm.stl", "--units", "mm", "--out", "block", "--validate",
           *(["--force-closure-budget", "3"] if quick else [])]
    out["an object with no hole"] = holegrasp(*one, cwd=root)
    out["an object with no hole, again"] = holegrasp(*one, cwd=root)
    out["benchmark"] = holegrasp("experiment", "benchmark", "--objects-from", "mine.yaml",
                                 "--out", "bench", "--workers", "2", *budgets,
                                 *(["--config", "quick.yaml"] if quick else []), cwd=root)
    batch = ["batch", "--manifest", "mine.yaml", "--validate", "--out", "batch",
             "--workers", "2", *budgets,
             *(["--search-budget", "10", "--force-closure-budget", "3"] if quick else [])]
    out["batch"] = holegrasp(*batch, cwd=root)
    out["batch again"] = holegrasp(*batch, cwd=root)
    return out


def _bad_manifest(root: Path) -> str:
    (root / "bad.yaml").write_text(
        "objects:\n  - {file: missing.stl}\n  - {file: ring_mm.stl, units: inch}\n"
        "  - {file: ring.urdf, mass: -1}\n  - {file: ring_mm.stl, name: r, colour: red}\n"
        "  - {file: torus, name: r}\n")
    return holegrasp("batch", "--manifest", "bad.yaml", "--out", "never", cwd=root, ok=False)


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("href", "src") and value:
                self.links.append(value)


def local_links(html: str) -> list[str]:
    """The page's links to files beside it (not data: URIs, anchors or the web)."""
    parser = _Links()
    parser.feed(html)
    return [unquote(urlparse(link).path) for link in parser.links
            if not urlparse(link).scheme and not link.startswith("#") and urlparse(link).path]


def rendered(page: Path, profile: Path) -> str:
    """The page's DOM after headless Chromium has run its scripts."""
    dom, stderr = headless_dom(page, profile)
    assert "<body" in dom, stderr[-1500:]
    return dom


def check_the_walk(root: Path, said: dict[str, str], names: list[str], *, quick: bool) -> None:
    """Everything the issue's list says a new user must not meet, on one walk."""
    assert said["help"] != said["benchmark help"]
    assert "--objects-from" in said["benchmark help"]
    # a file where a name goes: the names there are, and where a file goes
    assert "its objects are: " in said["a file by name"] and "mug_pb" in said["a file by name"]
    assert "--objects-from" in said["a file by name"]
    assert f"its objects are: {', '.join(names)}" in said["a name not in the manifest"]
    assert not (root / "x").exists()
    problems = [ln for ln in said["a bad manifest"].splitlines() if "manifest bad.yaml: " in ln]
    assert len(problems) == 5, said["a bad manifest"]  # one line per problem, before any work
    for entry in ("entry 1 (missing.stl)", "entry 2", "entry 3", "entry 4", "the name r"):
        assert any(entry in ln for ln in problems), entry
    assert not (root / "never").exists()
    for step, text in said.items():
        for what, pattern in NEVER.items():
            assert not pattern.search(text), f"{step} printed {what}: {pattern.search(text)}"
    assert "hole aperture radius" in said["loops"]  # a radius, named so
    assert said["grasp"].strip().splitlines()[-2].startswith("verdict: ")  # then "wrote g.json"
    nothing = said["an object with no hole"]
    assert "0 loop(s)" in nothing and "no linked grasp" in nothing
    assert "best-ranked" not in nothing  # no caging grasp, so none is "best-ranked"
    assert "best_gli=" in said["benchmark"] and "max_gli=" not in said["benchmark"]

    bench = root / "bench"
    report = (bench / "report.md").read_text()
    for what, pattern in NEVER.items():
        assert not pattern.search(report), f"the benchmark's report says {what}"
    summary = json.loads((bench / "summary.json").read_text())
    assert [r["object"] for r in summary["objects"]] == names
    assert summary["wall_s"] > 0 and "min wall (this invocation" in report
    assert "| solved (best-ranked grasp holds) |" in report and "Wilson 95 %" in report
    assert "AUROC" in report and "Failures by mode" in report
    assert report.startswith(f"# Caging benchmark: {len(names)} objects of mine.yaml")
    assert "solved_vs_budget.png" in report and (bench / "solved_vs_budget.png").exists()
    rows = {r["object"]: r for r in summary["objects"]}
    ring = rows["my_ring"]  # read in millimetres, with the mass the manifest gives
    assert ring["scale"] == "mm x 1" and ring["package"] == "yours"
    assert ring["genus_voxel"] == 1 and max(ring["extents_m"]) < 1.0
    assert ring["mass_kg"] == 0.3 and ring["mass_rule"] == "given"
    assert rows["urdf_ring"]["mass_kg"] == pytest.approx(0.2)  # the model's own
    assert rows[names[2]]["package"] == "drake_holegrasp"
    for row in rows.values():
        assert row["simulated"] >= 1 and "dexgraspbench" in row and "cage" in row

    batch = root / "batch"
    table = {r["object"]: r for r in csv.DictReader((batch / "summary.csv").open())}
    assert list(table) == names
    for row in table.values():
        assert row["status"] == "done" and int(row["loops"]) >= 1
        assert row["best_caged"] in ("True", "False") and row["best_dexgraspbench"] in (
            "True", "False"), row  # the verdicts, in the summary
    index = (batch / "index.html").read_text()
    assert all(f'href="{name}/index.html"' in index for name in names)  # each object's page
    batch_report = (batch / "report.md").read_text()
    assert "of wall time over the objects" in batch_report
    assert "The best-ranked grasp holds (objects run, Wilson 95 % interval): the frictionless " \
           "cage" in batch_report  # the solved line, with the verdicts
    if quick:  # --max-hypotheses 1 left hypotheses out: counted and named per object
        assert re.search(r"\d+ accepted hypotheses not run \(--max-hypotheses: my_ring \d+",
                         batch_report), batch_report[:600]


def check_the_pages(root: Path, profile: Path) -> int:
    """Every index page renders with its tables, and every local link on it resolves."""
    pages = [root / "bench" / "index.html", root / "batch" / "index.html",
             *sorted((root / "batch").glob("*/index.html"))]
    for page in pages:
        dom = rendered(page, profile)
        assert "<table" in dom, page
        for link in local_links(page.read_text()):
            assert (page.parent / link).exists(), f"{page}: {link} is missing"
    recordings = sorted((root / "bench").glob("*/best_*.html"))
    assert recordings, "the benchmark wrote no recording"
    return len(pages)


def test_a_new_users_walk_through_quick(tmp_path):
    root = the_users_folder(tmp_path, "torus")
    said = walk(root, quick=True)
    check_the_walk(root, said, ["my_ring", "urdf_ring", "torus"], quick=True)
    report = (root / "bench" / "report.md").read_text()
    # the settings the run changed are named, not called the defaults
    assert "at default settings" not in report
    assert "search.search_budget 10.0 (default 120.0)" in report
    assert "at most 1 hypothesis per object" in report
    pages = check_the_pages(root, tmp_path / "profile")
    print(f"walk-through: {len(said)} commands, {pages} pages rendered, 0 of the issue's "
          f"{len(NEVER)} message faults found")


@pytest.mark.slow
def test_a_new_users_walk_through_at_default_settings(tmp_path):
    root = the_users_folder(tmp_path, "cup")
    said = walk(root, quick=False)
    check_the_walk(root, said, ["my_ring", "urdf_ring", "cup"], quick=False)
    assert "Procedure 1 at default settings" in (root / "bench" / "report.md").read_text()
    check_the_pages(root, tmp_path / "profile")
