"""A single output file written while the run goes (an animation, an MCAP log), atomically.

The bytes stream into a temporary sibling (``.<name>.tmp-<pid>-<tag>``, the mark of
:mod:`mrexplore.io.atomic`), which is renamed over the target when the run is over; an
interrupted run leaves no half file at the target. An existing file is replaced only when asked.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Sequence
from pathlib import Path

from mrexplore.errors import InputError
from mrexplore.io.atomic import TEMP_MARK

__all__ = ["PendingFile", "check_output_file"]


def check_output_file(path: str | Path, what: str, suffixes: Sequence[str], *,
                      replace: bool = False) -> None:
    """Refuse, before the run, an output file that cannot or must not be written.

    Refused: a name not ending in one of ``suffixes``; an existing folder; an existing file
    unless ``replace``; a missing or read-only parent folder.

    Raises:
        InputError: one line naming the option, the path and the problem.
    """
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise InputError(f"{what} {path}: the name must end in {' or '.join(suffixes)}")
    if path.is_dir():
        raise InputError(f"{what} {path} is a folder, not a file")
    if path.exists() and not replace:
        raise InputError(f"{what} {path} exists; pass --replace to replace it or choose another name")
    parent = path.parent
    if not parent.is_dir():
        raise InputError(f"{what} {path}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{what} {path} cannot be written: {parent} is read-only")


class PendingFile:
    """The temporary sibling of ``path`` that becomes ``path`` on :meth:`commit`."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.temp = self.path.with_name(
            f".{self.path.name}{TEMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}")

    def commit(self) -> None:
        """Rename the finished temporary file over the target."""
        os.replace(self.temp, self.path)

    def discard(self) -> None:
        """Remove the temporary file (the target is left as it was)."""
        with contextlib.suppress(OSError):
            os.unlink(self.temp)
