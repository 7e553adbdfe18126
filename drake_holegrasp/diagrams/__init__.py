"""The grasp diagrams (imports Drake): the plant scene, the topological grasp chain
(``add_topological_grasp``, ``build_grasp_diagram``), one run (``run_grasp``) and the
simulated depth camera."""
