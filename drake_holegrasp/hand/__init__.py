"""The hands: what the package needs of one (``spec``: HandSpec, the hands by name), the
Barrett BH8-280's and the Shadow hand's facts and models (``barrett_sdf``, ``shadow_sdf``,
no Drake), the plant handles and control curves (``plant``), adding a hand to a plant
(``assembly``), and planning for it (``planning``).

The plant's names are loaded on first use, so reading the hands' facts imports no Drake.
"""

from importlib import import_module

from .barrett_sdf import FINGER_THICKNESS, HAND_FOOTPRINT, MODEL_PATH
from .layout import CONTROL_CURVES, HAND_JOINTS, STATE_NAMES, STATE_SIZE
from .spec import DEFAULT_HAND, HANDS, HandSpec, hand_spec

_FROM_PLANT = {"BarrettHand": "plant", "Hand": "plant", "HandState": "plant",
               "add_barrett_hand": "assembly", "add_hand": "assembly"}

__all__ = ["CONTROL_CURVES", "DEFAULT_HAND", "FINGER_THICKNESS", "HANDS", "HAND_FOOTPRINT",
           "HAND_JOINTS", "HandSpec", "MODEL_PATH", "STATE_NAMES", "STATE_SIZE", "hand_spec",
           *_FROM_PLANT]


def __getattr__(name: str):
    if name in _FROM_PLANT:
        return getattr(import_module(f".{_FROM_PLANT[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
