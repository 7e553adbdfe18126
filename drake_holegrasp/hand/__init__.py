"""The Barrett BH8-280 hand: SDF model, plant set-up, control curves."""

from .barrett_sdf import MODEL_PATH
from .plant import (
    CONTROL_CURVES,
    HAND_JOINTS,
    STATE_NAMES,
    STATE_SIZE,
    BarrettHand,
    HandState,
    add_barrett_hand,
)

__all__ = [
    "CONTROL_CURVES",
    "HAND_JOINTS",
    "MODEL_PATH",
    "STATE_NAMES",
    "STATE_SIZE",
    "BarrettHand",
    "HandState",
    "add_barrett_hand",
]
