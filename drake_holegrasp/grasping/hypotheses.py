"""Procedure 1's a-priori decisions: which loops are graspable, which segments to try.

Hand-size rule (the paper's "Remove-Incompatible-Loops"): a finger can pass
through a hole only if the hole is wider than the finger. A loop shorter than
pi times the hole diameter a finger needs cannot go around one; the default
diameter is two finger thicknesses (``GraspConfig.min_loop_length``, from the hand's facts in
``hand.barrett_sdf``).

Where the loops carry the empty-disc test's aperture (topology.holes), a hole whose aperture
(inradius) is below the finger's radius is rejected too: a finger cannot pass, whatever the
loop's length. And where the cloud is so sparse that its mean point spacing exceeds the
finger's thickness, no hole can be told from a tear at a finger's scale: the loops are kept,
marked ``graspable: "unknown"``, with the number of points that would be needed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..topology.scale import smallest_hole


def min_loop_length(finger_thickness: float) -> float:
    """The shortest loop a hand with fingers this thick can go round (m): pi times two
    finger thicknesses."""
    return float(np.pi * 2 * finger_thickness)


@dataclass(frozen=True)
class LoopVerdict:
    """Whether a loop is tried. ``graspable`` is True, False or "unknown" (a cloud too
    sparse to tell); ``aperture`` the hole's estimated inradius (m), if known."""

    loop: int
    length: float
    accepted: bool
    reason: str | None
    graspable: bool | str = True
    aperture: float | None = None


def graspable_loops(lengths, min_length: float, *, apertures=None,
                    spacing: float | None = None, num_points: int | None = None,
                    finger_thickness: float) -> list[LoopVerdict]:
    """Apply the hand-size rule to loops.

    Args:
        lengths: each loop's length (m).
        min_length: the shortest loop a hand can go round (m).
        apertures: each loop's hole aperture (inradius, m), or None.
        spacing: the cloud's mean point spacing (m), or None; num_points: its size.
        finger_thickness: the finger's thickness (m); a hole must be wider.
    """
    sparse = spacing is not None and spacing > finger_thickness
    needed = (int(np.ceil(num_points * (spacing / finger_thickness) ** 2))
              if sparse and num_points else None)
    out = []
    for i, length in enumerate(lengths):
        aperture = None if apertures is None else float(apertures[i])
        if float(length) < min_length:
            reason = f"loop too short for the hand: {length:.3f} m < {min_length:.3f} m"
            out.append(LoopVerdict(i, float(length), False, reason, False, aperture))
        elif sparse:
            reason = (f"graspable unknown: the cloud's mean spacing {spacing:.3f} m exceeds the "
                      f"finger's {finger_thickness:.3f} m, so a hole cannot be told from a tear"
                      + (f"; about {needed} points would be needed" if needed else ""))
            out.append(LoopVerdict(i, float(length), True, reason, "unknown", aperture))
        elif aperture is not None and 2 * aperture < finger_thickness:
            reason = (f"hole too small for a finger: aperture {2 * aperture:.3f} m across < "
                      f"the finger's {finger_thickness:.3f} m")
            out.append(LoopVerdict(i, float(length), False, reason, False, aperture))
        else:
            out.append(LoopVerdict(i, float(length), True, None, True, aperture))
    return out


@dataclass(frozen=True)
class HoleResolution:
    """What the complex's scale lets a cloud show, against the finger.

    A triangle with edges up to ``max_edge`` spans any hole of inradius below
    max_edge / sqrt(3); where that is wider than the finger, a hole the finger would pass
    may have been filled, and ``points_needed`` says how dense a cloud would show every one.

    Attributes:
        max_edge: the complex's edge threshold (m).
        spacing: the cloud's median point spacing (m).
        smallest_hole: the narrowest hole the complex shows (m across).
        finger_holes_visible: every hole a finger passes is wider than ``smallest_hole``.
        points_needed: None if visible, else about how many points would show them all
            (at the same spacing factor).
    """

    max_edge: float
    spacing: float
    smallest_hole: float
    finger_holes_visible: bool
    points_needed: int | None

    @property
    def note(self) -> str | None:
        if self.finger_holes_visible:
            return None
        return (f"holes narrower than {self.smallest_hole:.3f} m across are filled at this "
                f"sampling (max edge {self.max_edge:.3f} m), so a hole a finger passes may be "
                f"missed; about {self.points_needed} points would show every one")

    def to_json(self) -> dict:
        return {"max_edge": self.max_edge, "spacing": self.spacing,
                "smallest_hole": self.smallest_hole,
                "finger_holes_visible": self.finger_holes_visible,
                "points_needed": self.points_needed, "note": self.note}


def hole_resolution(max_edge: float, spacing: float, num_points: int, *,
                    finger_thickness: float) -> HoleResolution:
    """Whether a complex at ``max_edge`` on a cloud of ``num_points`` at median ``spacing``
    can show every hole a finger of ``finger_thickness`` passes (see HoleResolution)."""
    smallest = smallest_hole(max_edge)
    visible = bool(smallest <= finger_thickness)
    # the spacing scales as 1 / sqrt(points): the max edge that shows a finger's hole
    needed = None if visible else int(np.ceil(num_points * (smallest / finger_thickness) ** 2))
    return HoleResolution(float(max_edge), float(spacing), smallest, visible, needed)


def hypothesis_key(loop: int, segment: int, turned: float | None = None,
                   rolled: bool = False, *, spread: float | None = None) -> str:
    """The stable identifier of a hypothesis, used to resume runs: "LxxSyyy", or for a grasp
    search variant of a segment already tried "LxxSyyyAzzz" (``turned``: its approach angle
    in rad, zzz its degrees in [0, 360)), with "R" after it when the hand is rolled half a
    turn about that approach and "Pppp" when it starts spread otherwise than the run's
    pre-shape (``spread``: the spread in rad, ppp its whole degrees)."""
    key = f"L{loop:02d}S{segment:03d}"
    if turned is None and not rolled and spread is None:
        return key
    key += f"A{round(float(np.rad2deg(turned or 0.0))) % 360:03d}" + ("R" if rolled else "")
    return key if spread is None else key + f"P{spread_degrees(spread):03d}"


def spread_degrees(spread: float) -> int:
    """A pre-shape spread (rad) in the whole degrees a key names it by."""
    return round(float(np.rad2deg(spread)))
