"""The Barrett BH8-280 hand: its public facts (``barrett_sdf``, no Drake), the SDF model,
the plant set-up and control curves (``plant``), and planning for it (``planning``).

The plant's names are loaded on first use, so reading the hand's facts imports no Drake.
"""

from importlib import import_module

from .barrett_sdf import FINGER_THICKNESS, HAND_FOOTPRINT, MODEL_PATH
from .layout import CONTROL_CURVES, HAND_JOINTS, STATE_NAMES, STATE_SIZE

_FROM_PLANT = ("BarrettHand", "HandState", "add_barrett_hand")

__all__ = ["CONTROL_CURVES", "FINGER_THICKNESS", "HAND_FOOTPRINT", "HAND_JOINTS", "MODEL_PATH",
           "STATE_NAMES", "STATE_SIZE", *_FROM_PLANT]


def __getattr__(name: str):
    if name in _FROM_PLANT:
        return getattr(import_module(".plant", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
