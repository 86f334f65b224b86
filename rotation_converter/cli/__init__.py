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
Command line: ``rotation_converter {convert,node,bag,fleet,compare,demo} ...``.

``convert`` needs no ROS: it converts one rotation to every representation.
``node``, ``bag``, ``fleet``, ``compare`` and ``demo`` hand their arguments to those front ends,
which import ROS or rosbags only when called.  Errors: one line on stderr, status 2.
"""

from __future__ import annotations

import sys
from typing import Optional, Sequence

from .common import EXIT_OK, EXIT_USAGE, fail
from .entry_points import COMMANDS, PROG, run_front_end

__all__ = ['main']


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``python -m rotation_converter`` and the ``rotation_converter`` command."""
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = ', '.join(COMMANDS)
    if not argv or argv[0] in ('-h', '--help'):
        print(f'usage: {PROG} {{{commands}}} ...\n\n{__doc__.strip()}')
        return EXIT_OK if argv else EXIT_USAGE
    command, rest = argv[0], argv[1:]
    if command in COMMANDS:
        return run_front_end(command, rest)
    return fail(PROG, f'unknown command {command!r}: expected one of {commands}')
