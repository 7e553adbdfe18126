"""The ``holegrasp`` console script. The command line's imports take most of a second, and
libraries' optional imports swallow exceptions raised in them; so a Ctrl-C or SIGTERM during
the imports ends the process at once, in one line (exit 130 or 143). Once the command runs,
``drake_holegrasp.cli.main`` stops its workers and keeps what finished."""

from __future__ import annotations

import os
import signal
import sys

_WHAT = {signal.SIGINT: b"interrupted", signal.SIGTERM: b"terminated"}


def _exit_now(signum, frame):
    os.write(2, b"holegrasp: " + _WHAT.get(signum, b"stopped") + b"\n")
    os._exit(128 + signum)


def run() -> None:
    """Import the command line and run it on the process's arguments; exit with its code."""
    before = {}
    for signum in _WHAT:
        if signal.getsignal(signum) is not signal.SIG_IGN:  # (a background job's stays so)
            before[signum] = signal.signal(signum, _exit_now)
    from .cli import main

    for signum, handler in before.items():
        signal.signal(signum, signal.SIG_DFL if handler is None else handler)
    sys.exit(main())
