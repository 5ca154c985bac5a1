"""What a run used: package versions, the repository's commit, and the sha256 of every input file.

Used in: kinesthetic.runner.execute (``<out>/manifest.json``).
"""

from __future__ import annotations

import hashlib
import platform
import subprocess
from importlib import metadata
from pathlib import Path

from kinesthetic.paths import ROOT

__all__ = ["PACKAGES", "versions", "git_state", "input_files"]

PACKAGES = (
    "kinesthetic",
    "numpy",
    "scipy",
    "pandas",
    "matplotlib",
    "control",
    "mujoco",
    "mujoco-core",
    "papermill",
    "nbclient",
    "ipykernel",
    "pyyaml",
    "tqdm",
)  #: distributions recorded when installed


def versions() -> dict[str, str]:
    """Python and the installed versions of :data:`PACKAGES` (absent ones are left out)."""
    found = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return found


def git_state(root: Path = ROOT) -> dict | None:
    """``{"commit": HEAD, "dirty": bool}`` of the repository at ``root``, or None outside a git checkout."""

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, check=True
        ).stdout

    try:
        commit = git("rev-parse", "HEAD").strip()
        dirty = bool(git("status", "--porcelain", "--untracked-files=no").strip())
    except (OSError, subprocess.CalledProcessError):
        return None
    return {"commit": commit, "dirty": dirty}


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def input_files(folder: Path) -> dict[str, dict]:
    """``{relative path: {"sha256", "bytes"}}`` of every file under ``folder``."""
    return {
        p.relative_to(folder).as_posix(): {"sha256": _sha256(p), "bytes": p.stat().st_size}
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }
