"""What an option's text must be (argparse types): numbers and counts in range, the table's
height, the complex's scale, and output files and folders checked before any work, without
opening what is not a regular file."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..objects.cache import not_a_file
from ..topology import MAX_EDGE_MODES

#: ``--table`` without a height: under the object's lowest point.
TABLE_UNDER = "under"


def positive_int(text: str) -> int:
    """An argparse type: a whole number above zero."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {v}")
    return v


def number(text: str) -> float:
    """An argparse type: any number (float syntax)."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def table_height(text: str) -> float | str:
    """``--table``'s value: a finite height (m), or ``under`` (the option alone)."""
    if text == TABLE_UNDER:
        return text
    v = number(text)
    if v != v or abs(v) == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite height (m), got {text}")
    return v


def object_pose_value(text: str) -> str | tuple:
    """``--object-pose``'s value: ``file``, ``stable``, ``stable:K`` or ``R,P,Y`` degrees."""
    from ..errors import ObjectError
    from ..objects.object_pose import parse_object_pose

    try:
        return parse_object_pose(text)
    except ObjectError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def positive_number(text: str) -> float:
    """An argparse type: a finite number above zero."""
    v = number(text)
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return v


def non_negative_number(text: str) -> float:
    """An argparse type: a finite number, zero or more."""
    v = number(text)
    if not 0 <= v < float("inf"):
        raise argparse.ArgumentTypeError(f"must be zero or more, got {text}")
    return v


def non_negative_int(text: str) -> int:
    """An argparse type: a whole number, zero or more."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be zero or more, got {v}")
    return v


def writable_file(text: str) -> Path:
    """An output file that can be written: checked (and its folder made) before any work,
    without opening what is not a regular file (a FIFO would block, a device be replaced)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give the file to write")
    path = Path(text)
    what = not_a_file(path)
    if what is not None:
        raise argparse.ArgumentTypeError(f"{text} is {what}, not a file; give a file path")
    existed = path.exists()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("a"):
            pass
        if not existed:
            path.unlink()
    except OSError as exc:
        raise argparse.ArgumentTypeError(
            f"cannot write {text} ({exc.strerror}); choose a writable path") from None
    return path


def writable_plot(text: str) -> Path:
    """A plot file that can be written, in a format matplotlib writes (by its extension)."""
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = Path(text).suffix.lower().lstrip(".")
    if suffix not in formats:
        raise argparse.ArgumentTypeError(
            f"{text}: {'.' + suffix if suffix else 'no extension'} is not an image format; "
            f"end the name in one of {', '.join('.' + f for f in sorted(formats))}")
    return writable_file(text)


#: Folders ``writable_dir`` made in this process, deepest first: a command refused before it
#: wrote anything leaves none of them behind (``remove_made_folders``).
MADE_FOLDERS: list[Path] = []


def remove_made_folders() -> None:
    """Remove the folders ``writable_dir`` made that are still empty (a refused run)."""
    while MADE_FOLDERS:
        folder = MADE_FOLDERS.pop(0)
        try:
            folder.rmdir()  # only if empty
        except OSError:
            pass


def writable_dir(text: str) -> Path:
    """An output folder that can be written: checked (and made) before any work."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give the folder to write into "
                                         "(. for this one)")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} exists and is not a folder; give a folder")
    missing = [p for p in (path, *path.parents) if not p.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
        MADE_FOLDERS.extend(missing)  # deepest first
        probe = path / ".holegrasp-write-test"
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise argparse.ArgumentTypeError(
            f"cannot write to the folder {text} ({exc.strerror}); choose a writable one") from None
    return path


def max_edge_value(text: str):
    """An argparse type: ``--max-edge``'s length (m) or a named scale (spacing, local, auto)."""
    if text in MAX_EDGE_MODES:
        return text
    return number(text)
