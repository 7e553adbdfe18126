"""The inputs a system needs to put the hand where the plant has it."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem, ValueProducer

from ..hand.plant import Hand


class HandStateReader:
    """Declares a system's ``plant_state`` and ``start_pose`` inputs, and a cache entry
    holding a plant context posed from them for the hand's kinematics.

    ``start_pose`` (AbstractValue[RigidTransform], X_WS) is where the hand's start frame
    is in this run. Left unconnected it is the pose the hand was added with, so a
    diagram built for one start pose needs nothing more; a diagram that serves many
    start poses fixes it per run (see ``diagrams.grasp_diagram``).

    The posed plant context lives in the system's own context (a cache entry that is out
    of date whenever either input changes), so two contexts of one diagram never share it.
    """

    def __init__(self, system: LeafSystem, hand: Hand):
        plant = hand.plant
        self.hand = hand
        self._nq = plant.num_positions()
        self.plant_state = system.DeclareVectorInputPort(
            "plant_state", plant.num_positions() + plant.num_velocities())
        self.start_pose = system.DeclareAbstractInputPort(
            "start_pose", AbstractValue.Make(RigidTransform()))
        self._posed = system.DeclareCacheEntry(
            "posed_plant_context",
            ValueProducer(allocate=lambda: AbstractValue.Make(plant.CreateDefaultContext()),
                          calc=self._pose),
            {self.plant_state.ticket(), self.start_pose.ticket()})

    def start(self, context) -> RigidTransform:
        """X_WS in this context (the hand's default if the port is unconnected)."""
        if self.start_pose.HasValue(context):
            return self.start_pose.Eval(context)
        return self.hand.start

    def hand_context(self, context):
        """A plant context at the plant state and start pose of ``context`` (read only)."""
        return self._posed.Eval(context)

    def _pose(self, context, value) -> None:
        plant_context = value.get_mutable_value()
        x = self.plant_state.Eval(context)
        self.hand.plant.SetPositions(plant_context, x[: self._nq])
        self.hand.set_start(plant_context, self.start(context))
