"""Procedure 1's a-priori decisions: which loops are graspable, which segments to try.

Hand-size rule (the paper's "Remove-Incompatible-Loops"): a finger can pass
through a hole only if the hole is wider than the finger. A loop shorter than
pi times the hole diameter a finger needs cannot go around one; the default
diameter is two Barrett finger thicknesses (2 x 18 mm), so loops shorter than
``pi * 0.036 = 0.113 m`` are rejected.

Where the loops carry the empty-disc test's aperture (topology.holes), a hole whose aperture
(inradius) is below the finger's radius is rejected too: a finger cannot pass, whatever the
loop's length. And where the cloud is so sparse that its mean point spacing exceeds the
finger's thickness, no hole can be told from a tear at a finger's scale: the loops are kept,
marked ``graspable: "unknown"``, with the number of points that would be needed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FINGER_THICKNESS = 0.018  # m, the Barrett's finger links
DEFAULT_MIN_LOOP_LENGTH = float(np.pi * 2 * FINGER_THICKNESS)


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


def graspable_loops(lengths, min_length: float = DEFAULT_MIN_LOOP_LENGTH, apertures=None,
                    spacing: float | None = None, num_points: int | None = None,
                    finger_thickness: float = FINGER_THICKNESS) -> list[LoopVerdict]:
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


def hypothesis_key(loop: int, segment: int) -> str:
    """The stable identifier of a hypothesis, used to resume runs."""
    return f"L{loop:02d}S{segment:03d}"
