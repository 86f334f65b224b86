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
What every command of the command line shares, defined once.

The one-line argument parser, the exit codes, the ``--axes`` and
``--degrees`` options, the words a library parameter is spelled with on the
command line (``out_bag`` -> ``--out-bag``), and ``run_until_stopped``, which
turns a BagError, Ctrl-C or SIGTERM into one line on stderr and an exit status.
Nothing here imports ROS or rosbags.
"""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Any, Callable, NoReturn, Optional, TypeVar

from ..core.conventions import AXES_STRINGS, DEFAULT_AXES
from ..files.errors import BagError

__all__ = [
    'EXIT_FAILED',
    'EXIT_INTERRUPTED',
    'EXIT_OK',
    'EXIT_TERMINATED',
    'EXIT_USAGE',
    'OneLineParser',
    'add_axes_option',
    'add_degrees_option',
    'error_text',
    'fail',
    'option_words',
    'run_until_stopped',
]

EXIT_OK = 0
# The fleet: some bags failed (each is listed with its reason).
EXIT_FAILED = 1
# A usage error or bad input: one line on stderr, nothing written.
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130  # Ctrl-C (128 + SIGINT)
EXIT_TERMINATED = 143  # SIGTERM (128 + SIGTERM)
# Library parameters that the command line does not spell '--<parameter with dashes>'.
_OPTION_WORDS = {
    'inputs': 'INPUT',
    'sources': 'SOURCE',
    'fields': '--field',
    'file_format': '--format',
}
Result = TypeVar('Result')


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f'{self.prog}: error: {message} (see --help)\n')


def fail(prog: str, message: str) -> int:
    """Print ``prog: error: message`` on stderr; return the usage exit status."""
    print(f'{prog}: error: {message}', file=sys.stderr)
    return EXIT_USAGE


def add_axes_option(parser: argparse.ArgumentParser, what: str = 'Euler convention') -> None:
    """Add ``--axes`` (default sxyz): one of the 24 axes strings, scipy's spellings or rpy."""
    parser.add_argument(
        '--axes',
        default=DEFAULT_AXES,
        metavar='AXES',
        help=f'{what} (default {DEFAULT_AXES} = roll, pitch, yaw; one of '
        f"{', '.join(AXES_STRINGS)}, scipy's xyz/XYZ spellings, or rpy)",
    )


def add_degrees_option(parser: argparse.ArgumentParser, also: str = '') -> None:
    """Add ``--degrees``: every angle in degrees (the degrees rule, messages/vocabulary.py)."""
    parser.add_argument(
        '--degrees',
        action='store_true',
        help='every angle in degrees, in and out: Euler angles, axis-angle angles and rotation '
        'vectors' + (f', {also}' if also else ''),
    )


def option_words(parameter: str) -> str:
    """Return how the command line spells a library parameter: 'out_bag' -> '--out-bag'."""
    return _OPTION_WORDS.get(parameter, '--' + parameter.replace('_', '-'))


def error_text(error: BagError) -> str:
    """Return a BagError's text in the command line's words (options, not parameters)."""
    return error.describe(option_words)


class _Terminated(BaseException):
    """SIGTERM, raised in the main thread so that outputs are cleaned up as for Ctrl-C."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise _Terminated()


def run_until_stopped(
    prog: str, work: Callable[[], Result], progress: Any, kept: str
) -> tuple[Optional[Result], int]:
    """
    Run ``work()`` with SIGTERM raised like Ctrl-C; return ``(result, 0)`` or ``(None, status)``.

    A BagError, Ctrl-C or SIGTERM prints its one line on stderr (``kept`` says what the user
    still has) and gives exit status 2, 130 or 143.
    """
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return work(), EXIT_OK
    except BagError as exc:
        progress.finish()
        return None, fail(prog, error_text(exc))
    except KeyboardInterrupt:
        print(f'\n{prog}: interrupted; {kept}', file=sys.stderr)
        return None, EXIT_INTERRUPTED
    except _Terminated:
        print(f'{prog}: terminated; {kept}', file=sys.stderr)
        return None, EXIT_TERMINATED
    finally:
        signal.signal(signal.SIGTERM, previous)
