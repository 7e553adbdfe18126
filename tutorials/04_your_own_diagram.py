"""Tutorial 4: our hand and our systems in a Drake diagram of your own.

You have your own DiagramBuilder and MultibodyPlant, and an object of your own
(any closed mesh; here a ring made with trimesh). This adds the BH8-280 to your
plant, wires our LeafSystems to it by port name, runs it with a Simulator, and
writes a Meshcat recording:

    point cloud -> LoopExtractor -> SegmentSelector -> TopologyCoordinates
      -> JacobianTransposeController -> AutoGrasp -> TorqueSwitch -> your plant
      -> LinkingMonitor

    .venv/bin/python tutorials/04_your_own_diagram.py [--out out/tutorial_04.html]
"""

from __future__ import annotations

import argparse

import numpy as np
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    DiscreteContactApproximation,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from drake_holegrasp.config import GraspConfig
from drake_holegrasp.hand import add_barrett_hand
from drake_holegrasp.objects import sample_surface
from drake_holegrasp.objects.in_plant import add_mesh_object
from drake_holegrasp.sim.grasp_diagram import loops_of, object_distance, plan_start, target_frame
from drake_holegrasp.sim.meshcat_draw import look_at, write_html
from drake_holegrasp.systems import (
    AutoGrasp,
    JacobianTransposeController,
    LinkingMonitor,
    LoopExtractor,
    SegmentSelector,
    TopologyCoordinates,
    TorqueSwitch,
    to_point_cloud,
)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/tutorial_04.html")
    parser.add_argument("--duration", type=float, default=8.0, help="simulated seconds")
    args = parser.parse_args(argv)

    # Your scene: a plant (discrete, SAP, hydroelastic) and your object, welded.
    config = GraspConfig()  # every default in one place: time steps, gains, clearances
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, config.time_step)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    plant.set_contact_model(ContactModel.kHydroelastic)
    ring = trimesh.creation.annulus(r_min=0.05, r_max=0.075, height=0.025, sections=64)
    body = add_mesh_object(plant, ring)  # rigid hydroelastic: the hole stays a hole

    # What the robot sees of it, and the grasp target: segment 0 of its first loop.
    points = sample_surface(ring, 1500, noise=0.002, seed=0)
    loops = loops_of(points)
    params = config.controller  # the controller, with the hand's pre-shape
    p0 = params.initial_state()
    start = plan_start(target_frame(loops, 0, 0), params=params)

    # Our hand, on its 6-DoF base, starting pre-shaped 0.5 m from the target.
    hand = add_barrett_hand(plant, RigidTransform(RotationMatrix(start.rotation),
                                                  start.base_position), p_initial=p0)
    plant.Finalize()
    meshcat = Meshcat()
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)

    # Our systems, wired by port name.
    cloud = builder.AddSystem(ConstantValueSource(AbstractValue.Make(to_point_cloud(points))))
    extractor = builder.AddSystem(LoopExtractor())
    selector = builder.AddSystem(SegmentSelector(loop=0, segment=0))
    coords = builder.AddSystem(TopologyCoordinates(hand, object_distance(ring)))
    controller = builder.AddSystem(JacobianTransposeController(
        hand, p0=p0, params=params, period=config.control_period))
    # The auto-grasp and the motors act on contacts and motor angles, which change only at
    # the plant's step: they run at it, as build_grasp_diagram runs them.
    auto = builder.AddSystem(AutoGrasp(hand, plant.GetCollisionGeometriesForBody(body),
                                       period=plant.time_step(), params=config.auto_grasp))
    switch = builder.AddSystem(TorqueSwitch(hand, period=plant.time_step(),
                                            motor_initial=p0[7:]))
    linking = builder.AddSystem(LinkingMonitor(hand))
    state = plant.get_state_output_port()
    connect = builder.Connect
    connect(cloud.get_output_port(), extractor.GetInputPort("point_cloud"))
    connect(extractor.GetOutputPort("loops"), selector.GetInputPort("loops"))
    for system in (coords, auto, linking):
        connect(state, system.GetInputPort("plant_state"))
    connect(selector.GetOutputPort("segment"), coords.GetInputPort("segment"))
    connect(selector.GetOutputPort("segment"), linking.GetInputPort("segment"))
    for name in ("gamma", "jacobian", "hand_state"):
        connect(coords.GetOutputPort(name), controller.GetInputPort(name))
    connect(controller.GetOutputPort("target"), auto.GetInputPort("p_command_in"))
    connect(controller.GetOutputPort("converged"), auto.GetInputPort("converged"))
    connect(plant.get_contact_results_output_port(), auto.GetInputPort("contact_results"))
    connect(switch.GetOutputPort("motor_position"), auto.GetInputPort("motor_position"))
    connect(auto.GetOutputPort("motor_command"), switch.GetInputPort("motor_command"))
    connect(state, switch.GetInputPort("plant_state"))
    connect(switch.GetOutputPort("desired_state"),
            plant.get_desired_state_input_port(hand.instance))
    diagram = builder.Build()

    # Run it, recorded.
    simulator = Simulator(diagram)
    look_at(meshcat, np.vstack([points, start.palm_centre[None]]), 0.9)
    visualizer.StartRecording()
    simulator.AdvanceTo(args.duration)
    visualizer.StopRecording()
    visualizer.PublishRecording()
    write_html(meshcat, args.out)
    root = simulator.get_context()
    link = linking.GetOutputPort("linking").Eval(linking.GetMyContextFromRoot(root))
    phase = auto.GetOutputPort("phase").Eval(auto.GetMyContextFromRoot(root))[0]
    print(f"after {args.duration:.1f} s: auto-grasp phase {int(phase)}, Gauss linking of "
          f"alpha_1, alpha_2 with the ring's loop: {link[0]:.2f}, {link[1]:.2f}")
    print(f"wrote {args.out}")
    return {"linking": link.tolist(), "phase": int(phase)}


if __name__ == "__main__":
    main()
