"""Tutorial 2: one grasp hypothesis on the built-in cup, as a Drake diagram.

Samples a noisy cloud from the cup, extracts its handle loop, picks the
unobstructed segment with the freest approach, and runs the whole diagram:
TopologyCoordinates -> JacobianTransposeController -> AutoGrasp -> the Barrett
plant. Logs the run (``log_period``), prints the windings and linking every half
second, and writes a recording and a plot of the run over time.

    .venv/bin/python tutorials/02_one_grasp.py [--out out/tutorial_02.html]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from drake_holegrasp.experiments.reporting import trace_plot
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.sim.grasp_diagram import (
    best_segment,
    delaunay_surface,
    loops_of,
    plan_segments,
    run_grasp,
)


def main(argv: list[str] | None = None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/tutorial_02.html")
    args = parser.parse_args(argv)

    mesh = make_object("cup")
    points = sample_surface(mesh, 2100, noise=0.003, seed=0)
    loops = loops_of(points)
    print(f"{len(loops.loops)} loop(s), Betti numbers {loops.betti}")
    plans = plan_segments(points, loops, 0, *delaunay_surface(points))
    for p in plans:
        verdict = "obstructed" if p.obstructed else f"free, clearance {p.clearance:.3f} m"
        print(f"  segment {p.segment:2d} at {np.round(p.frame.midpoint, 3)}: {verdict}")
    plan = best_segment(plans)
    print(f"grasping segment {plan.segment}")
    # log_period: the diagram logs gamma, linking and phase at 20 Hz (off by default).
    result = run_grasp(points, mesh, 0, plan.segment, loops=loops, record_html=args.out,
                       log_period=0.05)
    t, gamma = (np.asarray(result.traces["gamma"][k]) for k in ("t", "values"))
    linking = np.asarray(result.traces["linking"]["values"])
    print("   t  w1    w2    GLI1  GLI2")
    for i in range(0, len(t), 10):
        print(f"{t[i]:4.1f}  {gamma[i, 0]:.2f}  {gamma[i, 1]:.2f}  {linking[i, 0]:.2f}"
              f"  {linking[i, 1]:.2f}")
    print(f"controller: {result.controller_iterations} iterations, converged at "
          f"t = {result.converged_time:.1f} s; auto-grasp {result.phase}")
    print(f"windings {np.round(result.windings, 2)}, Gauss linking {np.round(result.linking, 2)}"
          f", fingers touching {result.fingers_in_contact}")
    plot = Path(args.out).with_suffix(".png")
    trace_plot(result.traces, plot, f"cup, segment {plan.segment}")
    print(f"{result.sim_time:.1f} s simulated in {result.wall_time:.1f} s wall; wrote {args.out}"
          f" and {plot}")
    return result


if __name__ == "__main__":
    main()
