"""Benchmark: filtered Delaunay complex + exact shortest loops, against gudhi.

For every built-in object at 2100 points (sigma 0.3 cm), for the torus at
1k..100k points, and for the cup seen by the partial-view camera (0.7 m away,
sigma 0.3 cm) at 320x240, 640x480 and its full 1280x960 resolution, prints the
complex sizes, the time for the complex and for the exact loops, the peak memory
of complex + loops (tracemalloc), the roots the exact search grew trees from and
those it ruled out, the number of enclosed voids filled and the time of the raw
(unfilled) complex, and gudhi's time to compute persistence of the same complex
(filtered by edge length) as a yardstick. Runs pinned to one core.

    python benchmarks/loops.py [--quick] [--max-points N]
"""

from __future__ import annotations

import argparse
import os
import time
import tracemalloc

import numpy as np

from drake_holegrasp.objects import BUILTIN_OBJECTS, make_object, sample_surface
from drake_holegrasp.topology import filtered_delaunay, shortest_homology_basis


def gudhi_persistence_seconds(cx) -> float:
    """Seconds for gudhi to build the same filtered complex and compute its persistence."""
    import gudhi

    lengths = cx.edge_lengths
    t0 = time.perf_counter()
    st = gudhi.SimplexTree()
    st.insert_batch(np.arange(len(cx.points))[None, :], np.zeros(len(cx.points)))
    st.insert_batch(cx.edges.T, lengths)
    if len(cx.triangles):
        st.insert_batch(cx.triangles.T, lengths[cx.triangle_edges].max(axis=1))
    if len(cx.tetrahedra):
        # A tetrahedron enters with its longest edge, which is one of its triangles'.
        d = cx.points[cx.tetrahedra[:, :, None]] - cx.points[cx.tetrahedra[:, None, :]]
        st.insert_batch(cx.tetrahedra.T, np.linalg.norm(d, axis=-1).max(axis=(1, 2)))
    st.make_filtration_non_decreasing()
    st.compute_persistence(persistence_dim_max=True)
    return time.perf_counter() - t0


def run(label: str, points: np.ndarray, repeats: int = 3) -> dict:
    best_cx, best_loops, best_raw = np.inf, np.inf, np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        cx = filtered_delaunay(points)
        t1 = time.perf_counter()
        basis = shortest_homology_basis(cx)
        t2 = time.perf_counter()
        filtered_delaunay(points, fill_voids=False)  # the paper's raw complex, for the cost
        t3 = time.perf_counter()
        best_cx, best_loops = min(best_cx, t1 - t0), min(best_loops, t2 - t1)
        best_raw = min(best_raw, t3 - t2)
    # Memory in a separate run: tracemalloc slows Python code several-fold.
    tracemalloc.start()
    shortest_homology_basis(filtered_delaunay(points))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    g = min(gudhi_persistence_seconds(cx) for _ in range(repeats))
    s = cx.sizes()
    total = best_cx + best_loops
    print(f"{label:<22} {s['vertices']:>6} {s['edges']:>7} {s['triangles']:>7} "
          f"{s['tetrahedra']:>7}  b={list(cx.betti)!s:<10} {best_cx:7.3f} {best_loops:7.3f} "
          f"{total:7.3f} {peak / 2**20:8.1f} {g:8.3f} {total / g:6.2f}x  roots={basis.roots_used}"
          f"/{basis.roots_used + basis.roots_skipped}"
          f"  voids={cx.voids_filled} raw complex {best_raw:.3f}", flush=True)
    return {"label": label, "complex_s": best_cx, "loops_s": best_loops, "peak_mb": peak / 2**20,
            "gudhi_s": g, "betti": cx.betti}


def camera_views(sizes) -> list[tuple[str, np.ndarray]]:
    """The partial-view experiment's cup view (Fig. 10 set-up) at several resolutions."""
    from drake_holegrasp.diagrams.depth_view import depth_cloud, view_pose

    mesh = make_object("cup")
    camera = view_pose(mesh.bounds.mean(axis=0), 0.7, -30.0, 35.0)
    return [(f"cup view {w}x{h}", depth_cloud(mesh, camera, width=w, height=h)) for w, h in sizes]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="objects and 1k/2k tori only")
    parser.add_argument("--max-points", type=int, default=100_000,
                        help="skip the rows larger than this (default 100000)")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    print("input                  verts   edges    tris    tets  betti       complex   loops"
          "   total  peak MB  gudhi s  ratio")
    for name in sorted(BUILTIN_OBJECTS):
        run(f"{name} 2100", sample_surface(make_object(name), 2100, 0.003, seed=0))
    sizes = [1000, 2000] if args.quick else [1000, 2000, 5000, 10000, 20000, 50000, 100000]
    torus = make_object("torus")
    for n in sizes:
        if n <= args.max_points:
            run(f"torus {n}", sample_surface(torus, n, 0.003, seed=0),
                repeats=1 if n > 5000 else 3)
    views = [(320, 240)] if args.quick else [(320, 240), (640, 480), (1280, 960)]
    for label, points in camera_views(views):
        if len(points) <= 1.2 * args.max_points:
            run(f"{label} {len(points)}", points, repeats=1 if len(points) > 5000 else 3)


if __name__ == "__main__":
    main()
