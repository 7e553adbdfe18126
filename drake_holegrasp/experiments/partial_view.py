"""The paper's partial-view experiment (Fig. 10) with a simulated depth camera: one view of
the cup, its loops and grasps with the collision potential on the view's own surface (the
paper's) and on the true mesh, and a sweep over camera poses of when the handle is lost.

The sweep runs each view at the camera's scale (``diagrams.depth_view.CAMERA_MAX_EDGE``, each
edge cut at its own density), at the cloud-wide "spacing" rule a sampled mesh gets, and at the
paper's 4 cm, over three noise seeds. The report's figures and the camera's settings are read
back from the run's summary.
"""

from __future__ import annotations

import inspect
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..config import override  # noqa: E402
from ..grasping.task_map import ControllerParams  # noqa: E402
from ..objects import make_object  # noqa: E402
from ..objects.cache import write_atomically  # noqa: E402
from ..objects.shapes import cup_hole_centre  # noqa: E402
from ..procedure1 import Procedure1Config, record_best, run_procedure1  # noqa: E402
from ..procedure1.config import PAPER_STEPS_ONLY  # noqa: E402
from ..provenance import provenance, provenance_line  # noqa: E402
from ..reports.report import cage_section, common_notes, fmt, summarise  # noqa: E402
from ..topology import PAPER_MAX_EDGE  # noqa: E402

#: The camera's distance from the cup's centre (m), for the view and the sweep.
VIEW_DISTANCE = 0.7
#: The sweep's camera poses (deg) and noise seeds.
SWEEP_ELEVATIONS = (0.0, 30.0, 60.0, 85.0)
SWEEP_AZIMUTHS = tuple(range(0, 360, 30))
SWEEP_SEEDS = (0, 1, 2)

PAPER_PARTIAL = {"points": 3213, "grasps": 13, "gli_ge_1": 9}


# The built-in cup's handle hole: its centre and axis (shapes.cup, 100 % scale).
CUP_HOLE_CENTRE = cup_hole_centre()
CUP_HOLE_AXIS = np.array([0.0, 1.0, 0.0])


def handle_loop(loops, hole_centre=CUP_HOLE_CENTRE, hole_axis=CUP_HOLE_AXIS) -> int | None:
    """Index of the loop that goes round the handle: it links the hole's axis line."""
    from ..topology.linking import gauss_linking

    line = np.stack([hole_centre - 10 * hole_axis, hole_centre + 10 * hole_axis])
    best, best_link = None, 0.5
    for i, lp in enumerate(loops.loops):
        link = abs(gauss_linking(lp.points, line, True, False))
        if link > best_link:
            best, best_link = i, link
    return best


#: The collision potential's surface in the two variants of Fig. 10, with the report's
#: wording: the paper's (the view's own filtered Delaunay mesh) and the true mesh.
PARTIAL_VIEW_SURFACES = {
    "view": "the view's own filtered Delaunay surface (as the paper did)",
    "object": "the true cup mesh (not available to a robot)",
}


def partial_view_experiment(out: str | Path, *, workers: int = 2, seed: int = 0,
                            max_hypotheses: int | None = None, cage: bool = False,
                            azimuth: float = -30.0, elevation: float = 35.0,
                            controller: ControllerParams | None = None,
                            finish: str = "best-of",
                            base: Procedure1Config | None = None,
                            max_edge: float | str | None = None) -> Path:
    """Fig. 10 with a simulated sensor: one depth view of the cup, its loops and grasps
    with the collision potential on the view's own surface (the paper) and on the true
    mesh, and a sweep over view angles showing when the handle's hole is lost. The
    physics contact is always with the true cup; the obstruction test always uses the
    view's surface. ``max_edge`` is the loops' scale (None: the camera's,
    ``diagrams.depth_view.CAMERA_MAX_EDGE``)."""
    from ..diagrams.depth_view import CAMERA_MAX_EDGE, partial_view, view_pose

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    max_edge = CAMERA_MAX_EDGE if max_edge is None else max_edge
    mesh = make_object("cup")  # already the paper's "mug x 2.5" scale
    target = mesh.bounds.mean(axis=0)
    view = partial_view(mesh, view_pose(target, VIEW_DISTANCE, azimuth, elevation), seed=seed,
                        max_edge=max_edge)
    np.save(out / "view_points.npy", view.points)
    handle = handle_loop(view.loops)
    summary = {"azimuth": azimuth, "elevation": elevation, "distance": VIEW_DISTANCE,
               "camera": _camera_settings(partial_view), "points": len(view.points),
               "max_edge": max_edge, "betti": list(view.loops.betti),
               "loops": len(view.loops.loops), "handle_loop": handle, "variants": {}}
    for surface in PARTIAL_VIEW_SURFACES:
        config = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, cage=cage,
                         **PAPER_STEPS_ONLY, potential_surface=surface, max_edge=max_edge,
                         sampling=None,  # a camera's cloud
                         controller=controller or ControllerParams(), finish=finish)
        sub = out / f"hypotheses_{surface}"
        if view.loops.loops:
            result = run_procedure1(view.points, mesh, sub, config=config, workers=workers,
                                    label=f"partial view, potential on {surface}")
            record_best(view.points, mesh, result, sub, count=1, config=config)
            summary["variants"][surface] = summarise(sub)
    summary["sweep"] = _view_sweep(mesh, target, (max_edge, "spacing", PAPER_MAX_EDGE),
                                   partial_view, view_pose)
    summary["provenance"] = provenance()
    write_atomically(out / "summary.json", json.dumps(summary, indent=1))
    _plot_sweep(summary["sweep"], out / "handle_found_by_view.png")
    lines = _partial_view_report(summary, handle is not None, out)
    write_atomically(out / "report.md", "\n".join(lines) + "\n")
    return out / "report.md"


def _camera_settings(partial_view) -> dict:
    """The depth view's settings the run used (``diagrams.depth_view.partial_view``'s defaults)."""
    defaults = {k: v.default for k, v in inspect.signature(partial_view).parameters.items()
                if v.default is not inspect.Parameter.empty}
    return {"width": defaults["width"], "height": defaults["height"],
            "fov_y_deg": float(np.rad2deg(defaults["fov_y"])), "noise": defaults["sigma"],
            "max_points": defaults["max_points"]}


def _view_sweep(mesh, target, scales, partial_view, view_pose) -> list[dict]:
    """Is the handle loop found, over a sphere of camera poses 0.7 m from the cup, at each
    scale of ``scales`` (repeats dropped) and each noise seed?"""
    sweep = []
    for scale in dict.fromkeys(scales):
        for el in SWEEP_ELEVATIONS:
            for az in SWEEP_AZIMUTHS:
                for seed in SWEEP_SEEDS:
                    v = partial_view(mesh, view_pose(target, VIEW_DISTANCE, az, el), seed=seed,
                                     max_edge=scale)
                    handle = handle_loop(v.loops)
                    sweep.append({"max_edge": scale, "azimuth": az, "elevation": el,
                                  "seed": seed, "points": len(v.points),
                                  "betti": list(v.loops.betti), "loops": len(v.loops.loops),
                                  "handle_found": handle is not None})
    return sweep


def sweep_figures(sweep: list[dict]) -> list[dict]:
    """Per scale of a sweep: the views whose handle is found at the first seed (of how many),
    the (view, seed) pairs that find it, and the loops kept that do not go round it."""
    rows = []
    for scale in dict.fromkeys(s.get("max_edge", "spacing") for s in sweep):
        sel = [s for s in sweep if s.get("max_edge", "spacing") == scale]
        first = min(s.get("seed", 0) for s in sel)
        views = [s for s in sel if s.get("seed", 0) == first]
        found = sum(s["handle_found"] for s in sel)
        others = sum(s.get("loops", 0) - s["handle_found"] for s in sel)
        rows.append({"max_edge": scale, "views": len(views),
                     "views_found": sum(s["handle_found"] for s in views),
                     "pairs": len(sel), "pairs_found": found, "other_loops": others})
    return rows


def _scale_label(scale) -> str:
    return f"{100 * scale:g} cm" if not isinstance(scale, str) else f'"{scale}"'


def _plot_sweep(sweep: list[dict], path: Path) -> None:
    scales = list(dict.fromkeys(s.get("max_edge", "spacing") for s in sweep))
    els = sorted({s["elevation"] for s in sweep})
    azs = sorted({s["azimuth"] for s in sweep})
    fig, axes = plt.subplots(len(scales), 1, figsize=(7, 1.2 + 1.6 * len(scales)),
                             squeeze=False)
    for ax, scale in zip(axes[:, 0], scales):
        sel = [s for s in sweep if s.get("max_edge", "spacing") == scale]
        grid = np.array([[np.mean([s["handle_found"] for s in sel
                                   if (s["azimuth"], s["elevation"]) == (a, e)])
                          for a in azs] for e in els])
        ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
        ax.set_xticks(range(len(azs)), [f"{a}" for a in azs])
        ax.set_yticks(range(len(els)), [f"{e:.0f}" for e in els])
        ax.set_ylabel("elevation")
        ax.set_title(f"scale {_scale_label(scale)}: handle found in {grid.mean():.0%} "
                     "of views and seeds", fontsize=9)
    axes[-1, 0].set_xlabel("camera azimuth (deg; the handle points to 0)")
    fig.suptitle("Is the handle loop found in the view? (green: at every seed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _sweep_lines(summary: dict) -> list[str]:
    """The sweep's table: per scale, how often the handle's loop is found and what else is."""
    rows = sweep_figures(summary["sweep"])
    seeds = rows[0]["pairs"] // max(rows[0]["views"], 1)
    lines = [f"View sweep ({rows[0]['views']} camera poses {VIEW_DISTANCE:g} m from the cup, "
             f"{seeds} noise seeds each), by the loops' scale (the run above used "
             f"{_scale_label(summary.get('max_edge', 'spacing'))}):", "",
             "| scale | views with the handle's loop (first seed) | views x seeds | "
             "other loops kept |", "|---|---|---|---|"]
    lines += [f"| {_scale_label(r['max_edge'])} | {r['views_found']} of {r['views']} | "
              f"{r['pairs_found']} of {r['pairs']} | {r['other_loops']} |" for r in rows]
    return lines + ["", '"local" cuts each edge at 2.5 x its sparser end\'s distance to the '
                    '6th neighbour, "spacing" every edge at 2.5 x the cloud\'s median of it. '
                    "From azimuth 150-210 deg the cup hides its handle; other loops are "
                    "tears of the one-sided view that the empty-disc test keeps.", ""]


def _partial_view_report(summary: dict, handle_found: bool, out: Path) -> list[str]:
    variants = summary["variants"]

    def cell(surface: str, key: str):
        return variants.get(surface, {}).get(key, 0)

    cam = summary.get("camera") or {"width": 320, "height": 240, "fov_y_deg": 45.0,
                                    "noise": 0.003, "max_points": 3000}  # older summaries
    lines = ["# Partial view from a simulated depth camera (paper Fig. 10)", "",
             provenance_line(summary.get("provenance")), "",
             f"A rendered depth image (RenderEngineVtk, {cam['width']} x {cam['height']}, "
             f"{cam['fov_y_deg']:.0f} deg) of the built-in cup, from azimuth "
             f"{summary['azimuth']:.0f} deg, elevation {summary['elevation']:.0f} deg, "
             f"{summary.get('distance', VIEW_DISTANCE):g} m away; {100 * cam['noise']:g} cm "
             f"noise; at most {cam['max_points']} points. The paper used one real "
             "RGB-D view of a mug (scaled x2.5 for simulation); our cup is built at that "
             "scale.", "",
             "The paper computed the collision potential from the view's filtered Delaunay "
             "mesh. We run both: the controller's potential on the view's own surface "
             "(unsigned distance: an open surface has no inside) and on the true mesh. The "
             "obstruction test uses the view's surface in both, and the physics contact is "
             "always the true cup (the world).", "",
             "| | potential on the view's surface | on the true mesh | paper |",
             "|---|---|---|---|",
             f"| points | {summary['points']} | {summary['points']} | "
             f"{PAPER_PARTIAL['points']} |",
             f"| loops (handle found) | {summary['loops']} ({'yes' if handle_found else 'no'}) "
             f"| same view | 1 |",
             f"| grasps simulated | {cell('view', 'simulated')} | {cell('object', 'simulated')} "
             f"| {PAPER_PARTIAL['grasps']} |",
             f"| with GLI >= 1.0 | {cell('view', 'count_100')} | {cell('object', 'count_100')} "
             f"| {PAPER_PARTIAL['gli_ge_1']} |",
             f"| median max GLI | {fmt(cell('view', 'median_gli') or None)} "
             f"| {fmt(cell('object', 'median_gli') or None)} | - |", "",
             *_sweep_lines(summary),
             "![handle found by view](handle_found_by_view.png)", ""]
    for surface, label in PARTIAL_VIEW_SURFACES.items():
        if variants.get(surface, {}).get("caged"):
            lines += [f"### Cage test, potential on {label}", ""]
            lines += cage_section({surface: variants[surface]}, [surface], out,
                                  f"cage_rate_by_linking_{surface}.png")
    lines.append(common_notes())
    return lines
