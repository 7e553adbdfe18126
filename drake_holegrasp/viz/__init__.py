"""Meshcat drawing: clouds, complexes and loops, the control curves over time, and
self-contained HTML recordings (imports Drake)."""
