"""drake_holegrasp: caging grasps on objects with holes, as a Drake systems diagram.

After Pokorny, Stork and Kragic, "Grasping Objects with Holes: A Topological
Approach". The topology core (:mod:`drake_holegrasp.topology`) has no Drake
dependency; Drake is imported only by the hand, systems and sim packages.
"""

__version__ = "0.1.0"
