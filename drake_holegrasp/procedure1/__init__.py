"""Procedure 1, the product: its settings, the plan (loops, hand-size rule, start poses,
obstruction test), the worker that runs one hypothesis, the run of one object and batches
of many."""
