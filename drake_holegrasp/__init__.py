"""drake_holegrasp: caging grasps on objects with holes, as a Drake systems diagram.

After Pokorny, Stork and Kragic, "Grasping Objects with Holes: A Topological
Approach". The maths (:mod:`drake_holegrasp.topology`, :mod:`drake_holegrasp.grasping`,
and the objects' shapes, sampling and files) has no Drake dependency; Drake is
imported by ``hand``, ``systems``, ``viz``, ``diagrams``, ``evaluation``, ``experiments``,
the CLI's grasp commands and ``objects.in_plant`` (objects as plant bodies).
"""

__version__ = "0.1.0"
