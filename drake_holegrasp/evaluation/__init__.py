"""Judging a finished grasp: the physics protocols (cage, escape load, DexGraspBench) and
their rules (``protocols``, Drake-free), the one engine that runs them all (``tester``),
their typed results, how linked grasps escape, and how Procedure 1 ranks grasps."""
