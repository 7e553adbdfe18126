"""Topology core: complexes, exact shortest homology bases, winding and linking.

Pure numpy/scipy; nothing here imports Drake.
"""

from .complex import PAPER_MAX_EDGE, SimplicialComplex, validate_points
from .errors import ComplexParameterError, HolegraspError, InputFileError, PointCloudError
from .homology import HomologyBasis, Loop, resample_loop, shortest_homology_basis
from .linking import gauss_linking, gauss_linking_matrix
from .loop_set import LoopSet, LoopSettings, compute_loop_set, port_points
from .loops import LoopResult, compute_loops
from .scale import DEFAULT_MAX_EDGE, MAX_EDGE_MODES, filtered_delaunay, resolve_max_edge
from .winding import winding_number, winding_number_gradient

__all__ = [
    "DEFAULT_MAX_EDGE",
    "MAX_EDGE_MODES",
    "PAPER_MAX_EDGE",
    "ComplexParameterError",
    "HolegraspError",
    "HomologyBasis",
    "InputFileError",
    "Loop",
    "LoopResult",
    "LoopSet",
    "LoopSettings",
    "PointCloudError",
    "SimplicialComplex",
    "compute_loop_set",
    "compute_loops",
    "filtered_delaunay",
    "gauss_linking",
    "gauss_linking_matrix",
    "port_points",
    "resample_loop",
    "resolve_max_edge",
    "shortest_homology_basis",
    "validate_points",
    "winding_number",
    "winding_number_gradient",
]
