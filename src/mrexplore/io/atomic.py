"""Atomic writes: a reader sees the old state or the new one, never half a file or folder.

The bytes go to a temporary file (or folder) beside the target, which is then renamed over it with
:func:`os.replace` (a rename within one file system is atomic on POSIX and Windows). Temporary
siblings carry :data:`TEMP_MARK` so that leftovers of a killed writer can be recognised.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["TEMP_MARK", "atomic_dir", "atomic_write_bytes", "atomic_write_json",
           "atomic_write_text", "remove_stale_temps"]

# Temporary siblings carry this mark so that a later batch can recognise and remove the leftovers
# of a process that was killed between writing and renaming.
TEMP_MARK = ".tmp-"




def _temp_sibling(path: Path) -> Path:
    return path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}")


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same folder, fsync, os.replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temp = tempfile.mkstemp(prefix=f".{path.name}{TEMP_MARK}", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _json_safe(value: Any) -> Any:
    """NaN and infinities become ``null`` (JSON has none); numpy scalars become Python ones."""
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def atomic_write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON atomically (NaN / inf written as ``null``)."""
    atomic_write_text(path, json.dumps(_json_safe(data), indent=2, allow_nan=False) + "\n")


@contextlib.contextmanager
def atomic_dir(final: str | Path, *, replace: bool = False) -> Iterator[Path]:
    """Build a folder under a temporary sibling name and rename it to ``final`` on success.

    Args:
        final: the folder to create.
        replace: remove an existing ``final`` just before the rename (else an existing folder
            is an error).

    Yields:
        The temporary folder to fill. On an exception (KeyboardInterrupt included) it is removed
        and ``final`` is left as it was.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    temp = _temp_sibling(final)
    temp.mkdir()
    try:
        yield temp
        if replace and final.exists():
            shutil.rmtree(final)
        os.replace(temp, final)
    except BaseException:
        shutil.rmtree(temp, ignore_errors=True)
        raise


def remove_stale_temps(folder: str | Path) -> int:
    """Remove hidden entries (names starting with ``.``) of ``folder``: temporary siblings left by
    writers that were killed between writing and renaming (they carry :data:`TEMP_MARK`).

    Only call this on a folder that holds nothing else hidden and that no other process is
    writing into. Returns how many entries were removed.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return 0
    removed = 0
    for entry in folder.iterdir():
        if not entry.name.startswith("."):
            continue
        if entry.is_dir():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                entry.unlink()
        removed += 1
    return removed
