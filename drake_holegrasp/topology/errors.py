"""Exceptions raised for bad input to the topology pipeline.

Every check that can fail on user data raises one of these with a message that
says what was wrong and what to do, so callers never see a traceback from deep
inside scipy.
"""


class HolegraspError(ValueError):
    """Base class of all input errors raised by drake_holegrasp."""


class PointCloudError(HolegraspError):
    """The point cloud is empty, non-finite, too small, or degenerate."""


class ComplexParameterError(HolegraspError):
    """A parameter of the filtered complex (e.g. max_edge) is invalid."""


class InputFileError(HolegraspError):
    """An input file is missing, unreadable, or of an unknown type."""
