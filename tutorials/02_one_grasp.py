"""Tutorial 2: one grasp hypothesis on the built-in cup, as a Drake diagram.

Samples a noisy cloud from the cup, extracts its handle loop, picks the
unobstructed segment with the freest approach, and runs the whole diagram:
TopologyCoordinates -> JacobianTransposeController -> AutoGrasp -> the Barrett
plant. Prints the windings and linking over time and writes a recording.

    .venv/bin/python tutorials/02_one_grasp.py [--out out/tutorial_02.html]
"""

from __future__ import annotations

import argparse

import numpy as np

from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.sim.grasp_diagram import (
    best_segment,
    delaunay_surface,
    loops_of,
    plan_segments,
    run_grasp,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/tutorial_02.html")
    args = parser.parse_args()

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
    result = run_grasp(points, mesh, 0, plan.segment, loops=loops, record_html=args.out)
    print(f"controller: {result.controller_iterations} iterations, converged at "
          f"t = {result.converged_time:.1f} s; auto-grasp {result.phase}")
    print(f"windings {np.round(result.windings, 2)}, Gauss linking {np.round(result.linking, 2)}"
          f", fingers touching {result.fingers_in_contact}")
    print(f"{result.sim_time:.1f} s simulated in {result.wall_time:.1f} s wall; wrote {args.out}")


if __name__ == "__main__":
    main()
