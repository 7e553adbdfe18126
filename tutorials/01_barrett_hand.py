"""Tutorial 1: the Barrett BH8-280 hand in Drake.

Builds a MultibodyPlant with the hand on its PD-driven 6-DoF base and its
TorqueSwitch transmission, then plays a script of the four motor commands (and
the base pose): close from the flat open hand, open, spread, spread back, move
under a door-handle bar, and close on it: the proximal links stop on the bar,
the clutches break away, and the distal links wrap round it. Writes a Meshcat
recording you can open offline.

    .venv/bin/python tutorials/01_barrett_hand.py [--out out/tutorial_01.html]
"""

from __future__ import annotations

import argparse

import numpy as np
import trimesh
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_holegrasp.hand import STATE_NAMES
from drake_holegrasp.sim.meshcat_draw import look_at
from drake_holegrasp.sim.recording import simulate_and_record
from drake_holegrasp.sim.scene import drive_hand, make_hand_scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/tutorial_01.html")
    args = parser.parse_args()

    # A 2.6 cm door-handle bar along the palm's x axis, 40 cm above the hand's base.
    bar = trimesh.creation.cylinder(radius=0.013, height=0.2, sections=48)
    bar_pose = RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2), [0.0, 0.0, 0.40])

    meshcat = Meshcat()
    scene = make_hand_scene(object_mesh=bar, object_pose=bar_pose, meshcat=meshcat)
    hand = scene.hand

    # Key frames of the desired state p = (x, y, z, yaw, pitch, roll, spread, f1, f2, f3).
    def p(z=0.0, spread=0.0, close=0.0):
        return np.r_[0.0, 0.0, z, 0.0, 0.0, 0.0, spread, close, close, close]

    keys = [(0.0, p()), (1.0, p(close=2.1)), (2.0, p()), (3.0, p(spread=np.pi / 2)),
            (4.0, p()), (5.0, p(z=0.29)), (6.5, p(z=0.29, close=2.4)), (7.5, p(z=0.29, close=2.4))]
    times = [t for t, _ in keys]
    commands = np.array([x for _, x in keys]).T
    source = scene.builder.AddSystem(
        TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, commands)))
    switch = drive_hand(scene, source.get_output_port())
    diagram = scene.builder.Build()
    simulator = Simulator(diagram)
    look_at(meshcat, np.array([[-0.15, -0.15, 0.0], [0.15, 0.15, 0.45]]), 1.2)
    wall = simulate_and_record(simulator, times[-1], scene.visualizer, meshcat, args.out)

    ctx = scene.plant.GetMyContextFromRoot(simulator.get_context())
    final = hand.get_state(ctx)
    print(f"simulated {times[-1]:.1f} s in {wall:.2f} s wall "
          f"(real-time factor {times[-1] / wall:.1f})")
    print("final state: " + ", ".join(f"{n}={v:.3f}" for n, v in zip(STATE_NAMES, final)))
    results = scene.plant.get_contact_results_output_port().Eval(ctx)
    total = sum(np.linalg.norm(results.hydroelastic_contact_info(i).F_Ac_W().translational())
                for i in range(results.num_hydroelastic_contacts()))
    print(f"closed on the bar: {results.num_hydroelastic_contacts()} contact patches, "
          f"{total:.1f} N in total")
    engaged = switch.GetOutputPort("engaged").Eval(switch.GetMyContextFromRoot(
        simulator.get_context()))
    distal = hand.distal_angles(scene.plant.GetPositions(ctx))
    print("TorqueSwitch engaged (F1, F2, F3): " + ", ".join(f"{e:.0f}" for e in engaged)
          + "; distal angles (deg): " + ", ".join(f"{np.rad2deg(d):.0f}" for d in distal))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
