# ruff: noqa: E501  (XML templates read better unwrapped)
"""The Barrett BH8-280 hand as SDFormat (with Drake extensions), from its public facts.

Kinematics (palm frame: z is the palm normal / approach direction, the palm
surface at z = 80 mm), after Barrett's DH table (the same in ROS's
``bh280.urdf.xacro``, GraspIt!'s ``BarrettBH8_280.xml`` and OpenRAVE's
``barretthand``):

* F1 and F2 knuckles at x = -25 / +25 mm on vertical spread axes, with opposite
  axis signs so one positive spread angle opens both symmetrically; F2's
  spread mimics F1's (one motor). F3 is fixed, opposite them.
* Each finger's proximal joint sits A1 = 50 mm radially out from its spread
  axis, 75.4 mm above the base. **Joint zero is the flat, open hand**: at a
  proximal angle of 0 the 70 mm proximal link points radially outward,
  Phi2 = 2.46 deg above the palm plane; closing turns it up through the palm
  normal (at 87.5 deg) and over the palm, to 140 deg.
* The distal link carries Phi3 = 42 deg of zero offset in the closing
  direction and reaches the fingertip A3 = 50 mm out. The ``*_tip`` frame is on
  the link's centre line (the DH table's D3 = 9.5 mm puts the contact pad that
  far towards the grasping side; ``TIP_PAD_OFFSET``).
* Ranges: spread 0..180 deg, proximal 0..140 deg, distal 0..48 deg.
* Every finger joint has its own PD actuator: the coupling of one motor to
  two links, distal = proximal / 3 (the 125:1 / 93.75:1 gearing) until the
  proximal link is blocked, then the distal alone (the TorqueSwitch), is the
  hand's transmission, ``drake_holegrasp.hand.torque_switch``.

Collision geometry is compliant hydroelastic primitives (box palm and base,
capsule links with resolution hints); the palm, knuckles and proximal links do
not collide with each other (they overlap at the joints); the distal links
collide with everything, the base housing and the other fingers included.

``python -m drake_holegrasp.hand.barrett_sdf`` rewrites ``models/barrett_bh8_280.sdf``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

MODEL_DIR = Path(__file__).resolve().parent.parent / "models"
MODEL_PATH = MODEL_DIR / "barrett_bh8_280.sdf"

PALM_SURFACE_Z = 0.080
KNUCKLE_X = 0.025
KNUCKLE_Z = 0.0754 - 0.0339
PROXIMAL_RADIAL = 0.050  # A1
PROXIMAL_UP = 0.0339
PROXIMAL_LENGTH = 0.070  # A2
DISTAL_LENGTH = 0.050  # A3
TIP_PAD_OFFSET = 0.0095  # D3: the fingertip pad, off the centre line towards the grasp
PROXIMAL_ZERO_OFFSET = np.deg2rad(2.46)  # Phi2: above the palm plane at joint zero
DISTAL_ZERO_OFFSET = np.deg2rad(42.0)  # Phi3
SPREAD_RANGE = (0.0, np.pi)
PROXIMAL_RANGE = (0.0, np.deg2rad(140.0))
DISTAL_RANGE = (0.0, np.deg2rad(48.0))
DISTAL_RATIO = 1.0 / 3.0
FINGER_RADIUS = 0.009
PALM_PAD = (0.076, 0.046, 0.012)  # x, y, z extents of the pad; its top is the palm surface
BASE_BOX = (0.090, 0.090, PALM_SURFACE_Z - 0.012)  # the motor housing below it
#: A finger link's thickness (m): the hand-size rule's hole must be wider.
FINGER_THICKNESS = 2 * FINGER_RADIUS
#: The hand's half-widths seen along its approach (m): along the finger spread (the
#: knuckles' proximal joints, A1 out) and across it (the motor housing), for the
#: obstruction test's footprint lines (GraspConfig.footprint).
HAND_FOOTPRINT = (PROXIMAL_RADIAL, BASE_BOX[0] / 2)

MASS = {"palm": 0.66, "knuckle": 0.03, "proximal": 0.09, "distal": 0.06}
EFFORT = {"spread": 1.0, "proximal": 1.8, "distal": 1.0}  # N m: about 15 N at a fingertip
HYDROELASTIC_MODULUS = 1e7  # Pa: a stiff rubber skin
MU = 0.6


@dataclass(frozen=True)
class FingerLayout:
    """Where a finger's knuckle sits and which way it points at zero spread."""

    name: str
    knuckle_xyz: tuple[float, float, float]
    yaw: float  # radial direction of the finger in the palm plane
    spread_sign: float  # +1 / -1 spread axis along palm z; 0 for the fixed F3


# As in Barrett's DH table: F1 at x = -Aw, F2 at x = +Aw, both pointing -y at zero
# spread, F3 pointing +y.
FINGERS = (
    FingerLayout("f1", (-KNUCKLE_X, 0.0, KNUCKLE_Z), -np.pi / 2, -1.0),
    FingerLayout("f2", (KNUCKLE_X, 0.0, KNUCKLE_Z), -np.pi / 2, +1.0),
    FingerLayout("f3", (0.0, 0.0, KNUCKLE_Z), +np.pi / 2, 0.0),
)


def _inertia_box(m: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def _inertia_rod(m: float, r: float, length: float) -> tuple[float, float, float]:
    side = m * (3 * r * r + length * length) / 12
    return (side, side, m * r * r / 2)


def inertial_xml(m: float, xyz, diag) -> str:
    """An SDF ``<inertial>`` block: mass m (kg) at xyz (m) with principal moments diag."""
    x, y, z = xyz
    ixx, iyy, izz = diag
    return f"""      <inertial>
        <pose>{x:.6g} {y:.6g} {z:.6g} 0 0 0</pose>
        <mass>{m:.6g}</mass>
        <inertia><ixx>{ixx:.6g}</ixx><iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
"""


def proximity_xml(resolution: float | None) -> str:
    """An SDF compliant-hydroelastic ``<drake:proximity_properties>`` block (``resolution``:
    the mesh resolution hint, m, or None for a box)."""
    hint = (f"\n          <drake:mesh_resolution_hint>{resolution:.6g}</drake:mesh_resolution_hint>"
            if resolution else "")
    return f"""        <drake:proximity_properties>
          <drake:compliant_hydroelastic/>
          <drake:hydroelastic_modulus>{HYDROELASTIC_MODULUS:.6g}</drake:hydroelastic_modulus>{hint}
          <drake:hunt_crossley_dissipation>3.0</drake:hunt_crossley_dissipation>
          <drake:mu_dynamic>{MU}</drake:mu_dynamic>
          <drake:mu_static>{MU}</drake:mu_static>
        </drake:proximity_properties>
"""


def _capsule(name: str, z: float, radius: float, length: float, rgba: str) -> str:
    return f"""      <collision name="{name}_collision">
        <pose>0 0 {z:.6g} 0 0 0</pose>
        <geometry><capsule><radius>{radius:.6g}</radius><length>{length:.6g}</length></capsule></geometry>
{proximity_xml(radius)}      </collision>
      <visual name="{name}_visual">
        <pose>0 0 {z:.6g} 0 0 0</pose>
        <geometry><capsule><radius>{radius:.6g}</radius><length>{length:.6g}</length></capsule></geometry>
        <material><diffuse>{rgba}</diffuse></material>
      </visual>
"""


def _finger(f: FingerLayout) -> str:
    """Links and joints of one finger (knuckle link only for the spreading fingers)."""
    knuckle, prox_parent, prox_frame, prox_pose = _knuckle(f)
    return knuckle + _proximal_and_distal(f, prox_parent, prox_frame, prox_pose)


def _knuckle(f: FingerLayout) -> tuple[str, str, str, str]:
    """The knuckle link and spread joint of a spreading finger (empty text for F3).

    Returns:
        (SDF text, the proximal joint's parent link, the frame the proximal link's pose
        is relative to, that pose).
    """
    kx, ky, kz = f.knuckle_xyz
    out = []
    # The link frames' z runs along the link; at joint zero the proximal link
    # points radially out, Phi2 above the palm plane.
    pitch = np.pi / 2 - PROXIMAL_ZERO_OFFSET
    prox_parent = "bh_palm"
    # Finger frame: origin at the knuckle, x radial, z along the palm normal.
    knuckle_pose = f"{kx:.6g} {ky:.6g} {kz:.6g} 0 0 {f.yaw:.9g}"
    if f.spread_sign:
        prox_parent = f"{f.name}_knuckle_link"
        # Effort 0: no actuator of its own; F2's spread mimics F1's.
        spread_effort = EFFORT["spread"] if f.name == "f1" else 0
        out.append(f"""    <link name="{f.name}_knuckle_link">
      <pose relative_to="bh_palm">{knuckle_pose}</pose>
{inertial_xml(MASS['knuckle'], (0.02, 0, 0.02), _inertia_box(MASS['knuckle'], 0.04, 0.02, 0.03))}      <visual name="{f.name}_knuckle_visual">
        <pose>0.03 0 {PROXIMAL_UP - 0.004:.6g} 0 0 0</pose>
        <geometry><box><size>0.05 0.022 0.014</size></box></geometry>
        <material><diffuse>0.25 0.25 0.28 1</diffuse></material>
      </visual>
    </link>
    <joint name="{f.name}_spread" type="revolute">
      <parent>bh_palm</parent>
      <child>{f.name}_knuckle_link</child>
      <axis>
        <xyz expressed_in="bh_palm">0 0 {f.spread_sign:.0f}</xyz>
        <limit><lower>{SPREAD_RANGE[0]}</lower><upper>{SPREAD_RANGE[1]:.9g}</upper>
          <effort>{spread_effort}</effort><velocity>3</velocity></limit>
        <dynamics><damping>0.05</damping></dynamics>
      </axis>""")
        if f.name == "f2":
            out.append("""      <drake:mimic joint="f1_spread" multiplier="1" offset="0"/>""")
        out.append("    </joint>")
        prox_frame = f"{f.name}_knuckle_link"
        prox_pose = f"{PROXIMAL_RADIAL:.6g} 0 {PROXIMAL_UP:.6g} 0 {pitch:.9g} 0"
    else:
        prox_frame = "bh_palm"
        # F3: the same finger-frame offsets, expressed from its fixed knuckle.
        c, s = np.cos(f.yaw), np.sin(f.yaw)
        px, py = kx + PROXIMAL_RADIAL * c, ky + PROXIMAL_RADIAL * s
        prox_pose = f"{px:.6g} {py:.6g} {kz + PROXIMAL_UP:.6g} 0 {pitch:.9g} {f.yaw:.9g}"
    return "".join(line + "\n" for line in out), prox_parent, prox_frame, prox_pose


def _proximal_and_distal(f: FingerLayout, prox_parent: str, prox_frame: str,
                         prox_pose: str) -> str:
    """The proximal and distal links of a finger, their joints and the tip frame."""
    m_p, m_d = MASS["proximal"], MASS["distal"]
    prox_len = PROXIMAL_LENGTH - 0.006 - 2 * FINGER_RADIUS
    dist_r = FINGER_RADIUS * 0.92
    dist_len = DISTAL_LENGTH - 0.004 - 2 * dist_r
    return f"""    <link name="{f.name}_proximal_link">
      <pose relative_to="{prox_frame}">{prox_pose}</pose>
{inertial_xml(m_p, (0, 0, PROXIMAL_LENGTH / 2), _inertia_rod(m_p, FINGER_RADIUS, PROXIMAL_LENGTH))}{_capsule(f"{f.name}_proximal", PROXIMAL_LENGTH / 2, FINGER_RADIUS, prox_len, "0.82 0.82 0.85 1")}    </link>
    <joint name="{f.name}_proximal" type="revolute">
      <parent>{prox_parent}</parent>
      <child>{f.name}_proximal_link</child>
      <axis>
        <xyz>0 -1 0</xyz>
        <limit><lower>{PROXIMAL_RANGE[0]}</lower><upper>{PROXIMAL_RANGE[1]:.9g}</upper>
          <effort>{EFFORT['proximal']}</effort><velocity>3</velocity></limit>
        <dynamics><damping>0.02</damping></dynamics>
      </axis>
    </joint>
    <frame name="{f.name}_distal_zero" attached_to="{f.name}_proximal_link">
      <pose relative_to="{f.name}_proximal_link">0 0 {PROXIMAL_LENGTH:.6g} 0 {-DISTAL_ZERO_OFFSET:.9g} 0</pose>
    </frame>
    <link name="{f.name}_distal_link">
      <pose relative_to="{f.name}_distal_zero">0 0 0 0 0 0</pose>
{inertial_xml(m_d, (0, 0, DISTAL_LENGTH / 2), _inertia_rod(m_d, dist_r, DISTAL_LENGTH))}{_capsule(f"{f.name}_distal", 0.004 + dist_r + dist_len / 2, dist_r, dist_len, "0.75 0.75 0.78 1")}    </link>
    <frame name="{f.name}_tip" attached_to="{f.name}_distal_link">
      <pose relative_to="{f.name}_distal_link">0 0 {DISTAL_LENGTH:.6g} 0 0 0</pose>
    </frame>
    <joint name="{f.name}_distal" type="revolute">
      <pose relative_to="{f.name}_distal_zero">0 0 0 0 0 0</pose>
      <parent>{f.name}_proximal_link</parent>
      <child>{f.name}_distal_link</child>
      <axis>
        <xyz>0 -1 0</xyz>
        <limit><lower>{DISTAL_RANGE[0]}</lower><upper>{DISTAL_RANGE[1]:.9g}</upper>
          <effort>{EFFORT['distal']}</effort><velocity>3</velocity></limit>
        <dynamics><damping>0.01</damping></dynamics>
      </axis>
    </joint>
"""




def barrett_sdf_text() -> str:
    """The SDFormat text of the hand model."""
    bx, by, bz = BASE_BOX
    px, py, pz = PALM_PAD
    palm_i = _inertia_box(MASS["palm"], bx, by, PALM_SURFACE_Z)
    fingers = "".join(_finger(f) for f in FINGERS)
    return f"""<?xml version="1.0"?>
<!-- Barrett BH8-280 hand for drake_holegrasp. Generated by
     drake_holegrasp/hand/barrett_sdf.py from public kinematic facts; edit that file. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="barrett_bh8_280">
    <link name="bh_palm">
{inertial_xml(MASS['palm'], (0, 0, PALM_SURFACE_Z / 2), palm_i)}      <collision name="palm_collision">
        <pose>0 0 {PALM_SURFACE_Z - pz / 2:.6g} 0 0 0</pose>
        <geometry><box><size>{px} {py} {pz}</size></box></geometry>
{proximity_xml(None)}      </collision>
      <collision name="base_collision">
        <pose>0 0 {bz / 2:.6g} 0 0 0</pose>
        <geometry><box><size>{bx} {by} {bz}</size></box></geometry>
{proximity_xml(None)}      </collision>
      <visual name="base_visual">
        <pose>0 0 {bz / 2:.6g} 0 0 0</pose>
        <geometry><cylinder><radius>{bx / 2:.6g}</radius><length>{bz:.6g}</length></cylinder></geometry>
        <material><diffuse>0.2 0.2 0.22 1</diffuse></material>
      </visual>
      <visual name="palm_visual">
        <pose>0 0 {PALM_SURFACE_Z - pz / 2:.6g} 0 0 0</pose>
        <geometry><box><size>{px} {py} {pz}</size></box></geometry>
        <material><diffuse>0.35 0.35 0.38 1</diffuse></material>
      </visual>
    </link>
    <frame name="palm_centre" attached_to="bh_palm">
      <pose relative_to="bh_palm">0 0 {PALM_SURFACE_Z} 0 0 0</pose>
    </frame>
{fingers}    <drake:collision_filter_group name="palm_and_proximal_links">
      <drake:member>bh_palm</drake:member>
      <drake:member>f1_knuckle_link</drake:member>
      <drake:member>f2_knuckle_link</drake:member>
      <drake:member>f1_proximal_link</drake:member>
      <drake:member>f2_proximal_link</drake:member>
      <drake:member>f3_proximal_link</drake:member>
      <drake:ignored_collision_filter_group>palm_and_proximal_links</drake:ignored_collision_filter_group>
    </drake:collision_filter_group>
  </model>
</sdf>
"""


def write_barrett_sdf(path: Path = MODEL_PATH) -> Path:
    """Write the BH8-280's SDFormat model (``models/barrett_bh8_280.sdf``) from the facts above."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(barrett_sdf_text())
    return path


if __name__ == "__main__":
    print(write_barrett_sdf())
