"""What made a result: the package's version and commit, and the versions it ran on.

Every result JSON, ``run_setup.json`` and report carries :func:`provenance`, so a figure can be
traced to the code and the libraries behind it. Standard library only (no Drake import).
"""

from __future__ import annotations

import functools
import platform
import subprocess
from importlib import metadata
from pathlib import Path

#: The libraries whose versions decide the numbers.
TRACKED_DISTRIBUTIONS = ("drake", "numpy", "scipy", "trimesh", "manifold3d", "gudhi")

_ROOT = Path(__file__).resolve().parent.parent


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True,
                              timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


@functools.lru_cache(maxsize=1)
def provenance() -> dict:
    """The package version, git commit and library versions of this process (JSON-ready).

    ``git.dirty`` tells whether tracked files other than ``results/`` differ from the commit
    (results are written by the runs themselves); ``git`` is None outside a checkout.
    """
    commit = _git("rev-parse", "HEAD")
    git = None
    if commit:
        status = _git("status", "--porcelain", "--untracked-files=no", "--", ".",
                      ":(exclude)results")
        git = {"commit": commit, "dirty": bool(status)}
    return {"drake_holegrasp": _version("drake_holegrasp"), "git": git,
            "python": platform.python_version(),
            "versions": {d: _version(d) for d in TRACKED_DISTRIBUTIONS}}


def provenance_line(prov: dict | None = None) -> str:
    """One Markdown line naming the package, commit and library versions."""
    prov = prov or provenance()
    git = prov.get("git")
    at = (f" at commit `{git['commit'][:12]}`" + (" (uncommitted changes)" if git["dirty"]
                                                  else "")) if git else ""
    libs = ", ".join(f"{k} {v}" for k, v in prov["versions"].items() if v)
    return (f"Ran with drake_holegrasp {prov['drake_holegrasp']}{at}; "
            f"Python {prov['python']}, {libs}.")


def provenance_differences(old: dict | None, new: dict) -> list[str]:
    """The versions (and commit) that differ between two provenance records."""
    if not old:
        return ["no versions recorded"]
    out = []
    for name in ("drake_holegrasp", "python"):
        if old.get(name) != new.get(name):
            out.append(f"{name} {old.get(name)} -> {new.get(name)}")
    for name, version in new["versions"].items():
        if old.get("versions", {}).get(name) != version:
            out.append(f"{name} {old.get('versions', {}).get(name)} -> {version}")
    old_commit = (old.get("git") or {}).get("commit")
    new_commit = (new.get("git") or {}).get("commit")
    if old_commit != new_commit:
        out.append(f"commit {str(old_commit)[:12]} -> {str(new_commit)[:12]}")
    return out
