"""The package's exceptions for bad input: each says what was wrong and what to do.

Every check that can fail on user data raises one of these, so callers never see a
traceback from deep inside scipy or Drake. All are ``ValueError``s; an unknown object
name is also a ``KeyError``.
"""


class HolegraspError(ValueError):
    """Base class of all input errors raised by drake_holegrasp."""


class PointCloudError(HolegraspError):
    """The point cloud is empty, non-finite, too small, or degenerate."""


class ComplexParameterError(HolegraspError):
    """A parameter of the filtered complex (e.g. max_edge) is invalid."""


class InputFileError(HolegraspError):
    """An input file is missing, unreadable, or of an unknown type."""


class OutputFileError(HolegraspError):
    """An output path that must not be written: a folder, FIFO, device or socket, the
    input itself, or the path of another output of the same command."""


class ObjectError(HolegraspError):
    """An object or its sampling was asked for with a bad parameter (scale, points, noise)."""


class UnknownObjectError(ObjectError, KeyError):
    """No object of that name (built-in or third-party)."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class RunFolderError(HolegraspError):
    """An output folder holds results of another set-up, which a resumed run would mix in."""


def first_line(exc: BaseException) -> str:
    """The first line of an exception's message (its type's name if it has none)."""
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def one_line(exc: BaseException) -> str:
    """An exception as one line: the package's own message, or ``Type: first line``."""
    return str(exc) if isinstance(exc, HolegraspError) else \
        f"{type(exc).__name__}: {first_line(exc)}"
