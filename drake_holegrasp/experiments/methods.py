"""Names of the variants and baselines that ``experiment baselines`` compares (no heavy
imports: the command line lists them as choices). What each one is:
:mod:`drake_holegrasp.experiments.baselines`."""

#: Procedure 1 methods, in the report's order; ``graspit`` runs its own planner.
PROCEDURE_METHODS = ("ours", "topological", "paper", "approach-and-close", "sampled-power")
METHODS = PROCEDURE_METHODS + ("graspit",)
