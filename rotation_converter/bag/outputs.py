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
The bag tool's outputs, one interface: create, write, finish, discard, describe.

``convert_bag`` treats every output alike: it creates each one (a hidden
temporary next to the final path, files/atomic.py), writes every chunk to
each, finishes them all, then renames them all into place together
(``publish_all`` of their ``target``), or discards them all on an error,
Ctrl-C or SIGTERM.  What an output needs from the conversion (Euler angles,
axis-angle, the input's messages themselves) it says in ``needs``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Protocol, Sequence

from .conversion import Converted

__all__ = ['BagToolOutput', 'Needs', 'RawMessages']

# The input's messages of one chunk as read: (connection, receive time ns, bytes).
RawMessages = Optional[Sequence[tuple[Any, int, bytes]]]


@dataclass(frozen=True)
class Needs:
    """What an output needs: Euler angles, axis-angle, every message of the input (a copy)."""

    euler: bool = False
    axis_angle: bool = False
    raw: bool = False


class BagToolOutput(Protocol):
    """
    One output of the bag tool (--csv, --parquet, --out-bag, --plot).

    ``target``: its AtomicFile or AtomicDirectory; ``needs``: what the
    conversion must give it.  ``create`` starts the temporary, ``write`` takes
    one chunk (the input's messages when ``needs.raw``, else None; the
    converted series), ``finish`` completes the temporary, ``discard``
    removes it, ``describe`` says what was written, for the summary.
    """

    target: Any
    needs: Needs

    def create(self) -> None:
        """Create the temporary output."""

    def write(self, raw: RawMessages, converted: Sequence[Converted]) -> None:
        """Write one chunk."""

    def finish(self) -> None:
        """Complete the temporary output (publish_all moves it into place)."""

    def discard(self) -> None:
        """Remove the temporary output."""

    def describe(self) -> str:
        """Return the output's line in the summary: its path and what it holds."""
