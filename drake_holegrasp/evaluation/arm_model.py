"""The arm that executes grasps (issue 37 item 4): pybullet's KUKA LBR iiwa 14 with the
BH8-280 on its flange, added to a plant.

The arm is pybullet's iiwa model (``pybullet_data/kuka_iiwa/model.urdf``, Bullet's example
data, zlib licence), read from the installed package, not copied; its visual meshes are kept
and its collision meshes dropped (a planned execution keeps the arm clear of everything,
:mod:`.arm_clearance` checks it on those meshes, and Drake's contact needs no convex hull of
pybullet's STL files). Its joints get PD actuators (SAP's implicit PD, stiff as the real arm's
position control), the hand's finger motors the library's gains.
"""

from __future__ import annotations

import re
from pathlib import Path

from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PdControllerGains

from ..errors import HolegraspError
from ..hand.barrett_sdf import MODEL_PATH
from ..hand.layout import DISTAL_JOINTS, HAND_JOINTS
from ..hand.transmission import FINGER_GAINS

#: The iiwa's link 7 to its flange face, where the hand's base (``bh_palm``) mounts (m).
FLANGE = RigidTransform([0.0, 0.0, 0.045])
#: The arm joints' PD gains (N m/rad, N m s/rad) and effort limit (N m).
ARM_GAINS, ARM_EFFORT = (20000.0, 400.0), 300.0


class ReachError(HolegraspError):
    """The arm cannot reach a pose of the grasp's path from any place tried."""


def arm_model() -> str:
    """The iiwa's URDF text with its collision elements dropped and its meshes' paths made
    absolute (``file://``).

    Raises:
        HolegraspError: pybullet's data is not installed (it comes with the test extras).
    """
    try:
        import pybullet_data
    except ImportError:
        raise HolegraspError("the arm model is pybullet's KUKA iiwa: install the project's "
                             "locked set (make install) for pybullet_data") from None
    path = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
    text = re.sub(r"<collision>.*?</collision>", "", path.read_text(), flags=re.S)
    return text.replace('filename="meshes/', f'filename="file://{path.parent}/meshes/')


def add_arm_and_hand(plant: MultibodyPlant, arm_base: RigidTransform, *,
                     actuated: bool) -> tuple:
    """The iiwa welded at ``arm_base`` with the BH8-280 on its flange, in an unfinalised
    plant; with ``actuated``, PD actuators on the arm's joints and the library's gains on
    the hand's. Returns (arm instance, hand instance, the arm's seven joints)."""
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (arm,) = parser.AddModelsFromString(arm_model(), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("lbr_iiwa_link_0", arm),
                     arm_base)
    (hand,) = parser.AddModels(str(MODEL_PATH))
    plant.WeldFrames(plant.GetFrameByName("lbr_iiwa_link_7", arm),
                     plant.GetFrameByName("bh_palm", hand), FLANGE)
    joints = [plant.GetJointByName(f"lbr_iiwa_joint_{k}", arm) for k in range(1, 8)]
    if actuated:
        for joint in joints:
            actuator = plant.AddJointActuator(f"{joint.name()}_actuator", joint, ARM_EFFORT)
            actuator.set_controller_gains(PdControllerGains(p=ARM_GAINS[0], d=ARM_GAINS[1]))
        for name in HAND_JOINTS + DISTAL_JOINTS:  # by name: no indices before Finalize
            plant.GetJointActuatorByName(name, hand).set_controller_gains(
                PdControllerGains(p=FINGER_GAINS[0], d=FINGER_GAINS[1]))
    return arm, hand, joints
