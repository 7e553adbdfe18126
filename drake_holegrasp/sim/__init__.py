"""Diagram wiring, Meshcat drawing and HTML recordings (imports Drake)."""
