"""How many initial poses the obstruction test rejects, at our 5 cm clearance and at the
paper's 30 cm (DESIGN: the paper's text gives 30 cm and reports 6-8 rejections per cup).

    python benchmarks/clearance.py
"""

from __future__ import annotations

from drake_holegrasp.config import GraspConfig
from drake_holegrasp.grasping.distance import delaunay_surface
from drake_holegrasp.grasping.hypotheses import graspable_loops
from drake_holegrasp.hand.planning import plan_loop_segments
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.topology import compute_loop_set


def rejections(name: str, scale: float, points: int, noise: float, clearances) -> list[int]:
    mesh = make_object(name, scale)
    pts = sample_surface(mesh, points, noise, seed=0)
    loops = compute_loop_set(pts)
    vertices, tris = delaunay_surface(pts)
    config = GraspConfig()
    ok = [v.loop for v in graspable_loops([lp.length for lp in loops.loops],
                                          config.min_loop_length,
                                          finger_thickness=config.finger_thickness)
          if v.accepted]
    out = []
    for c in clearances:
        n = 0
        for i in ok:
            n += sum(p.obstructed for p in plan_loop_segments(pts, loops, i, (vertices, tris),
                                                              clearance=c))
        out.append(n)
    total = sum(len(loops.loops[i].vertices) for i in ok)
    return [total, *out]


def main() -> None:
    clearances = (0.05, 0.30)
    print("object          initial poses  rejected @5 cm  rejected @30 cm")
    for scale in (0.4, 0.6, 0.8, 1.0, 1.2, 1.4):
        total, a, b = rejections("cup", scale, 1000, 0.0, clearances)
        print(f"cup {int(scale * 100):3d} %      {total:13d}  {a:14d}  {b:15d}")
    for name in ("chair", "scissors", "double_torus", "toy", "cup"):
        total, a, b = rejections(name, 1.0, 2100, 0.003, clearances)
        print(f"{name:<14}  {total:13d}  {a:14d}  {b:15d}")


if __name__ == "__main__":
    main()
