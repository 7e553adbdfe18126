"""Procedure 1, the product: its settings, the plan (loops, hand-size rule, start poses,
obstruction test), the worker that runs one hypothesis, the run of one object and batches
of many."""

from .config import Procedure1Config
from .plan import Procedure1Plan, plan_procedure1
from .run import Procedure1Result, record_best, run_planned, run_procedure1

__all__ = ["Procedure1Config", "Procedure1Plan", "Procedure1Result", "plan_procedure1",
           "record_best", "run_planned", "run_procedure1"]
