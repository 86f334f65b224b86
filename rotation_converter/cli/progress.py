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
Progress bars of the bag and fleet commands (tqdm), drawn only when stderr is a terminal.

``MessageProgress``: messages read of one recording (done/total, rate, time
left).  ``FleetProgress``: bags done of a fleet, with the messages read and
their rate.  Both do nothing when the stream is not a terminal, so logs and
pipes get no control characters.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Optional, TextIO

__all__ = ['FleetProgress', 'MessageProgress', 'is_terminal']

REDRAW_SECONDS = 0.25
DEFAULT_COLUMNS = 80  # for a terminal that reports no width
MIN_SECONDS = 1e-9  # no division by zero in the first instant


def is_terminal(stream: Optional[TextIO]) -> bool:
    """Whether ``stream`` is an interactive terminal."""
    try:
        return stream is not None and stream.isatty()
    except (AttributeError, ValueError):
        return False


def _columns(stream: TextIO) -> int:
    """Return the terminal's width (0 when it does not say, as a new pseudo-terminal)."""
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, OSError, ValueError):
        return 0


def _bar(stream: TextIO, **options: Any) -> Any:
    from tqdm import tqdm  # imported only where a bar is drawn

    class Bar(tqdm):
        # No monitor thread: the fleet's workers are forked only from a process of one thread.
        monitor_interval = 0

    if _columns(stream) > 0:
        options['dynamic_ncols'] = True  # follows the window's width
    else:
        options['ncols'] = DEFAULT_COLUMNS
    return Bar(file=stream, mininterval=REDRAW_SECONDS, **options)


class MessageProgress:
    """``progress(done, total)`` callback of convert_bag: messages read of one recording."""

    def __init__(self, stream: Optional[TextIO] = None) -> None:
        stream = sys.stderr if stream is None else stream
        self._stream = stream if is_terminal(stream) else None
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        """Show ``done`` of ``total`` messages."""
        if self._stream is None:
            return
        if self._bar is None:
            self._bar = _bar(self._stream, total=total, unit='msg', unit_scale=True)
        self._bar.total = total
        self._bar.update(done - self._bar.n)

    def finish(self) -> None:
        """End the bar's line."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


class FleetProgress:
    """
    Bags done of a fleet (time left from their rate), with the messages read and their rate.

    ``start(bags)`` once the number of bags is known, ``bag_done`` per bag,
    ``finish()`` at the end.
    """

    def __init__(self, stream: Optional[TextIO] = None) -> None:
        stream = sys.stderr if stream is None else stream
        self._stream = stream if is_terminal(stream) else None
        self._bar: Any = None
        self._messages = 0
        self._started = time.perf_counter()

    def start(self, bags: int) -> None:
        """Draw the bar for ``bags`` bags."""
        self._started = time.perf_counter()
        if self._stream is not None:
            self._bar = _bar(self._stream, total=bags, unit='bag')

    def bag_done(self, messages: int, failed: bool = False) -> None:
        """Count one bag (converted, complete already, or failed) and the messages it read."""
        self._messages += messages
        if self._bar is None:
            return
        rate = self._messages / max(time.perf_counter() - self._started, MIN_SECONDS)
        self._bar.set_postfix_str(f'{self._messages} messages, {rate:.0f} msg/s', refresh=False)
        self._bar.update(1)

    def finish(self) -> None:
        """End the bar's line."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
