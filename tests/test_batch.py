"""holegrasp batch: files, folders and globs; a failed object is recorded and the rest run;
resumable; the process pool and a Dask LocalCluster give the same records."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from conftest import assert_plot

from drake_holegrasp.cli import main
from drake_holegrasp.config import override
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1
from drake_holegrasp.procedure1.batch import expand_inputs
from drake_holegrasp.runs.executors import DaskExecutor, ProcessExecutor


@pytest.fixture(scope="module")
def object_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("objects")
    make_object("torus").export(folder / "ring.obj")
    np.save(folder / "sub_cloud.npy", sample_surface(make_object("torus"), 2100, 0.002, 1))
    (folder / "broken.obj").write_text("this is not a mesh\n")
    return folder


def test_expand_inputs(object_folder):
    found = expand_inputs([str(object_folder), "cup", str(object_folder / "*.obj")])
    assert [f.split("/")[-1] for f in found] == ["broken.obj", "ring.obj", "sub_cloud.npy", "cup"]


def test_batch_runs_every_object_records_failures_and_resumes(object_folder, tmp_path, capsys):
    out = tmp_path / "batch"
    argv = ["batch", str(object_folder), "--out", str(out), "--max-hypotheses", "1",
            "--workers", "1", "--noise", "0.002"]
    assert main(argv) == 0
    rows = list(csv.DictReader((out / "summary.csv").open()))
    by_name = {r["object"]: r for r in rows}
    assert set(by_name) == {"broken", "ring", "sub_cloud"}
    assert by_name["broken"]["status"] == "failed" and "broken.obj" in by_name["broken"]["error"]
    for name in ("ring", "sub_cloud"):
        assert by_name[name]["status"] == "done" and int(by_name[name]["simulated"]) == 1
        doc = json.loads((out / name / "hypotheses.json").read_text())
        assert by_name[name]["loops"] == str(len(doc["loops"]))
    report = (out / "report.md").read_text()
    assert "| [ring](ring/index.html) |" in report and "broken" in report
    assert_plot(out / "share_075_by_object.png")
    index = (out / "index.html").read_text()
    assert "Hypotheses: ring" in index and "Hypotheses: sub_cloud" in index
    lines = (out / "ring" / "hypotheses.jsonl").read_text()
    assert main(argv) == 0  # resumed: nothing simulated again
    assert (out / "ring" / "hypotheses.jsonl").read_text() == lines


def test_dask_local_cluster_gives_the_process_pools_records(tmp_path):
    mesh = make_object("torus")
    pts = sample_surface(mesh, 2100, 0.002, seed=0)
    # the engines' records are the test: no grasp search or grip after the two hypotheses
    config = override(Procedure1Config(), max_hypotheses=2, max_time=12.0, grasp_search=False,
                      force_closure=False)
    executor = ProcessExecutor(2)
    try:
        pool = run_procedure1(pts, mesh, tmp_path / "pool", config=config, executor=executor,
                              progress=False)
    finally:
        executor.close()
    dask = DaskExecutor(workers=2)
    try:
        on_dask = run_procedure1(pts, mesh, tmp_path / "dask", config=config, executor=dask,
                                 progress=False)
        # A second object with the same config on the same cluster (its scattered data
        # must not collide with the first's).
        other = run_procedure1(sample_surface(mesh, 2100, 0.002, seed=5), mesh,
                               tmp_path / "other", config=config, executor=dask, progress=False)
        assert len(other.simulated) == 2
        timed_out = run_procedure1(pts, mesh, tmp_path / "timeout",
                                   config=override(Procedure1Config(), max_hypotheses=2,
                                                           hypothesis_timeout=0.2),
                                   executor=dask, progress=False)
    finally:
        dask.close()
    a = {r.key: r for r in pool.records}
    b = {r.key: r for r in on_dask.records}
    assert a.keys() == b.keys() and len(pool.simulated) == 2
    for key in a:
        for field in ("accepted", "controller_iterations", "fingers_in_contact"):
            assert getattr(a[key], field) == getattr(b[key], field), (key, field)
        if a[key].simulated:
            assert a[key].max_linking == pytest.approx(b[key].max_linking, abs=1e-9)
    failed = [r for r in timed_out.records if r.failed]
    assert len(failed) == 2 and all(r.reason.startswith("timeout") for r in failed)


def test_object_folder_names_do_not_depend_on_the_order_of_the_arguments():
    from drake_holegrasp.procedure1.batch import _names

    specs = ["scans/a/mug.obj", "scans/b/mug.obj", "cup", "scans/ring.ply"]
    forward = dict(zip(specs, _names(specs)))
    backward = dict(zip(specs[::-1], _names(specs[::-1])))
    assert forward == backward
    assert forward["cup"] == "cup" and forward["scans/ring.ply"] == "ring"
    assert forward["scans/a/mug.obj"] != forward["scans/b/mug.obj"]
    assert all(forward[s].startswith("mug_") for s in specs[:2])


def test_an_object_that_raises_anything_is_recorded_and_the_batch_goes_on(tmp_path):
    np.save(tmp_path / "strings.npy", np.array(["not", "a", "cloud"]))
    grid = np.stack(np.meshgrid(np.arange(9.0), np.arange(9.0), [0.0]), -1).reshape(-1, 3)
    np.save(tmp_path / "sparse_grid.npy", grid * 0.01)  # a flat 9 x 9 grid: no 3-D complex
    argv = ["batch", str(tmp_path / "strings.npy"), str(tmp_path / "sparse_grid.npy"), "torus",
            "--out", str(tmp_path / "out"), "--max-hypotheses", "1", "--workers", "1",
            "--max-time", "2"]
    assert main(argv) == 0
    rows = {r["object"]: r for r in csv.DictReader((tmp_path / "out" / "summary.csv").open())}
    assert rows["strings"]["status"] == rows["sparse_grid"]["status"] == "failed"
    assert "\n" not in rows["sparse_grid"]["error"] and rows["sparse_grid"]["error"]
    assert rows["torus"]["status"] == "done"


def test_an_object_with_nothing_simulated_says_why_in_the_summary_and_report(tmp_path):
    """A cup at a fifth of its size has a loop too short for the hand: its row and the report
    say so, with the numbers, beside an object that ran."""
    from drake_holegrasp.objects import make_object

    make_object("cup", 0.2).export(tmp_path / "small_cup.stl")
    argv = ["batch", str(tmp_path / "small_cup.stl"), "torus", "--out", str(tmp_path / "out"),
            "--max-hypotheses", "1", "--workers", "1", "--max-time", "2",
            "--no-grasp-search", "--no-force-closure"]  # the reasons are the test
    assert main(argv) == 0
    rows = {r["object"]: r for r in csv.DictReader((tmp_path / "out" / "summary.csv").open())}
    assert rows["small_cup"]["simulated"] == "0"
    assert rows["small_cup"]["why_nothing"].startswith("no loop a hand can use: loop too short")
    assert rows["torus"]["why_nothing"] == ""
    report = (tmp_path / "out" / "report.md").read_text()
    assert "## Objects with nothing simulated" in report
    assert "- small_cup: no loop a hand can use: loop too short for the hand" in report
    assert "[torus](torus/index.html)" in report  # each object's own page, linked
    assert (tmp_path / "out" / "torus" / "index.html").exists()


def test_batch_with_validate_says_whether_the_best_ranked_grasp_holds(tmp_path):
    """--validate: each row says the best-ranked grasp, its escape load and whether each
    protocol holds it; an object with no linked grasp gets its force-closure grip, named as
    such; the accepted hypotheses --max-hypotheses left out are counted."""
    from drake_holegrasp.objects import make_object

    make_object("cup", 0.2).export(tmp_path / "small_cup.stl")
    argv = ["batch", str(tmp_path / "small_cup.stl"), "torus", "--out", str(tmp_path / "out"),
            "--max-hypotheses", "1", "--workers", "1", "--validate", "--no-grasp-search",
            "--force-closure-budget", "6"]
    assert main(argv) == 0
    rows = {r["object"]: r for r in
            json.loads((tmp_path / "out" / "summary.json").read_text())["objects"]}
    torus, cup = rows["torus"], rows["small_cup"]
    assert torus["best"].startswith("L00S") and torus["best_load_g"] is not None
    assert isinstance(torus["best_caged"], bool)
    assert isinstance(torus["best_dexgraspbench"], bool)
    assert torus["not_run"] > 0 and cup["best"] is None
    assert cup["grip"] == "FC" and isinstance(cup["grip_dexgraspbench"], bool)
    report = (tmp_path / "out" / "report.md").read_text()
    assert "| holds: cage / DGB |" in report
    verdict = f"{'yes' if torus['best_caged'] else 'no'} / " \
              f"{'yes' if torus['best_dexgraspbench'] else 'no'}"
    assert f"| {torus['best']} ({torus['best_load_g']:g} x g) | {verdict} |" in report
    assert "force-closure grip FC (not a cage)" in report
    assert f"{torus['not_run']} accepted hypotheses not run" in report
