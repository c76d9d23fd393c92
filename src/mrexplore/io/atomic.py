"""Atomic writes: a reader sees the old state or the new one, never half a file or folder.

The bytes go to a temporary file (or folder) beside the target, which is then renamed over it with
:func:`os.replace` (a rename within one file system is atomic on POSIX and Windows). Temporary
siblings are named ``.<target>.tmp-<pid>-<tag>`` (:data:`TEMP_MARK`), so that the leftovers of a
writer that was killed can be recognised, and their writer's process checked, by
:func:`remove_stale_temps`.

Replacing a folder (:func:`atomic_dir` with ``replace=True``) keeps, at every instant, either the
old or the new folder complete on disk: on Linux the two are swapped in one system call
(``renameat2(RENAME_EXCHANGE)``) and the old one, now under the temporary name, is deleted; where
that call is missing the old folder is first renamed aside (``.<target>.tmp-<pid>-<tag>.old``),
the new one renamed into place, then the old one deleted. If the writer dies between the two
renames, :func:`remove_stale_temps` renames the old folder back.

Folders written here can carry a marker file (:data:`MARK_FILE`, written first, so a temporary
folder has it too) that says mrexplore wrote them; nothing without it is ever deleted.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import functools
import json
import math
import os
import re
import shutil
import socket
import stat
import sys
import tempfile
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from mrexplore import __version__
from mrexplore.errors import InputError

__all__ = ["MARK_FILE", "TEMP_MARK", "atomic_dir", "atomic_write_bytes", "atomic_write_json",
           "atomic_write_text", "check_output_path", "has_mark", "remove_stale_temps"]

# Temporary siblings carry this mark so that a later writer can recognise and remove the leftovers
# of a process that was killed between writing and renaming.
TEMP_MARK = ".tmp-"
# ".<target>.tmp-<pid>-<tag>" and, for an old folder renamed aside, the same with ".old"; the tag is
# 8 characters of uuid4 hex (folders) or of mkstemp's alphabet (files)
_TEMP_NAME = re.compile(r"^\.(?P<target>.+)\.tmp-(?P<pid>\d+)-(?P<tag>[0-9a-z_]{8})(?P<old>\.old)?$")
# the marker of a folder mrexplore wrote: "mrexplore <version>", "host <name>", "pid <pid>" lines
MARK_FILE = ".mrexplore-run"

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _temp_sibling(path: Path, suffix: str = "") -> Path:
    return path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}{suffix}")


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same folder, fsync, os.replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temp = tempfile.mkstemp(prefix=f".{path.name}{TEMP_MARK}{os.getpid()}-", dir=path.parent)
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


# --------------------------------------------------------------------------------------------------
# Folders


def _mark_text() -> str:
    return f"mrexplore {__version__}\nhost {socket.gethostname()}\npid {os.getpid()}\n"


def has_mark(folder: str | Path) -> bool:
    """Whether ``folder`` carries :data:`MARK_FILE`, i.e. mrexplore wrote it."""
    path = Path(folder) / MARK_FILE
    return path.is_file() and not path.is_symlink()


@functools.cache
def _renameat2() -> Any:
    if not sys.platform.startswith("linux"):
        return None
    try:
        return getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    except OSError:
        return None


def _exchange(a: Path, b: Path) -> bool:
    """Swap the names ``a`` and ``b`` in one step; False where the OS or file system cannot."""
    call = _renameat2()
    if call is None:
        return False
    if call(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):  # old kernel, or e.g. NFS
        return False
    raise OSError(code, os.strerror(code), str(a), None, str(b))


def _remove(path: Path) -> None:
    if path.is_symlink():  # a replaced symlink: the link goes, not what it pointed to
        path.unlink()
    else:
        shutil.rmtree(path)


def _install(temp: Path, final: Path, replace: bool) -> None:
    """Rename the finished ``temp`` to ``final``, replacing an existing ``final`` if asked."""
    if not (replace and (final.exists() or final.is_symlink())):
        os.rename(temp, final)
        return
    if _exchange(temp, final):
        _remove(temp)  # the old folder, now under the temporary name
        return
    aside = _temp_sibling(final, ".old")
    os.rename(final, aside)
    try:
        os.rename(temp, final)
    except BaseException:
        os.rename(aside, final)
        raise
    _remove(aside)


@contextlib.contextmanager
def atomic_dir(final: str | Path, *, replace: bool = False, mark: bool = False) -> Iterator[Path]:
    """Build a folder under a temporary sibling name and rename it to ``final`` on success.

    Args:
        final: the folder to create.
        replace: replace an existing ``final`` atomically (else an existing ``final`` is a
            :class:`FileExistsError`). Whether that folder may be replaced is the caller's call.
        mark: write :data:`MARK_FILE` into the folder first (the folder is then recognisably
            mrexplore's, also while it is a temporary folder).

    Yields:
        The temporary folder to fill. On an exception (KeyboardInterrupt included) it is removed
        and ``final`` is left as it was.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    if not replace and (final.exists() or final.is_symlink()):
        raise FileExistsError(errno.EEXIST, "folder exists", str(final))
    temp = _temp_sibling(final)
    temp.mkdir()
    try:
        if mark:
            (temp / MARK_FILE).write_text(_mark_text(), "utf-8")
        yield temp
        _install(temp, final, replace)
    except BaseException:
        shutil.rmtree(temp, ignore_errors=True)
        raise


# --------------------------------------------------------------------------------------------------
# Leftovers of killed writers


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this host (a zombie does not count)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return True
    return state not in ("Z", "X")


def _ours(folder: Path) -> bool:
    """A temporary folder that mrexplore wrote on this host (marker), or an empty one."""
    if not has_mark(folder):
        return not any(folder.iterdir())
    lines = (folder / MARK_FILE).read_text("utf-8").splitlines()
    hosts = [line.split(" ", 1)[1] for line in lines if line.startswith("host ")]
    # on a shared file system a writer on another host has a pid we cannot check here
    return all(host == socket.gethostname() for host in hosts)


def remove_stale_temps(folder: str | Path) -> int:
    """Remove the temporary siblings that killed writers left in ``folder``; returns how many.

    An entry is removed only when its name is one of ours (``.<target>.tmp-<pid>-<tag>``), the
    process ``pid`` no longer runs, and, for a folder, it carries :data:`MARK_FILE` written on
    this host or is empty. A temporary file is a partial copy of a file written atomically. An
    old folder renamed aside whose target is missing (the writer died between its two renames) is
    renamed back instead and not counted. Everything else is left alone.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return 0
    removed = 0
    for entry in sorted(folder.iterdir()):
        match = _TEMP_NAME.match(entry.name)
        if match is None or _alive(int(match["pid"])):
            continue
        try:
            mode = entry.lstat().st_mode
            if stat.S_ISDIR(mode):
                if not _ours(entry):
                    continue
                target = folder / match["target"]
                if match["old"] and not (target.exists() or target.is_symlink()):
                    os.rename(entry, target)
                    continue
                shutil.rmtree(entry)
            elif stat.S_ISREG(mode):
                entry.unlink()
            else:
                continue
        except (OSError, ValueError):
            continue  # gone meanwhile, or unreadable: leave it
        removed += 1
    return removed


# --------------------------------------------------------------------------------------------------
# Where output may go


def _read_only(path: Path) -> bool:
    # no write bit at all counts too: root could write there, but someone marked it read-only
    return not os.access(path, os.W_OK) or not path.stat().st_mode & 0o222


def check_output_path(path: str | Path, what: str = "output folder", *, into: bool = False) -> None:
    """Refuse, before any work, an output folder that cannot or must not be written.

    Refused: an existing file; the current folder or one of its parents; a path below a file; a
    read-only folder; a folder in which no temporary folder can be made (probed by making and
    removing one). Whether an existing folder may be written is decided by the caller.

    Args:
        path: the output folder.
        what: how messages name it (``--out``).
        into: files are written into ``path`` itself (a batch folder) rather than ``path`` being
            replaced as a whole from its parent (a run folder).

    Raises:
        InputError: one line naming the path and the problem.
    """
    path = Path(path)
    try:
        resolved = path.resolve()
    except (OSError, RuntimeError) as exc:  # a symlink loop, an unreadable folder
        raise InputError(f"{what} {path} cannot be resolved: {exc}") from None
    here = Path.cwd().resolve()
    if resolved == here or resolved in here.parents:
        raise InputError(f"{what} {path} is the current folder or one of its parents; "
                         "name a new folder")
    if path.exists() and not path.is_dir():
        raise InputError(f"{what} {path} is a file, not a folder")
    if path.is_dir() and _read_only(path):
        raise InputError(f"{what} {path} is a read-only folder")
    where = resolved if into and path.is_dir() else resolved.parent
    while not where.exists():
        where = where.parent
    if not where.is_dir():
        raise InputError(f"{what} {path} is below {where}, which is a file")
    if _read_only(where):
        raise InputError(f"{what} {path} cannot be written: {where} is read-only")
    try:
        probe = tempfile.mkdtemp(prefix=f".probe{TEMP_MARK}{os.getpid()}-", dir=where)
        os.rmdir(probe)
    except OSError as exc:
        raise InputError(f"{what} {path} cannot be written: no folder can be made in {where} "
                         f"({exc.strerror or exc})") from None
