"""Benchmark: the Barrett hand closing freely, and closing on a bar, on one core.

The four motors are commanded through the hand's TorqueSwitch, as in the grasp
diagram. Prints the time step, contact settings, simulated time, wall time, the
real-time factor (simulated / wall; the target is >= 2), and the clutch states.

    python benchmarks/hand.py
"""

from __future__ import annotations

import os
import time

import numpy as np
import trimesh
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from drake_holegrasp.config import DEFAULT_TIME_STEP, PlantSettings
from drake_holegrasp.diagrams.scene import drive_hand, make_hand_scene


def run(label: str, time_step: float, object_mesh=None, pose=None, duration=1.0) -> None:
    scene = make_hand_scene(object_mesh=object_mesh, object_pose=pose,
                            plant=PlantSettings(time_step=time_step))
    target = np.r_[np.zeros(6), 0.0, 2.0, 2.0, 2.0]
    src = scene.builder.AddSystem(ConstantVectorSource(target))
    switch = drive_hand(scene, src.get_output_port())
    simulator = Simulator(scene.builder.Build())
    simulator.Initialize()
    t0 = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    ctx = scene.plant.GetMyContextFromRoot(simulator.get_context())
    contacts = scene.plant.get_contact_results_output_port().Eval(ctx).num_hydroelastic_contacts()
    print(f"{label:<22} dt={time_step * 1e3:.1f} ms  SAP, hydroelastic  sim {duration:.1f} s  "
          f"wall {wall:.3f} s  real-time factor {duration / wall:5.2f}  "
          f"contact patches at end {contacts}  clutches engaged "
          f"{switch.GetOutputPort('engaged').Eval(switch.GetMyContextFromRoot(simulator.get_context()))}",
          flush=True)


def main() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    bar = trimesh.creation.cylinder(radius=0.015, height=0.2, sections=48)
    bar_pose = RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2), [0.0, 0.0, 0.125])
    for dt in (0.001, DEFAULT_TIME_STEP):
        run("close freely", dt)
        run("close on a 3 cm bar", dt, bar, bar_pose)


if __name__ == "__main__":
    main()
