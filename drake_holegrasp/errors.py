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


class SettingError(HolegraspError):
    """A setting of the wrong type or out of its range (from a file, the command line or
    Python alike)."""


def check_setting(name: str, value, *, minimum: float | None = None, above: bool = False,
                  integer: bool = False, optional: bool = False, flag: bool = False):
    """Refuse a setting that is not what its field says, before any work uses it.

    Args:
        name: the setting's name, for the message.
        value: its value.
        minimum: the smallest value allowed (None: any); with ``above``, it must be larger.
        integer: a whole number (not a bool); else a finite real number (not a bool, not
            text, not complex).
        optional: None is allowed.
        flag: a bool (True or False, not a string such as "no").

    Raises:
        SettingError: one line naming the setting, what it must be and what it got.
    """
    if value is None and optional:
        return
    if flag:
        if not isinstance(value, bool):
            raise SettingError(f"{name} must be true or false, got {value!r}")
        return
    kind = "a whole number" if integer else "a finite number"
    bound = "" if minimum is None else f" {'>' if above else '>='} {minimum:g}"
    ok_type = (isinstance(value, int) if integer else isinstance(value, (int, float)))
    if isinstance(value, bool) or not ok_type or (not integer and value != value) or \
            (not integer and abs(value) == float("inf")):
        hint = (" (a number in quotes is text: write it without them)"
                if isinstance(value, str) and _looks_numeric(value) else "")
        raise SettingError(f"{name} must be {kind}{bound}{' or null' if optional else ''}, "
                           f"got {value!r}{hint}")
    if minimum is not None and (value <= minimum if above else value < minimum):
        raise SettingError(f"{name} must be {kind}{bound}, got {value!r}")


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
