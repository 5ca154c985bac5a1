"""What a run used and what it wrote: versions, commit, the sha256 of every input and output file.

``<out>/manifest.json`` says that the run command wrote the folder (``written_by``) and lists
every file it wrote with its sha256 (``outputs``). That list is the only licence to remove a
file: :func:`foreign` names whatever in a folder the list does not cover (a file the user added
or changed, a dataset), and :func:`remove_written` unlinks only listed files whose content is
unchanged, then the directories left empty — nothing else is ever removed.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import tempfile
from importlib import metadata
from pathlib import Path

from kinesthetic.io.results import write_json
from kinesthetic.paths import ROOT

__all__ = [
    "PACKAGES",
    "MANIFEST",
    "WRITER",
    "versions",
    "git_state",
    "input_files",
    "output_files",
    "foreign",
    "remove_written",
    "seal",
    "install",
]

MANIFEST = "manifest.json"  #: the manifest's name in an output folder
WRITER = "python -m kinesthetic run"  #: ``written_by`` of the run command's manifests
BATCH_WRITER = "python -m kinesthetic batch"  #: ``written_by`` of a batch item's manifest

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


def _entries(folder: Path) -> list[Path]:
    """Every file, link and empty directory under ``folder`` (links are never followed)."""
    found = []
    for root, dirs, files in os.walk(folder):
        found += [Path(root, d) for d in dirs if Path(root, d).is_symlink()]
        found += [Path(root, f) for f in files]
        if not dirs and not files and Path(root) != folder:
            found.append(Path(root))
    return sorted(found)


def output_files(folder: Path) -> dict[str, dict]:
    """``{relative path: {"sha256", "bytes"}}`` of every file under ``folder`` except its manifest."""
    return {
        p.relative_to(folder).as_posix(): {"sha256": _sha256(p), "bytes": p.stat().st_size}
        for p in _entries(folder)
        if p != folder / MANIFEST and p.is_file() and not p.is_symlink()
    }


def output_folders(folder: Path) -> list[str]:
    """The relative paths of every directory under ``folder`` (the ones the run made)."""
    return sorted(
        Path(root, d).relative_to(folder).as_posix()
        for root, dirs, _ in os.walk(folder)
        for d in dirs
        if not Path(root, d).is_symlink()
    )


def _listed(folder: Path) -> tuple[dict[str, dict], list[str]] | None:
    """``(outputs, folders)`` of the command's manifest in ``folder``; None when it has none."""
    path = folder / MANIFEST
    if path.is_symlink() or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(data, dict) or data.get("written_by") not in (WRITER, BATCH_WRITER):
        return None
    outputs, folders = data.get("outputs"), data.get("folders", [])
    if not isinstance(outputs, dict) or not isinstance(folders, list):
        return None
    return outputs, [str(f) for f in folders]


def _unchanged(path: Path, entry: object) -> bool:
    return (
        isinstance(entry, dict)
        and path.is_file()
        and not path.is_symlink()
        and path.stat().st_size == entry.get("bytes")
        and _sha256(path) == entry.get("sha256")
    )


def foreign(folder: Path) -> list[str]:
    """What in ``folder`` the run command did not write; ``[]`` when the folder is its own output.

    Returns:
        One line per entry that its ``manifest.json`` does not list with the same sha256 (a file
        added or changed, a link, a directory the run did not make); without a manifest of the
        command, a line saying so and then every entry (nothing in it may be replaced).
    """
    listed = _listed(folder)
    entries = [p for p in _entries(folder) if p != folder / MANIFEST]
    if listed is None:
        what = (
            "it has no manifest.json"
            if not (folder / MANIFEST).exists()
            else "its manifest.json is not one the run command wrote with the list of its files"
        )
        return [f"{what}; it holds:"] + [p.relative_to(folder).as_posix() for p in entries]
    outputs, folders = listed
    found = []
    for p in entries:
        rel = p.relative_to(folder).as_posix()
        if p.is_dir() and not p.is_symlink():
            if rel not in folders:
                found.append(f"{rel}/ (a folder the run did not make)")
        elif rel not in outputs:
            found.append(f"{rel} (not written by the run)")
        elif not _unchanged(p, outputs[rel]):
            found.append(f"{rel} (changed since the run wrote it)")
    return found


def remove_written(folder: Path) -> list[str]:
    """Remove from ``folder`` the files its manifest lists, unchanged, then the folders it made.

    Only those are removed: a file not listed, changed or a link stays, and a directory that is
    not empty then stays too (``os.rmdir`` removes only empty ones).

    Returns:
        The entries left in place; ``[]`` when ``folder`` is gone.
    """
    outputs, folders = _listed(folder) or ({}, [])
    base = folder.resolve()
    for rel, entry in outputs.items():
        path = folder / rel
        if base in path.resolve().parents and _unchanged(path, entry):
            path.unlink()
    for rel in sorted(folders, key=lambda d: -d.count("/")):
        path = folder / rel
        if base in path.resolve().parents and not path.is_symlink():
            try:
                os.rmdir(path)  # only an empty directory can be removed
            except OSError:
                pass
    left = [p.relative_to(folder).as_posix() for p in _entries(folder) if p != folder / MANIFEST]
    if not left:
        (folder / MANIFEST).unlink(missing_ok=True)
        os.rmdir(folder)
    return left


def seal(folder: Path, data: dict, writer: str = WRITER) -> None:
    """Write ``folder/manifest.json`` last: ``data`` plus the writer and every file and folder in it."""
    data = {
        **data,
        "written_by": writer,
        "outputs": output_files(folder),
        "folders": output_folders(folder),
    }
    write_json(folder / MANIFEST, data)


def install(src: Path, dst: Path) -> tuple[Path, list[str]]:
    """Move the complete folder ``src`` to ``dst``; an earlier ``dst`` is moved aside, then emptied.

    The earlier ``dst`` stays complete until ``src`` is ready to take its place; it is then
    renamed to ``<dst>.previous-XXXX`` and emptied by :func:`remove_written`.

    Returns:
        ``(folder, entries)``: where the earlier ``dst`` went and what of it stayed there (entries
        its manifest does not list, e.g. written into it meanwhile); ``entries`` is empty when the
        folder is gone.
    """
    if not dst.exists():
        src.rename(dst)
        return dst, []
    aside = Path(tempfile.mkdtemp(prefix=f"{dst.name}.previous-", dir=dst.parent))
    try:
        dst.rename(aside)  # onto the new empty folder
    except OSError:
        aside.rmdir()
        raise
    src.rename(dst)
    return aside, remove_written(aside)
