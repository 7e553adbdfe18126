"""Runs that survive a crash and scale out: the run store (SQLite), run folders and their
set-up, and the executors (in-process, processes, Dask distributed)."""
