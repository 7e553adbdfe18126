# ruff: noqa: E501  (XML templates read better unwrapped)
"""The Shadow Dexterous Hand (a human-sized hand) as SDFormat, from the kinematics of the MuJoCo
model that gymnasium-robotics ships (``envs/assets/hand/robot.xml``; ShadowRobot's model adapted
by OpenAI and Vikash Kumar, Apache License 2.0: ``models/LICENSE.shadow_hand.md``).

The link lengths, joint positions, axes and ranges and the collision capsules and boxes are
that model's (the forearm and wrist are left out: the hand hangs from its palm, as the
Barrett does). What is ours:

* **The hand frame** ``sh_palm`` (the base the 6-DoF joints move): z along the palm normal
  (out of the palm face), y from the fingers towards the wrist, origin on the back of the palm
  behind the palm centre; the model's palm frame is the fixed frame ``palm_mjcf``. The palm
  face is ``PALM_SURFACE_Z`` above the origin.
* **The grasping fingers** as the BH8-280's interface names them: F1 is the index finger, F2
  the middle finger (their abductions the spread, F2's mirroring F1's), F3 the thumb, held in
  opposition (THJ4 fixed at ``THUMB_OPPOSITION``, THJ2 and THJ0 at 0). Each finger's motor
  turns its proximal joint (index and middle J2, thumb THJ3) and, through the transmission,
  its ``distal`` joint (index and middle J1, thumb THJ1, whose positive half of its range
  turns the tip to the index's); the index's and middle's last joints (J0) follow their J1
  one to one, as the Shadow hand's coupled distal joints do. Every joint keeps the model's
  range (the thumb's THJ1 its positive half).
* **The ring and little fingers** are held curled into the palm (fixed joints at
  ``CURLED``): the hand grasps with thumb, index and middle, the three the paper's control
  curves use.

Collision geometry is compliant hydroelastic primitives with the Barrett's contact
properties. As in the source model (its hand geoms have ``contype`` 1 and ``conaffinity`` 0),
the hand's links do not collide with each other, only with the object and the table.

``python -m drake_holegrasp.hand.shadow_sdf`` rewrites ``models/shadow_hand.sdf``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .barrett_sdf import MODEL_DIR, inertial_xml, proximity_xml

MODEL_PATH = MODEL_DIR / "shadow_hand.sdf"

#: The model's palm frame seen from ours: x_H = -x_m, y_H = -z_m, z_H = -y_m, and the
#: palm centre (0.011, -0.0111, 0.038)_m on our z axis.
PALM_CENTRE_M = np.array([0.011, -0.0111, 0.038])
PALM_HALF_THICKNESS = 0.0111
PALM_SURFACE_Z = 2 * PALM_HALF_THICKNESS
R_H_M = np.array([[-1.0, 0, 0], [0, 0, -1.0], [0, -1.0, 0]])
#: The palm boxes of the model (centre, half sizes) in its palm frame.
PALM_BOXES = (((0.011, 0.0, 0.038), (0.032, 0.0111, 0.049)),
              ((-0.032, 0.0, 0.014), (0.011, 0.0111, 0.025)))

SPREAD_RANGE = (-0.349, 0.349)  # FFJ3
PROXIMAL_RANGE = (0.0, 1.571)  # FFJ2, MFJ2 (the thumb's THJ3 to 1.222)
THUMB_PROXIMAL_RANGE = (0.0, 1.222)
DISTAL_RANGE = (0.0, 1.571)  # FFJ1, MFJ1 (the thumb's THJ1, turned, to 0.524)
THUMB_DISTAL_RANGE = (0.0, 0.524)
THUMB_OPPOSITION = 1.047  # THJ4 at its limit: the thumb faces the fingers
CURLED = (1.4, 1.2, 0.8)  # ring and little J2, J1, J0
#: The hand-size rule's finger (m): the middle phalanx, 2 x 8.05 mm. The links that go
#: through a hole when the fingers hook it are the middle and distal phalanges (16.1 and
#: 14.1 mm thick); the proximal (20 mm) stays at its mouth, so a hole must be wider than the
#: middle one.
FINGER_THICKNESS = 0.0161
FINGER_RADIUS = 0.010
#: The hand's half-widths (m) seen along its approach, across the four fingers' knuckles and
#: along them (the palm's half length).
HAND_FOOTPRINT = (0.045, 0.05)

MASS = {"palm": 0.3, "knuckle": 0.008, "proximal": 0.014, "middle": 0.012, "distal": 0.01,
        "th_proximal": 0.016, "th_middle": 0.016, "th_distal": 0.016}
EFFORT = {"spread": 0.5, "proximal": 1.0, "distal": 0.6}  # N m


@dataclass(frozen=True)
class Phalanx:
    """One link of a finger: its name suffix, offset from the parent joint (m, in the
    parent's frame along z), capsule radius and half length, mass."""

    suffix: str
    offset: float
    radius: float
    half: float
    mass: float


FINGER_LINKS = (Phalanx("proximal", 0.0, 0.010, 0.0225, MASS["proximal"]),
                Phalanx("distal", 0.045, 0.00805, 0.0125, MASS["middle"]),
                Phalanx("tip", 0.025, 0.00705, 0.012, MASS["distal"]))
FINGER_TIP = 0.026
THUMB_LINKS = (Phalanx("proximal", 0.0, 0.013, 0.019, MASS["th_proximal"]),
               Phalanx("distal", 0.038, 0.011, 0.016, MASS["th_middle"]),
               Phalanx("tip", 0.032, 0.00918, 0.013, MASS["th_distal"]))
THUMB_TIP = 0.0275


def _pose(xyz, rpy=(0.0, 0.0, 0.0)) -> str:
    return " ".join(f"{v:.9g}" for v in (*xyz, *rpy))


def _palm_pose() -> str:
    """The model's palm frame in ours (SDF x y z roll pitch yaw)."""
    R = R_H_M
    t = np.array([0.0, 0.0, PALM_SURFACE_Z]) - R @ PALM_CENTRE_M
    # R = Rz(yaw) Ry(pitch) Rx(roll)
    pitch = -np.arcsin(R[2, 0])
    roll, yaw = np.arctan2(R[2, 1], R[2, 2]), np.arctan2(R[1, 0], R[0, 0])
    return _pose(t, (roll, pitch, yaw))


def _geometry(kind: str, size: str) -> str:
    return f"<geometry><{kind}>{size}</{kind}></geometry>"


def _capsule(name: str, link: Phalanx, rgba: str) -> str:
    geom = _geometry("capsule", f"<radius>{link.radius:.6g}</radius>"
                                f"<length>{2 * link.half:.6g}</length>")
    z = link.half  # the model's capsules run from their joint along the link
    return f"""      <collision name="{name}_collision">
        <pose>0 0 {z:.6g} 0 0 0</pose>
        {geom}
{proximity_xml(link.radius)}      </collision>
      <visual name="{name}_visual">
        <pose>0 0 {z:.6g} 0 0 0</pose>
        {geom}
        <material><diffuse>{rgba}</diffuse></material>
      </visual>
"""


def _link(name: str, parent_frame: str, pose: str, link: Phalanx, rgba: str) -> str:
    r, h = link.radius, link.half
    side = link.mass * (3 * r * r + (2 * h) ** 2) / 12
    return f"""    <link name="{name}">
      <pose relative_to="{parent_frame}">{pose}</pose>
{inertial_xml(link.mass, (0, 0, h), (side, side, link.mass * r * r / 2))}{_capsule(name, link, rgba)}    </link>
"""


def _joint(name: str, parent: str, child: str, axis, limits, effort: float,
           mimic: tuple[str, float] | None = None) -> str:
    if limits is None:
        return f"""    <joint name="{name}" type="fixed">
      <parent>{parent}</parent>
      <child>{child}</child>
    </joint>
"""
    extra = ""
    if mimic:
        extra = f'\n      <drake:mimic joint="{mimic[0]}" multiplier="{mimic[1]:g}" offset="0"/>'
    return f"""    <joint name="{name}" type="revolute">
      <parent>{parent}</parent>
      <child>{child}</child>
      <axis>
        <xyz>{_pose(axis)}</xyz>
        <limit><lower>{limits[0]:.9g}</lower><upper>{limits[1]:.9g}</upper>
          <effort>{effort:g}</effort><velocity>3</velocity></limit>
        <dynamics><damping>0.01</damping></dynamics>
      </axis>{extra}
    </joint>
"""


def _finger(name: str, knuckle_m, *, spread: tuple | None, curled: tuple | None) -> str:
    """A four-joint finger from its knuckle (J3 abduction, J2, J1, J0 flexions about x).

    Args:
        spread: (limits, mimic) of its abduction, or None to fix it at 0.
        curled: (J2, J1, J0) fixed angles, or None for the driven finger (J0 follows J1).
    """
    grey = "0.80 0.78 0.74 1"
    out = [f"""    <link name="{name}_knuckle_link">
      <pose relative_to="palm_mjcf">{_pose(knuckle_m)}</pose>
{inertial_xml(MASS['knuckle'], (0, 0, 0), (1e-6, 1e-6, 1e-6))}    </link>
"""]
    if spread is None:
        out.append(_joint(f"{name}_spread", "sh_palm", f"{name}_knuckle_link", None, None, 0))
    else:
        limits, mimic = spread
        out.append(_joint(f"{name}_spread", "sh_palm", f"{name}_knuckle_link", (0, 1, 0),
                          limits, EFFORT["spread"] if mimic is None else 0, mimic))
    parent = f"{name}_knuckle_link"
    names = ("proximal", "distal", "dip")
    for k, (link, jname) in enumerate(zip(FINGER_LINKS, names)):
        angle = 0.0 if curled is None else curled[k]
        child = f"{name}_{link.suffix}_link"
        out.append(_link(child, parent, _pose((0, 0, link.offset), (angle, 0, 0)), link, grey))
        if curled is not None:
            out.append(_joint(f"{name}_{jname}", parent, child, None, None, 0))
        else:
            limits = PROXIMAL_RANGE if jname == "proximal" else DISTAL_RANGE
            mimic = (f"{name}_distal", 1.0) if jname == "dip" else None
            effort = 0 if mimic else EFFORT[jname]
            out.append(_joint(f"{name}_{jname}", parent, child, (1, 0, 0), limits, effort, mimic))
        parent = child
    if curled is None:
        out.append(_tip_frame(name, FINGER_TIP))
    return "".join(out)


def _tip_frame(name: str, z: float) -> str:
    return f"""    <frame name="{name}_tip" attached_to="{name}_tip_link">
      <pose relative_to="{name}_tip_link">0 0 {z:.6g} 0 0 0</pose>
    </frame>
"""


def _thumb() -> str:
    """The thumb from its base (THJ4 fixed in opposition, THJ3 flexes, THJ2 fixed, THJ1
    turns the tip towards the fingers, THJ0 held straight)."""
    skin = "0.80 0.78 0.74 1"
    base = _pose((0.034, -0.009, 0.029), (0, 0.785, 0))
    out = [f"""    <frame name="f3_base" attached_to="sh_palm">
      <pose relative_to="palm_mjcf">{base}</pose>
    </frame>
    <link name="f3_knuckle_link">
      <pose relative_to="f3_base">{_pose((0, 0, 0), (0, 0, -THUMB_OPPOSITION))}</pose>
{inertial_xml(0.01, (0, 0, 0), (1e-6, 1e-6, 1e-6))}    </link>
""", _joint("f3_opposition", "sh_palm", "f3_knuckle_link", None, None, 0)]
    prox, mid, dist = THUMB_LINKS
    out.append(_link("f3_proximal_link", "f3_knuckle_link", _pose((0, 0, 0)), prox, skin))
    out.append(_joint("f3_proximal", "f3_knuckle_link", "f3_proximal_link", (1, 0, 0),
                      THUMB_PROXIMAL_RANGE, EFFORT["proximal"]))
    out.append(_link("f3_distal_link", "f3_proximal_link", _pose((0, 0, mid.offset)), mid, skin))
    out.append(_joint("f3_distal", "f3_proximal_link", "f3_distal_link", (0, 1, 0),
                      THUMB_DISTAL_RANGE, EFFORT["distal"]))
    out.append(_link("f3_tip_link", "f3_distal_link", _pose((0, 0, dist.offset)), dist, skin))
    out.append(_joint("f3_dip", "f3_distal_link", "f3_tip_link", None, None, 0))
    out.append(_tip_frame("f3", THUMB_TIP))
    return "".join(out)


def _palm() -> str:
    boxes = []
    for k, (centre, half) in enumerate(PALM_BOXES):
        c = R_H_M @ (np.asarray(centre) - PALM_CENTRE_M) + [0, 0, PALM_SURFACE_Z]
        size = np.abs(R_H_M) @ (2 * np.asarray(half))
        geom = _geometry("box", f"<size>{_pose(size)}</size>")
        boxes.append(f"""      <collision name="palm{k}_collision">
        <pose>{_pose(c)}</pose>
        {geom}
{proximity_xml(None)}      </collision>
      <visual name="palm{k}_visual">
        <pose>{_pose(c)}</pose>
        {geom}
        <material><diffuse>0.30 0.30 0.33 1</diffuse></material>
      </visual>
""")
    return f"""    <link name="sh_palm">
{inertial_xml(MASS['palm'], (0, 0, PALM_HALF_THICKNESS), (3e-4, 1e-4, 3e-4))}{''.join(boxes)}    </link>
    <frame name="palm_mjcf" attached_to="sh_palm">
      <pose relative_to="sh_palm">{_palm_pose()}</pose>
    </frame>
    <frame name="palm_centre" attached_to="sh_palm">
      <pose relative_to="sh_palm">0 0 {PALM_SURFACE_Z:.6g} 0 0 0</pose>
    </frame>
"""


def shadow_sdf_text() -> str:
    """The SDFormat text of the Shadow hand model."""
    fingers = (_finger("f1", (0.033, 0, 0.095), spread=(SPREAD_RANGE, None), curled=None)
               + _finger("f2", (0.011, 0, 0.099), spread=(SPREAD_RANGE, ("f1_spread", -1.0)),
                         curled=None)
               + _finger("ring", (-0.011, 0, 0.095), spread=None, curled=CURLED)
               + _finger("little", (-0.034, 0, 0.088), spread=None, curled=CURLED))
    links = ["sh_palm"] + [f"{f}_{k}_link" for f in ("f1", "f2", "ring", "little", "f3")
                           for k in ("knuckle", "proximal", "distal", "tip")]
    members = "".join(f"      <drake:member>{m}</drake:member>\n" for m in links)
    return f"""<?xml version="1.0"?>
<!-- Shadow Dexterous Hand for drake_holegrasp. Generated by drake_holegrasp/hand/shadow_sdf.py
     from the kinematics of gymnasium-robotics' MuJoCo model (Apache License 2.0, see
     LICENSE.shadow_hand.md); edit that file. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="shadow_hand">
{_palm()}{fingers}{_thumb()}    <drake:collision_filter_group name="hand_links">
{members}      <drake:ignored_collision_filter_group>hand_links</drake:ignored_collision_filter_group>
    </drake:collision_filter_group>
  </model>
</sdf>
"""


def write_shadow_sdf(path: Path = MODEL_PATH) -> Path:
    """Write the Shadow hand's SDFormat model (``models/shadow_hand.sdf``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(shadow_sdf_text())
    return path


if __name__ == "__main__":
    print(write_shadow_sdf())
