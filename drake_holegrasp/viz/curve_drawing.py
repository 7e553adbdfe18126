"""Drawing the control curves over time in Meshcat recordings.

Recordings animate transforms and properties, not line vertices, so each
time slice gets its own object whose visibility is keyed on for one slice.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, Rgba
from pydrake.systems.framework import LeafSystem

from ..hand.plant import Hand
from ..systems.hand_state_reader import HandStateReader
from .meshcat_draw import draw_tube

CURVE_COLOURS = (Rgba(0.9, 0.1, 0.1, 1.0), Rgba(0.1, 0.3, 0.95, 1.0))


class ControlCurveDrawer(LeafSystem):
    """Periodically draws alpha_1 and alpha_2; in a recording, one slice at a time.

    .. pydrake_system::

        name: ControlCurveDrawer
        input_ports:
        - plant_state
        - start_pose

    Input ports:
        plant_state: the plant's full state.
        start_pose: X_WS of this run (optional; see HandStateReader).

    Args:
        meshcat: where to draw.
        hand: hand handles.
        visualizer: the MeshcatVisualizer whose recording gets the visibility keys.
        period: seconds between slices.
    """

    def __init__(self, meshcat: Meshcat, hand: Hand,
                 visualizer: MeshcatVisualizer | None = None, period: float = 0.1):
        super().__init__()
        self._meshcat, self._hand, self._visualizer = meshcat, hand, visualizer
        self._period = period
        self._reader = HandStateReader(self, hand)
        self._slices: list[tuple[float, str]] = []
        self.DeclarePeriodicPublishEvent(period, 0.0, self._draw)

    def _draw(self, context) -> None:
        curves = self._hand.control_curves(self._reader.hand_context(context))
        path = f"/holegrasp/curves/{len(self._slices):05d}"
        for j, c in enumerate(curves):
            draw_tube(self._meshcat, f"{path}/alpha_{j + 1}", c, 0.002, rgba=CURVE_COLOURS[j],
                      closed=False)
        t = context.get_time()
        if self._slices:
            self._meshcat.SetProperty(self._slices[-1][1], "visible", False)
        self._slices.append((t, path))
        if self._visualizer is not None:
            recording = self._visualizer.get_mutable_recording()
            frame = recording.frame(t)
            end = recording.frame(t + self._period)
            recording.SetProperty(0, path, "visible", False)
            recording.SetProperty(frame, path, "visible", True)
            recording.SetProperty(end, path, "visible", False)

    def finish(self) -> None:
        """Show the final slice when the recording ends (it stays on screen)."""
        if self._slices and self._visualizer is not None:
            t, path = self._slices[-1]
            recording = self._visualizer.get_mutable_recording()
            recording.SetProperty(recording.frame(t + self._period), path, "visible", True)


def draw_target(meshcat: Meshcat, frame, scale: float = 0.04) -> None:
    """Draw the target loop and the segment frame (T red, V1 green, V2 blue)."""
    from .meshcat_draw import draw_polyline

    draw_tube(meshcat, "/holegrasp/loop", frame.loop, 0.003, rgba=Rgba(1.0, 0.6, 0.0, 1.0))
    m = frame.midpoint
    for name, axis, rgba in (("T", frame.tangent, Rgba(1, 0, 0, 1)),
                             ("V1", frame.v1, Rgba(0, 0.8, 0, 1)),
                             ("V2", frame.v2, Rgba(0, 0, 1, 1))):
        draw_polyline(meshcat, f"/holegrasp/target/{name}", np.stack([m, m + scale * axis]),
                      rgba)
