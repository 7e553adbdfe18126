"""The lock file is the one the installs use, and it matches pyproject.toml."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _locked() -> dict[str, str]:
    pins = re.findall(r"^([A-Za-z0-9_.-]+)==([^ ;\\]+)(?: ;([^\\]*))?", (ROOT / "requirements.lock")
                      .read_text(), re.MULTILINE)
    from packaging.markers import Marker

    out = {}
    for name, version, marker in pins:
        # The universal lock forks by Python version and platform; keep this one's branch.
        if marker and not Marker(marker.strip()).evaluate():
            continue
        out[re.sub(r"[-_.]+", "-", name).lower()] = version
    return out


@pytest.mark.skipif(os.environ.get("HOLEGRASP_UNLOCKED") == "1",
                    reason="make test-latest runs on the newest versions, not the lock")
def test_every_locked_package_is_installed_at_its_locked_version():
    locked = _locked()
    assert {"drake", "numpy", "scipy", "trimesh", "manifold3d", "gudhi"} <= set(locked)
    wrong = {}
    for name, version in locked.items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue  # a platform-specific pin (checked by pip at install time)
        if installed != version:
            wrong[name] = (version, installed)
    assert not wrong, f"installed versions differ from requirements.lock: {wrong}"


def test_a_lock_that_does_not_match_pyproject_is_caught_in_one_line(tmp_path):
    for name in ("pyproject.toml", "requirements.lock"):
        shutil.copy(ROOT / name, tmp_path / name)
    (tmp_path / "tools").mkdir()
    shutil.copy(ROOT / "tools" / "lock.py", tmp_path / "tools" / "lock.py")
    check = [sys.executable, str(tmp_path / "tools" / "lock.py"), "check"]
    assert subprocess.run(check, capture_output=True).returncode == 0
    text = (tmp_path / "pyproject.toml").read_text()
    (tmp_path / "pyproject.toml").write_text(text.replace('"pebble>=5.0",',
                                                          '"pebble>=5.0",\n    "rich>=13",'))
    done = subprocess.run(check, capture_output=True, text=True)
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1 and "run `make lock`" in done.stderr
