"""Keep requirements.lock in step with pyproject.toml.

``python tools/lock.py check`` exits 1 with one line when the dependencies declared in
pyproject.toml (requires-python, dependencies, optional-dependencies) are not the ones the lock
was compiled from; ``python tools/lock.py stamp`` records them in the lock after ``make lock``.
Standard library only: it runs before any venv exists.
"""

from __future__ import annotations

import hashlib
import json
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LOCK = ROOT / "requirements.lock"
MARK = "# pyproject-dependencies-sha256: "


def declared_digest() -> str:
    """sha256 of the dependency tables of pyproject.toml, order- and format-independent."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {
        "requires-python": project.get("requires-python", ""),
        "dependencies": sorted(project.get("dependencies", [])),
        "optional-dependencies": {k: sorted(v) for k, v in
                                  sorted(project.get("optional-dependencies", {}).items())},
    }
    return hashlib.sha256(json.dumps(declared, sort_keys=True).encode()).hexdigest()


def locked_digest() -> str | None:
    if not LOCK.is_file():
        return None
    for line in LOCK.read_text().splitlines():
        if line.startswith(MARK):
            return line[len(MARK):].strip()
    return None


def main(argv: list[str]) -> int:
    command = argv[1] if len(argv) > 1 else "check"
    if command == "stamp":
        lines = [ln for ln in LOCK.read_text().splitlines() if not ln.startswith(MARK)]
        LOCK.write_text("\n".join([MARK + declared_digest(), *lines]) + "\n")
        return 0
    if command == "check":
        if locked_digest() != declared_digest():
            print(f"{LOCK.name} does not match the dependencies in pyproject.toml: "
                  "run `make lock` and commit both", file=sys.stderr)
            return 1
        return 0
    print(f"usage: {argv[0]} check|stamp", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
