"""Objects with holes: procedural meshes, surface sampling, and file input."""

from .io import ResolvedInput, load_mesh, load_point_cloud, resolve_input
from .sampling import DEFAULT_POINTS, PAPER_NOISE, SamplingParams, sample_surface
from .shapes import BUILTIN_OBJECTS, EXPECTED_HOLES, make_object, tube_mesh
from .third_party import THIRD_PARTY_OBJECTS, load_third_party

__all__ = [
    "DEFAULT_POINTS",
    "PAPER_NOISE",
    "SamplingParams",
    "BUILTIN_OBJECTS",
    "EXPECTED_HOLES",
    "ResolvedInput",
    "THIRD_PARTY_OBJECTS",
    "load_mesh",
    "load_point_cloud",
    "load_third_party",
    "make_object",
    "resolve_input",
    "sample_surface",
    "tube_mesh",
]
