"""Benchmark: which loops are holes? Candidate tests against the true number of holes.

For the built-in objects at 0.6, 1, 1.6 and 2x and the third-party objects at their stated
scales, 5 seeds each (2100 points, 0.3 cm noise, the 4 cm rule), the loop count of each
candidate test against the object's genus, and the share of cases right:
- ``raw``: every class of H1 (today's default);
- ``persistence>=R``: the loops whose bar has death / birth >= R;
- ``disc>=K``: the empty-disc test (topology/holes.py), aperture >= K x local spacing.
A case is "lost" when a test keeps fewer loops than the object has holes. The cost of the
empty-disc test is printed beside the loops' own.

    python benchmarks/hole_tests.py [--seeds 5] [--points 2100] [--noise 0.003]
"""

from __future__ import annotations

import argparse
import time

from drake_holegrasp.objects import (
    EXPECTED_HOLES,
    THIRD_PARTY_OBJECTS,
    load_third_party,
    make_object,
    sample_surface,
)
from drake_holegrasp.topology import compute_loops
from drake_holegrasp.topology.holes import hole_evidence

#: The third-party objects' holes, by inspection of their meshes (each a single ring or handle).
THIRD_PARTY_HOLES = {name: 1 for name in THIRD_PARTY_OBJECTS}
SCALES = (0.6, 1.0, 1.6, 2.0)
PERSISTENCE = (1.3, 1.6)
DISC = (3.0, 3.5, 4.0)


def cases():
    for name, holes in sorted(EXPECTED_HOLES.items()):
        for scale in SCALES:
            yield f"{name} x{scale:g}", lambda n=name, s=scale: make_object(n, s), holes
    for name, holes in sorted(THIRD_PARTY_HOLES.items()):
        yield name, lambda n=name: load_third_party(n), holes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--points", type=int, default=2100)
    parser.add_argument("--noise", type=float, default=0.003)
    args = parser.parse_args()
    tests = ["raw", *(f"persistence>={r:g}" for r in PERSISTENCE),
             *(f"disc>={k:g}" for k in DISC)]
    right = {t: 0 for t in tests}
    lost = {t: 0 for t in tests}
    total, t_loops, t_disc = 0, 0.0, 0.0
    print("case | holes | " + " | ".join(tests))
    for label, build, holes in cases():
        mesh = build()
        counts = {t: [] for t in tests}
        for seed in range(args.seeds):
            pts = sample_surface(mesh, args.points, args.noise, seed)
            t0 = time.perf_counter()
            result = compute_loops(pts, 0.04)
            t1 = time.perf_counter()
            evidence = hole_evidence(pts, [lp.points for lp in result.loops])
            t2 = time.perf_counter()
            t_loops, t_disc = t_loops + t1 - t0, t_disc + t2 - t1
            bars = [lp.death / lp.birth for lp in result.loops]
            counts["raw"].append(len(result.loops))
            for r in PERSISTENCE:
                counts[f"persistence>={r:g}"].append(sum(b >= r for b in bars))
            for k in DISC:
                counts[f"disc>={k:g}"].append(sum(e.ratio >= k for e in evidence))
            total += 1
        for t in tests:
            right[t] += sum(c == holes for c in counts[t])
            lost[t] += sum(c < holes for c in counts[t])
        print(f"{label} | {holes} | " + " | ".join(",".join(map(str, counts[t])) for t in tests),
              flush=True)
    print(f"\n{total} clouds; share with the right count (lost: fewer loops than holes):")
    for t in tests:
        print(f"  {t:16s} {right[t]:4d} of {total} ({100 * right[t] / total:.0f} %), "
              f"lost in {lost[t]}")
    print(f"time: loops {t_loops:.1f} s, empty-disc test {t_disc:.1f} s in all")


if __name__ == "__main__":
    main()
