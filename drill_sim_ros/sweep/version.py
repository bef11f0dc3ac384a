"""The code version stored with sweep results and compared between a client and its workers:
the commit (`git describe`, in a checkout) or the installed package's version, and a digest
of the package's Python sources, which tells apart two trees with uncommitted edits."""

from __future__ import annotations

import functools
import hashlib
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """'git 595bbf1 src 3fa2c1d0' (a checkout) or 'drill_sim_ros 0.1.0 src 3fa2c1d0'."""
    return f"{_release()} src {sources_digest()[:8]}"


def sources_digest() -> str:
    h = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        h.update(path.relative_to(PACKAGE).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _release() -> str:
    if (PACKAGE.parent / ".git").exists():
        try:
            out = subprocess.run(["git", "describe", "--always", "--tags"], cwd=PACKAGE.parent,
                                 capture_output=True, text=True, timeout=10)
            if out.returncode == 0 and out.stdout.strip():
                return f"git {out.stdout.strip()}"
        except (OSError, subprocess.SubprocessError):
            pass
    try:
        return f"drill_sim_ros {metadata.version('drill_sim_ros')}"
    except metadata.PackageNotFoundError:
        return "drill_sim_ros (unknown version)"
