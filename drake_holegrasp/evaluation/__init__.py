"""Judging a finished grasp: the physics protocols (cage, escape load, DexGraspBench) and
their rules (``protocols``, Drake-free), the one engine that runs them all (``tester``),
their typed results (``results``), Procedure 1's typed records (``records``) and how it
ranks grasps (``ranking``)."""
