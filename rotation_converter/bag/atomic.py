"""Outputs that appear only when complete: written under a temporary name, renamed at the end.

The temporary name is hidden (a leading dot) and next to the target, so the
rename stays on one file system.  An interrupted run leaves at most a
``.NAME.PID.tmp`` file or folder, never NAME itself.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import BinaryIO, Optional

from .errors import BagError


def temporary_path(final: Path) -> Path:
    """The hidden temporary name of ``final`` for this process."""
    return final.with_name(f'.{final.name}.{os.getpid()}.tmp')


def _problem(exc: OSError) -> str:
    return f'cannot write ({exc.strerror or exc})'


class AtomicFile:
    """A file written as ``.NAME.PID.tmp`` and renamed to NAME by commit(); discard() removes it."""

    def __init__(self, final: Path) -> None:
        self.final = final
        self.temporary = temporary_path(final)
        self.stream: Optional[BinaryIO] = None

    def open(self) -> BinaryIO:
        """Create the temporary file (BagError when the place is not writable)."""
        if self.final.is_dir():
            raise BagError(str(self.final), 'is a directory')
        try:
            self.stream = open(self.temporary, 'wb')
        except OSError as exc:
            raise BagError(str(self.final), _problem(exc)) from None
        return self.stream

    def commit(self) -> None:
        """Flush, close and rename to the final name."""
        try:
            if self.stream is not None:
                self.stream.close()
                self.stream = None
            os.replace(self.temporary, self.final)
        except OSError as exc:
            raise BagError(str(self.final), _problem(exc)) from None

    def discard(self) -> None:
        """Close and remove the temporary file, if any."""
        if self.stream is not None:
            self.stream.close()
            self.stream = None
        try:
            self.temporary.unlink()
        except OSError:
            pass  # never created (the place was not writable) or already gone


class AtomicDirectory:
    """A folder built as ``.NAME.PID.tmp/NAME`` (so files inside it are named after NAME), then moved to NAME."""

    def __init__(self, final: Path) -> None:
        self.final = final
        self.staging = temporary_path(final)
        self.inner = self.staging / final.name

    def open(self) -> Path:
        """Create the staging folder and return where to build NAME; an existing NAME is an error."""
        if self.final.exists():
            raise BagError(str(self.final), 'exists already; not overwriting it')
        try:
            self.staging.mkdir()
        except OSError as exc:
            raise BagError(str(self.final), _problem(exc)) from None
        return self.inner

    def commit(self) -> None:
        """Move NAME into place and remove the staging folder."""
        if self.final.exists():
            raise BagError(
                str(self.final), 'appeared while writing; the result is left in ' + str(self.inner)
            )
        try:
            os.rename(self.inner, self.final)
            self.staging.rmdir()
        except OSError as exc:
            raise BagError(str(self.final), _problem(exc)) from None

    def discard(self) -> None:
        """Remove the staging folder and everything in it."""
        shutil.rmtree(self.staging, ignore_errors=True)
