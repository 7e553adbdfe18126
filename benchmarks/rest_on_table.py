"""Does each benchmark object rest where the table benchmark puts it? Each object alone, free, in
its model's frame on a table under its lowest point (as ``experiment benchmark --table`` and
the arm's pick place it), simulated for 2 s under gravity; prints how far its centre of mass
moved and how far it turned. An object that falls over before a hand arrives cannot be picked
as modelled (the hand-alone pick test starts from the closed grasp, so it does not see this;
the arm, which arrives after a second, does).

Measured (2026-12-25, at cfdb7f6): 27 of 31 stay at rest (their centre moves under 2 mm and
they turn under 1 degree; the hinge door settles 1 mm); pybullet's torus stands on its rim and
falls flat (its centre 7.6 cm down, 90 degrees over); the counter top falls past the 0.8 m
table the arm's scene gives it (the top is wider); the basketball hoop settles 6 degrees and
the handlebar 5.5.

    python benchmarks/rest_on_table.py [--seconds 2]
"""

from __future__ import annotations

import argparse
import logging
from dataclasses import asdict

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_holegrasp.config import PlantSettings, table_under
from drake_holegrasp.objects.caging_set import benchmark_objects, load_benchmark_mesh
from drake_holegrasp.objects.in_plant import add_floor, add_mesh_object
from drake_holegrasp.objects.mass import DEFAULT_DENSITY

#: The table's side (m), as the arm's pick scene has it (evaluation.arm_pick.new_arm_scene).
TABLE_SIZE = 0.8
#: At rest: the centre of mass moved less than this (m) and the object turned less (deg).
REST_MOVE, REST_TURN = 0.002, 1.0


def settle(mesh, seconds: float) -> tuple[float, float, float]:
    """(how far the centre of mass moved (m), its height change (m), the turn (deg)) of the
    mesh left free on a table under its lowest point for ``seconds``."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        **asdict(PlantSettings(time_step=0.004))), builder)
    body = add_mesh_object(plant, mesh, pose=RigidTransform(), welded=False,
                           density=DEFAULT_DENSITY)
    add_floor(plant, table_under(mesh.vertices), size=TABLE_SIZE)
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    com = body.default_com()
    before = plant.EvalBodyPoseInWorld(context, body).multiply(com)
    simulator.AdvanceTo(seconds)
    pose = plant.EvalBodyPoseInWorld(context, body)
    after = pose.multiply(com)
    return (float(np.linalg.norm(after - before)), float(after[2] - before[2]),
            float(np.degrees(pose.rotation().ToAngleAxis().angle())))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.ERROR)
    still = 0
    objects = benchmark_objects()
    for obj in objects:
        moved, drop, turn = settle(load_benchmark_mesh(obj), args.seconds)
        rests = moved < REST_MOVE and turn < REST_TURN
        still += rests
        print(f"{obj.name:22s} centre moved {100 * moved:7.1f} cm (height {100 * drop:+7.1f} cm),"
              f" turned {turn:5.1f} deg{'' if rests else '  <- not at rest'}")
    print(f"{still} of {len(objects)} objects stay at rest on the table for {args.seconds:g} s")


if __name__ == "__main__":
    main()
