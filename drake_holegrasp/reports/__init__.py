"""Reports of runs: summaries, tables and plots, statistics (Wilson intervals, AUROC) and
the index pages that hold a run folder."""
