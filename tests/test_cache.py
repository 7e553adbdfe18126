"""Shared caches under concurrent writers (issue: workers raced on the mesh cache)."""

from __future__ import annotations

import multiprocessing as mp
import os

import numpy as np
import pytest
import trimesh

from drake_holegrasp.objects.cache import BoundedCache, array_digest, cache_dir

ROUNDS = 6


def _write_same_meshes(args):
    """In a fresh process: each round, write that round's shared entry and read it back."""
    root, barrier = args
    os.environ["HOLEGRASP_CACHE"] = root
    from drake_holegrasp.objects import make_object
    from drake_holegrasp.objects.in_plant import obj_text, write_obj

    out = []
    for r in range(ROUNDS):
        mesh = make_object("torus", 1.0 + 0.01 * r)
        barrier.wait()  # every writer starts the round at the same instant
        path = write_obj(mesh)
        out.append((str(path), path.read_text() == obj_text(mesh)))
    return out


def test_eight_processes_writing_one_mesh_all_get_it_whole(tmp_path):
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager:
        barrier = manager.Barrier(8)
        with ctx.Pool(8) as pool:
            results = pool.map(_write_same_meshes, [(str(tmp_path), barrier)] * 8)
    # Every writer of every round got a readable file with the right content.
    assert all(ok for rounds in results for _, ok in rounds)
    assert len({p for rounds in results for p, _ in rounds}) == ROUNDS
    # Nothing left behind but the entries: no temporary file of any writer.
    assert sorted(p.suffix for p in (tmp_path / "meshes").iterdir()) == [".obj"] * ROUNDS


def test_the_cache_is_per_user_and_configurable(monkeypatch, tmp_path):
    monkeypatch.setenv("HOLEGRASP_CACHE", str(tmp_path / "mine"))
    assert cache_dir("meshes") == tmp_path / "mine" / "meshes"
    monkeypatch.delenv("HOLEGRASP_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir("meshes") == tmp_path / "xdg" / "drake_holegrasp" / "meshes"


def test_digest_tells_contents_apart():
    a = np.zeros((3, 3))
    assert array_digest(a) == array_digest(a.copy()) != array_digest(a.astype(np.float32))
    assert array_digest(a) != array_digest(a.reshape(9))


def test_the_distance_field_cache_is_bounded():
    from drake_holegrasp.grasping import distance

    for k in range(3 * distance._DISTANCE_CACHE.size):
        distance.object_distance(trimesh.creation.icosphere(1, radius=0.05 + 0.001 * k))
    assert len(distance._DISTANCE_CACHE) == distance._DISTANCE_CACHE.size


def test_bounded_cache_keeps_the_recently_used():
    cache, made = BoundedCache(2), []
    for key in ("a", "b", "a", "c", "a", "b"):
        cache.get(key, lambda key=key: made.append(key) or key.upper())
    assert made == ["a", "b", "c", "b"]  # "a" kept by its use; "b" dropped for "c"
    with pytest.raises(ValueError, match="at least one"):
        BoundedCache(0)


def test_an_atomic_write_gets_the_mode_of_a_plain_write(tmp_path):
    from drake_holegrasp.objects.cache import write_atomically

    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    atomic = write_atomically(tmp_path / "atomic.txt", "x")
    assert (atomic.stat().st_mode & 0o777) == (plain.stat().st_mode & 0o777)
    assert atomic.read_text() == "x"
