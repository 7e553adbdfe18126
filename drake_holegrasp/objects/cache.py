"""On-disk caches that any number of processes, on any number of machines, may share.

A cached file is written under a name of its own writer's (a unique temporary file beside the
target) and moved into place with one atomic ``os.replace``. Two writers of the same
content-addressed entry both succeed: whichever lands last replaces an identical file, and a
reader never sees a partial one. The cache folder is per user: ``$HOLEGRASP_CACHE`` if set, else
``$XDG_CACHE_HOME/drake_holegrasp`` (``~/.cache/drake_holegrasp``), never a fixed name in the
shared system temp folder that another user may own.
"""

from __future__ import annotations

import hashlib
import os
import stat
import tempfile
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from pathlib import Path

import numpy as np

from ..errors import OutputFileError


def cache_dir(kind: str) -> Path:
    """The folder of one kind of cached file (created on first use by the writers)."""
    root = os.environ.get("HOLEGRASP_CACHE")
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(xdg, "drake_holegrasp")
    return Path(root) / kind


def array_digest(*arrays: np.ndarray, length: int = 16) -> str:
    """A hex digest of arrays' contents (dtype, shape and bytes), for content-addressed names."""
    digest = hashlib.sha1()
    for a in arrays:
        a = np.ascontiguousarray(a)
        digest.update(f"{a.dtype.str}{a.shape}".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()[:length]


def _file_mode() -> int:
    """The mode a plain ``open(path, "w")`` would give a new file (0o666 less the umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()


def not_a_file(path: Path) -> str | None:
    """What ``path`` is if it exists and is not a regular file ("a folder", "a FIFO", "a
    device", "a socket"); None for a regular file or nothing there. An output is never
    written over one: replacing a device node or a FIFO by a file destroys it."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    for test, name in ((stat.S_ISREG, None), (stat.S_ISDIR, "a folder"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device")):
        if test(mode):
            return name
    return "not a regular file"


def write_atomically(path: Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` so that no reader, and no concurrent writer, sees a part.

    The file gets the permissions a plain write would give it (mkstemp's own are 0o600).

    Returns:
        ``path``.

    Raises:
        OutputFileError: ``path`` is a folder, a FIFO, a device or a socket (it is left as
            it is).
    """
    path = Path(path)
    what = not_a_file(path)
    if what is not None:
        raise OutputFileError(f"{path} is {what}, not a file: an output is written only to a "
                              "file path")
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            os.fchmod(fh.fileno(), _FILE_MODE)
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


class BoundedCache:
    """A least-recently-used map of at most ``size`` entries, filled on demand.

    In-memory caches keyed by object (distance fields, say) would otherwise grow with every
    object a long batch sees.
    """

    def __init__(self, size: int):
        if size < 1:
            raise ValueError(f"a cache holds at least one entry, got size={size}")
        self.size = size
        self._items: OrderedDict = OrderedDict()
        self._lock = threading.Lock()  # threads of one worker share it

    def get(self, key: Hashable, make: Callable[[], object]):
        """The value for ``key``, made by ``make()`` and kept if it is not held."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        value = make()  # outside the lock: two threads may both make it, and agree
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._items)
