"""Names of the variants and baselines that ``experiment baselines`` compares (no heavy
imports: the command line lists them as choices). What each one is:
:mod:`drake_holegrasp.experiments.baselines` and the scenarios file beside this module."""

from pathlib import Path

#: Procedure 1 methods, in the report's order; ``graspit`` runs its own planner.
PROCEDURE_METHODS = ("ours", "topological", "paper", "approach-and-close", "sampled-power")
METHODS = PROCEDURE_METHODS + ("graspit",)
#: The experiments' named scenarios: each Procedure 1 method, and each controller-ablation row
#: as ``ablation-ROW`` (config.load_config(SCENARIOS, ..., scenario_name=NAME)).
SCENARIOS = Path(__file__).with_name("scenarios.yaml")
