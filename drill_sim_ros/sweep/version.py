"""The code version stored with sweep results: `git describe` of the source tree when the
package runs from a git checkout, else the installed package's version."""

from __future__ import annotations

import functools
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[2]


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """'git 595bbf1-dirty' (a checkout) or 'drill_sim_ros 0.1.0' (an install)."""
    if (PACKAGE_ROOT / ".git").exists():
        try:
            out = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"],
                                 cwd=PACKAGE_ROOT, capture_output=True, text=True, timeout=10)
            if out.returncode == 0 and out.stdout.strip():
                return f"git {out.stdout.strip()}"
        except (OSError, subprocess.SubprocessError):
            pass
    try:
        return f"drill_sim_ros {metadata.version('drill_sim_ros')}"
    except metadata.PackageNotFoundError:
        return "drill_sim_ros (unknown version)"
