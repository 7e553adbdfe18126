"""Does each benchmark object rest where the table benchmark puts it? Each object alone, free, in
its model's frame on a table under its lowest point (as ``experiment benchmark --table`` and
the arm's pick place it; ``evaluation.rest.rest_on_table``, which every run with a table now
runs and warns from), simulated for 2 s under gravity; prints how far its centre of mass
moved and how far it turned. An object that falls over before a hand arrives cannot be picked
as modelled (the hand-alone pick test starts from the closed grasp, so it does not see this;
the arm, which arrives after a second, does).

Measured (2026-12-25, at 1add1fc and after): 28 of 31 stay at rest (their centre moves under
2 mm and they turn under 1 degree; the hinge door settles 1 mm); pybullet's torus stands on its
rim and falls flat (its centre 6.8 cm down, 98 degrees over); the basketball hoop settles 6
degrees and the handlebar 5.5. (On the 0.8 m table the arm's scene had until then the counter
top, wider than it, fell off.)

    python benchmarks/rest_on_table.py [--seconds 2]
"""

from __future__ import annotations

import argparse
import logging

from drake_holegrasp.config import table_under
from drake_holegrasp.evaluation.rest import rest_on_table
from drake_holegrasp.objects.caging_set import benchmark_objects, load_benchmark_mesh


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.ERROR)
    still = 0
    objects = benchmark_objects()
    for obj in objects:
        mesh = load_benchmark_mesh(obj)
        rest = rest_on_table(mesh, table_under(mesh.vertices), seconds=args.seconds)
        still += rest.rests
        print(f"{obj.name:22s} centre moved {100 * rest.moved:7.1f} cm (height "
              f"{100 * rest.drop:+7.1f} cm), turned {rest.turned:5.1f} deg"
              + ("" if rest.rests else "  <- not at rest"))
    print(f"{still} of {len(objects)} objects stay at rest on the table for {args.seconds:g} s")


if __name__ == "__main__":
    main()
