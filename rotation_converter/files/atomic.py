# Copyright 2026 rotation_converter maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Outputs that appear together, and only when every one of them is complete.

Each output is written under its own hidden temporary name next to its final
path (``.NAME.PID.RANDOM.tmp``, created exclusively, so two outputs never
share one), then ``publish_all`` renames them all into place.  A rename is
on one file system, so it either happens or not; if one fails, the renames
already made are undone (a replaced file gets its old content back), so
either every output appears or none does.  ``discard`` removes a temporary:
a failed or interrupted run (Ctrl-C, SIGTERM) leaves nothing behind, a
killed one (SIGKILL) at most hidden temporaries.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
import os
from pathlib import Path
import secrets
import shutil
import signal
import threading
from typing import BinaryIO, Optional, Protocol, TypeVar

from .errors import BagError

__all__ = ['AtomicDirectory', 'AtomicFile', 'Staged', 'publish_all']

TEMPORARY_SUFFIX = '.tmp'
BACKUP_SUFFIX = '.old'
NAME_ATTEMPTS = 100  # random names tried before giving up (a clash is a 1 in 2**32 event)
RANDOM_BYTES = 4
DEFERRED_SIGNALS = (signal.SIGINT, signal.SIGTERM)
Made = TypeVar('Made')


def hidden_name(final: Path, suffix: str) -> Path:
    """Return a new hidden name next to ``final``: ``.NAME.PID.RANDOM<suffix>``."""
    return final.with_name(
        f'.{final.name}.{os.getpid()}.{secrets.token_hex(RANDOM_BYTES)}{suffix}'
    )


def _problem(exc: OSError) -> str:
    return f'cannot write ({exc.strerror or exc})'


def _create(final: Path, make: Callable[[Path], Made]) -> tuple[Path, Made]:
    """Create a fresh hidden temporary next to ``final`` with ``make`` (failing if it exists)."""
    for _attempt in range(NAME_ATTEMPTS):
        candidate = hidden_name(final, TEMPORARY_SUFFIX)
        try:
            made = make(candidate)
        except FileExistsError:
            continue
        except OSError as exc:
            raise BagError(str(final), _problem(exc)) from None
        return candidate, made
    raise BagError(str(final), 'cannot write (no free temporary name)')


class Staged(Protocol):
    """One output's temporary: moved to its final name, moved back, or removed."""

    final: Path

    def publish(self) -> None:
        """Move the finished temporary to the final name (BagError if it cannot)."""

    def unpublish(self) -> None:
        """Undo publish(): the final name as it was before, the output back in its temporary."""

    def settle(self) -> None:
        """Forget what publish() kept for unpublish() (once every output is in place)."""

    def discard(self) -> None:
        """Remove the temporary and everything in it."""


class AtomicFile:
    """A file written as a hidden temporary; publish() renames it to its final name."""

    def __init__(self, final: Path) -> None:
        self.final = final
        self.temporary: Optional[Path] = None
        self.stream: Optional[BinaryIO] = None
        self._backup: Optional[Path] = None

    def create(self) -> BinaryIO:
        """Create the temporary file (BagError when the place is not writable)."""
        if self.final.is_dir():
            raise BagError(str(self.final), 'is a directory')
        self.temporary, self.stream = _create(self.final, lambda path: open(path, 'xb'))
        return self.stream

    def finish(self) -> None:
        """Flush and close the temporary file."""
        if self.stream is not None:
            stream, self.stream = self.stream, None
            try:
                stream.close()
            except OSError as exc:
                raise BagError(str(self.final), _problem(exc)) from None

    def publish(self) -> None:
        """Rename the temporary to the final name; a file there is kept aside until settle()."""
        if self.final.is_dir():
            raise BagError(str(self.final), 'is a directory')
        try:
            if os.path.lexists(self.final):
                backup = hidden_name(self.final, BACKUP_SUFFIX)
                os.rename(self.final, backup)
                self._backup = backup
            os.rename(self.temporary, self.final)
        except OSError as exc:
            self._restore()
            raise BagError(str(self.final), _problem(exc)) from None

    def unpublish(self) -> None:
        """Move the file back to its temporary name and restore what was at the final name."""
        try:
            os.rename(self.final, self.temporary)
        except OSError:
            pass  # nothing more can be done; discard() still removes the temporary if it is there
        self._restore()

    def _restore(self) -> None:
        if self._backup is not None:
            try:
                os.rename(self._backup, self.final)
            except OSError:
                pass  # left under its hidden backup name, never deleted
            self._backup = None

    def settle(self) -> None:
        """Delete the replaced file kept aside by publish()."""
        if self._backup is not None:
            try:
                os.unlink(self._backup)
            except OSError:
                pass  # a hidden leftover, never the output
            self._backup = None

    def discard(self) -> None:
        """Close and remove the temporary file, if any."""
        if self.stream is not None:
            try:
                self.stream.close()
            except OSError:
                pass  # the file goes anyway
            self.stream = None
        if self.temporary is not None:
            try:
                self.temporary.unlink()
            except OSError:
                pass  # never created or already published


class AtomicDirectory:
    """
    An output (a bag folder or file) built as ``.NAME.PID.RANDOM.tmp/NAME``, then moved to NAME.

    Building it inside a staging folder keeps its own name, so the files that
    a bag writer names after its folder are named after NAME.  An existing
    NAME is an error: it is never replaced.
    """

    def __init__(self, final: Path) -> None:
        self.final = final
        self.staging: Optional[Path] = None

    @property
    def inner(self) -> Path:
        """Where the output is built."""
        assert self.staging is not None, 'create() first'
        return self.staging / self.final.name

    def create(self) -> Path:
        """Create the staging folder, return where to build NAME; an existing NAME is an error."""
        if os.path.lexists(self.final):
            raise BagError(str(self.final), 'exists already; not overwriting it')
        self.staging, _ = _create(self.final, Path.mkdir)
        return self.inner

    def finish(self) -> None:
        """Nothing to do: the writer has closed what it built."""

    def publish(self) -> None:
        """Move NAME into place (BagError if NAME appeared meanwhile)."""
        if os.path.lexists(self.final):
            raise BagError(str(self.final), 'appeared while writing; not overwriting it')
        try:
            os.rename(self.inner, self.final)
        except OSError as exc:
            raise BagError(str(self.final), _problem(exc)) from None

    def unpublish(self) -> None:
        """Move NAME back into the staging folder."""
        try:
            os.rename(self.final, self.inner)
        except OSError:
            pass  # nothing more can be done

    def settle(self) -> None:
        """Remove the empty staging folder."""
        if self.staging is not None:
            try:
                self.staging.rmdir()
            except OSError:
                pass  # a hidden leftover, never the output

    def discard(self) -> None:
        """Remove the staging folder and everything in it."""
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """
    Hold off Ctrl-C and SIGTERM while outputs are renamed (main thread only).

    The renames finish together.

    A signal that arrives meanwhile is dropped: by then every output is
    complete, and the run ends a moment later as if it had come after.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {number: signal.signal(number, signal.SIG_IGN) for number in DEFERRED_SIGNALS}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def publish_all(outputs: Sequence[Staged]) -> None:
    """Move every finished output into place, or none: a failure undoes the renames made."""
    done: list[Staged] = []
    with _signals_deferred():
        try:
            for output in outputs:
                output.publish()
                done.append(output)
        except BaseException:
            for output in reversed(done):
                output.unpublish()
            raise
        for output in outputs:
            output.settle()
