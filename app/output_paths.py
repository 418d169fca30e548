"""Checking where a command will write, before it does any work.

A bad `--out` (empty, a file where a directory is wanted, an unwritable place,
an image format matplotlib cannot write) is an `InputError` raised at entry,
so a long run never ends in a traceback and nothing is written on bad input.
The checks only look (and probe with a temporary file that is removed at once);
the command creates its outputs when it starts working.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from app.errors import InputError


def _nearest_existing(path: Path) -> Path:
    for parent in (path, *path.parents):
        if parent.exists():
            return parent
    return Path(".")


def _probe_writable(folder: Path, option: str, target: Path) -> None:
    """Creating a file in `folder` must work (root ignores permission bits: try it)."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise InputError(f"{option} {target}: cannot write in {folder} "
                         f"({exc.strerror or exc})") from None


def _non_empty(text: str | os.PathLike, option: str) -> Path:
    if not str(text).strip():
        raise InputError(f"{option}: empty path; give a directory or file name")
    return Path(text)


def check_output_dir(text: str | os.PathLike, option: str = "--out") -> Path:
    """A directory the command may create (with its parents) and write into."""
    path = _non_empty(text, option)
    base = _nearest_existing(path)
    if not base.is_dir():
        what = "exists and is not a directory" if base == path else f"{base} is not a directory"
        raise InputError(f"{option} {path}: {what}")
    _probe_writable(base, option, path)
    return path


def check_output_file(text: str | os.PathLike, option: str = "--out",
                      suffixes: tuple[str, ...] = ()) -> Path:
    """A file the command may write; its folder must exist. `suffixes` (".png", ...): the
    formats the command can write, lowercase with the dot."""
    path = _non_empty(text, option)
    if suffixes and path.suffix.lower() not in suffixes:
        got = f"{path.suffix!r}" if path.suffix else "none"
        raise InputError(f"{option} {path}: unsupported file type {got}; expected one of "
                         f"{', '.join(suffixes)}")
    if path.is_dir():
        raise InputError(f"{option} {path}: is a directory; give a file name")
    folder = path.parent
    if not folder.is_dir():
        raise InputError(f"{option} {path}: folder {folder} does not exist")
    _probe_writable(folder, option, path)
    return path
