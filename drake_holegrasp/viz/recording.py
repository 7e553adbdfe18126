"""Simulating a diagram while recording it to a self-contained Meshcat HTML file."""

from __future__ import annotations

import time
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.systems.analysis import Simulator

from .meshcat_draw import write_html


def simulate_and_record(
    simulator: Simulator,
    duration: float,
    *,
    visualizer: MeshcatVisualizer | None = None,
    meshcat: Meshcat | None = None,
    html_path: str | Path | None = None,
) -> float:
    """Advance ``simulator`` to ``duration``; record the visualizer's frames.

    Returns:
        Wall-clock seconds spent simulating. If ``html_path`` is given, the
        recording is published and saved there as offline HTML.
    """
    recording = visualizer is not None and html_path is not None
    if recording:
        visualizer.StartRecording(set_transforms_while_recording=False)
    t0 = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    if recording:
        visualizer.StopRecording()
        visualizer.PublishRecording()
        write_html(meshcat, html_path)
    return wall
