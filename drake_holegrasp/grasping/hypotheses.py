"""Procedure 1's a-priori decisions: which loops are graspable, which segments to try.

Hand-size rule (the paper's "Remove-Incompatible-Loops"): a finger can pass
through a hole only if the hole is wider than the finger. A loop shorter than
pi times the hole diameter a finger needs cannot go around one; the default
diameter is two Barrett finger thicknesses (2 x 18 mm), so loops shorter than
``pi * 0.036 = 0.113 m`` are rejected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FINGER_THICKNESS = 0.018  # m, the Barrett's finger links
DEFAULT_MIN_LOOP_LENGTH = float(np.pi * 2 * FINGER_THICKNESS)


@dataclass(frozen=True)
class LoopVerdict:
    loop: int
    length: float
    accepted: bool
    reason: str | None


def graspable_loops(lengths, min_length: float = DEFAULT_MIN_LOOP_LENGTH) -> list[LoopVerdict]:
    """Apply the hand-size rule to loop lengths (m)."""
    out = []
    for i, length in enumerate(lengths):
        ok = float(length) >= min_length
        reason = None if ok else f"loop too short for the hand: {length:.3f} m < {min_length:.3f} m"
        out.append(LoopVerdict(i, float(length), ok, reason))
    return out


def hypothesis_key(loop: int, segment: int) -> str:
    """The stable identifier of a hypothesis, used to resume runs."""
    return f"L{loop:02d}S{segment:03d}"
