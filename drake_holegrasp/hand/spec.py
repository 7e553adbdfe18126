"""What the rest of the package needs of a hand, as plain data (no Drake): :class:`HandSpec`,
and the hands there are (:data:`HANDS`, :func:`hand_spec`).

Every hand here has the paper's state p = (x, y, z, yaw, pitch, roll, spread, f1, f2, f3)
(``layout.STATE_NAMES``): a 6-DoF base, one spread and three finger motors, two fingers
(F1, F2) opposing a third (F3, a finger or a thumb). Each motor turns its finger's proximal
joint and, through the transmission (``transmission``, the Barrett's TorqueSwitch), its
distal joint; joints the model couples by mimic constraints follow their leaders.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import SettingError
from ..grasping.start_pose import DEFAULT_STANDOFF
from . import barrett_sdf as bh
from . import shadow_sdf as sh
from .layout import (
    COLLISION_SAMPLES,
    CONTROL_CURVES,
    DISTAL_JOINTS,
    HAND_JOINTS,
    SAMPLE_SPACING,
    ControlCurveSpec,
    axis_samples,
    box_surface_samples,
)

#: The base's limits in p (translations m, rotations rad): the same for every hand.
BASE_LOWER = np.r_[-2, -2, -2, -np.pi, -1.4, -np.pi]
BASE_UPPER = np.r_[2, 2, 2, np.pi, 1.4, np.pi]


@dataclass(frozen=True)
class HandSpec:
    """One hand, as the plant, the controllers, the planning and the reports need it.

    Attributes:
        name: the name on the command line and in records (``--hand``).
        title: the hand's full name.
        model_path: its SDFormat model.
        palm_body: the root link the base joints move (where an arm's flange mounts it).
        hand_joints: the joints of p's spread and three motors (the motors' proximals).
        distal_joints: F1, F2, F3's distal joints, which the transmission drives.
        followers: (joint, leader, ratio) of the joints the model's mimic constraints couple;
            a follower's leader is a p joint or a distal one.
        distal_ratio: (3,) each finger's distal / proximal while the transmission is engaged.
        distal_alone_ratio: the distal's turn per unit of motor once the proximal is blocked.
        distal_upper: (3,) each distal joint's upper limit (rad; the lower is 0).
        spread_range, proximal_upper: the spread's range and each motor's upper limit (rad).
        control_curves: alpha_1, alpha_2 (F1 and F2 tip through the palm to F3's tip).
        collision_samples: (frame, points (k, 3), radius) the collision potential samples.
        finger_thickness: the hand-size rule's finger (m): a hole must be wider.
        finger_radius: the grasping links' radius (m; the escape analysis' gaps).
        footprint: the half-widths seen along the approach (m; the obstruction test).
        palm_height: the palm surface's height above the palm body's origin (m).
        standoff: the planning's start distance, palm centre to segment (m): the reach of
            the controller's first steps scales with the hand's curves.
        outline_box: (extents (3,), centre (3,)) of the body behind the palm, for the table test.
        finger_gains: (kp, kd) of the finger joints' PD drives.
        breakaway_torque: the transmission's proximal torque at which the distal goes on alone.
        preshape_spreads: the spreads the force-closure grip tries.
        preshape_fingers: the finger motors' angle as the controller starts (rad): open enough
            that a bar gets between the fingers and the palm.
        licence: where the model comes from and under what terms.
    """

    name: str
    title: str
    model_path: Path
    palm_body: str
    hand_joints: tuple[str, ...]
    distal_joints: tuple[str, ...]
    followers: tuple[tuple[str, str, float], ...]
    distal_ratio: tuple[float, float, float]
    distal_alone_ratio: float
    distal_upper: tuple[float, float, float]
    spread_range: tuple[float, float]
    proximal_upper: tuple[float, float, float]
    control_curves: tuple[ControlCurveSpec, ...]
    collision_samples: tuple
    finger_thickness: float
    finger_radius: float
    footprint: tuple[float, float]
    palm_height: float
    standoff: float
    outline_box: tuple[tuple[float, float, float], tuple[float, float, float]]
    finger_gains: tuple[float, float]
    breakaway_torque: float
    preshape_spreads: tuple[float, ...]
    preshape_fingers: float
    licence: str

    def __post_init__(self):
        why = _unusable(self)
        if why:
            raise SettingError(f"hand {self.name!r} cannot be used: {why}")

    @property
    def state_lower(self) -> np.ndarray:
        """(10,) the lower limits of p."""
        return np.r_[BASE_LOWER, self.spread_range[0], 0.0, 0.0, 0.0]

    @property
    def state_upper(self) -> np.ndarray:
        """(10,) the upper limits of p."""
        return np.r_[BASE_UPPER, self.spread_range[1], self.proximal_upper]

    @property
    def curve_points(self) -> int:
        """How many control points each curve has."""
        return len(self.control_curves[0].points)

    @property
    def finger_joints(self) -> tuple[str, ...]:
        """Every joint the motors move: the proximals, the distals and their followers."""
        return (*self.hand_joints[1:], *self.distal_joints)


def _unusable(spec: HandSpec) -> str | None:
    """Why a hand's description cannot drive the paper's method (None if it can)."""
    if len(spec.hand_joints) != 4 or len(spec.distal_joints) != 3:
        return ("it needs a spread and three finger motors (4 hand joints, 3 distal joints), "
                f"got {len(spec.hand_joints)} and {len(spec.distal_joints)}")
    if len(spec.control_curves) != 2:
        return f"it needs two control curves (F1-F3, F2-F3), got {len(spec.control_curves)}"
    ends = [(c.points[0][0], c.points[-1][0]) for c in spec.control_curves]
    if any(a == b for a, b in ends) or ends[0][1] != ends[1][1] or ends[0][0] == ends[1][0]:
        return ("no pair of opposable fingers: each control curve must run from its own "
                "fingertip to one opposing fingertip, the same for both "
                f"(got {' and '.join(f'{a} -> {b}' for a, b in ends)})")
    if len({len(c.points) for c in spec.control_curves}) != 1 or spec.curve_points < 3:
        return "its control curves need the same number of points, at least 3"
    joints = {*spec.hand_joints, *spec.distal_joints}
    lost = [lead for _, lead, _ in spec.followers if lead not in joints | {
        f for f, _, _ in spec.followers}]
    if lost:
        return f"a mimicking joint follows {lost[0]!r}, which no motor moves"
    return None


def check_model(spec: HandSpec, has_frame, has_joint) -> None:
    """Refuse, in one line, a hand whose model lacks a frame its control curves pass through
    or a joint it drives (``has_frame(name)``, ``has_joint(name)``: the parsed model's)."""
    for curve in spec.control_curves:
        for frame, _ in curve.points:
            if not has_frame(frame):
                raise SettingError(f"hand {spec.name!r}: its control curve {curve.name} passes "
                                   f"through frame {frame!r}, which {spec.model_path.name} "
                                   "has not: the curves cannot be built")
    for joint in (*spec.hand_joints, *spec.distal_joints, *[f for f, _, _ in spec.followers]):
        if not has_joint(joint):
            raise SettingError(f"hand {spec.name!r}: {spec.model_path.name} has no joint "
                               f"{joint!r}")


def _curve(finger: str, joints: tuple[str, ...], thumb: tuple[str, ...]) -> ControlCurveSpec:
    """alpha_j: finger's tip, its joint frames, the palm centre, F3's joint frames, F3's tip."""
    origin = (0.0, 0.0, 0.0)
    pts = [(f"{finger}_tip", origin), *[(f"{finger}_{j}_link", origin) for j in joints],
           ("palm_centre", origin), *[(f"f3_{j}_link", origin) for j in thumb],
           ("f3_tip", origin)]
    return ControlCurveSpec(f"alpha_{finger[1]}", tuple(pts))


def _shadow_samples() -> tuple:
    """Points on the Shadow hand's collision geometry for the potential: along each capsule's
    axis (cap centre to cap centre) and on the palm boxes' faces, SAMPLE_SPACING apart."""
    rows = []
    for finger, links in (("f1", sh.FINGER_LINKS), ("f2", sh.FINGER_LINKS),
                          ("f3", sh.THUMB_LINKS), ("ring", sh.FINGER_LINKS),
                          ("little", sh.FINGER_LINKS)):
        for link in links:
            rows.append((f"{finger}_{link.suffix}_link",
                         axis_samples(0.0, 2 * link.half, SAMPLE_SPACING), link.radius))
    pts = []
    for centre, half in sh.PALM_BOXES:
        c = sh.R_H_M @ (np.asarray(centre) - sh.PALM_CENTRE_M) + [0, 0, sh.PALM_SURFACE_Z]
        pts.append(box_surface_samples(np.abs(sh.R_H_M) @ (2 * np.asarray(half)), c,
                                       SAMPLE_SPACING))
    rows.append(("sh_palm", np.unique(np.vstack(pts), axis=0), 0.0))
    return tuple(rows)


BARRETT = HandSpec(
    name="bh8_280", title="Barrett BH8-280", model_path=bh.MODEL_PATH, palm_body="bh_palm",
    hand_joints=HAND_JOINTS, distal_joints=DISTAL_JOINTS,
    followers=(("f2_spread", "f1_spread", 1.0),),
    distal_ratio=(bh.DISTAL_RATIO,) * 3, distal_alone_ratio=4.0 / 3.0,
    distal_upper=(bh.DISTAL_RANGE[1],) * 3, spread_range=bh.SPREAD_RANGE,
    proximal_upper=(bh.PROXIMAL_RANGE[1],) * 3,
    control_curves=CONTROL_CURVES, collision_samples=COLLISION_SAMPLES,
    finger_thickness=bh.FINGER_THICKNESS, finger_radius=bh.FINGER_RADIUS,
    footprint=bh.HAND_FOOTPRINT, palm_height=bh.PALM_SURFACE_Z, standoff=DEFAULT_STANDOFF,
    outline_box=(bh.BASE_BOX, (0.0, 0.0, bh.BASE_BOX[2] / 2)),
    finger_gains=(8.0, 0.3), breakaway_torque=0.6,
    preshape_spreads=(0.0, np.pi / 4, np.pi / 2), preshape_fingers=float(np.deg2rad(45.0)),
    licence="ours, from Barrett's public kinematic facts (hand.barrett_sdf)")

SHADOW = HandSpec(
    name="shadow", title="Shadow Dexterous Hand (thumb, index, middle)",
    model_path=sh.MODEL_PATH, palm_body="sh_palm",
    hand_joints=("f1_spread", "f1_proximal", "f2_proximal", "f3_proximal"),
    distal_joints=("f1_distal", "f2_distal", "f3_distal"),
    followers=(("f2_spread", "f1_spread", -1.0), ("f1_dip", "f1_distal", 1.0),
               ("f2_dip", "f2_distal", 1.0)),
    distal_ratio=(1.0, 1.0, 0.4), distal_alone_ratio=1.0,
    distal_upper=(sh.DISTAL_RANGE[1], sh.DISTAL_RANGE[1], sh.THUMB_DISTAL_RANGE[1]),
    spread_range=sh.SPREAD_RANGE,
    proximal_upper=(sh.PROXIMAL_RANGE[1], sh.PROXIMAL_RANGE[1], sh.THUMB_PROXIMAL_RANGE[1]),
    control_curves=(_curve("f1", ("tip", "distal", "proximal"), ("proximal", "distal", "tip")),
                    _curve("f2", ("tip", "distal", "proximal"), ("proximal", "distal", "tip"))),
    collision_samples=_shadow_samples(),
    finger_thickness=sh.FINGER_THICKNESS, finger_radius=sh.FINGER_RADIUS,
    footprint=sh.HAND_FOOTPRINT, palm_height=sh.PALM_SURFACE_Z, standoff=0.15,
    outline_box=((0.086, 0.098, sh.PALM_SURFACE_Z), (0.0, 0.0, sh.PALM_SURFACE_Z / 2)),
    finger_gains=(2.0, 0.05), breakaway_torque=0.25,
    preshape_spreads=(0.0, 0.17, 0.349), preshape_fingers=0.35,
    licence="gymnasium-robotics' MuJoCo model (ShadowRobot, OpenAI, Vikash Kumar), "
            "Apache License 2.0: models/LICENSE.shadow_hand.md")

#: The hands there are, by name.
HANDS = {h.name: h for h in (BARRETT, SHADOW)}
DEFAULT_HAND = BARRETT.name


def hand_spec(name: str | HandSpec = DEFAULT_HAND) -> HandSpec:
    """The hand of that name (a HandSpec passes through); an unknown name lists the hands."""
    if isinstance(name, HandSpec):
        return name
    if name not in HANDS:
        raise SettingError(f"unknown hand {name!r}: the hands are "
                           + ", ".join(f"{h.name} ({h.title})" for h in HANDS.values()))
    return HANDS[name]
