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

import argparse
import json
import sys
from typing import NoReturn, Optional, Sequence

from .core import AXES_STRINGS, ConversionError, convert, euler_angle_names, Representations
from .core.represent import REPRESENTATION_SIZES
from .entry_points import FRONT_ENDS, run_front_end
from .vocabulary import REPRESENTATIONS

__all__ = ['format_representations', 'main', 'run_convert']

PROG = 'rotation_converter'
EXIT_USAGE = 2
OUTPUTS = REPRESENTATIONS + ('all',)


class _OneLineParser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f'{self.prog}: error: {message} (see --help)\n')


def _fail(message: str) -> int:
    print(f'{PROG}: error: {message}', file=sys.stderr)
    return EXIT_USAGE


def _convert_parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog=f'{PROG} convert',
        description='Convert one rotation to other representations (no ROS needed).',
        epilog='Quaternions are x y z w (geometry_msgs order); axis_angle is x y z angle; '
        'matrix is 9 numbers, row-major; every angle (rotation vectors too) is radians unless '
        '--degrees.',
    )
    parser.add_argument(
        '--from',
        dest='source',
        required=True,
        choices=REPRESENTATIONS,
        help='input representation',
    )
    parser.add_argument('values', nargs='+', type=float, metavar='N', help='the input numbers')
    parser.add_argument(
        '--to', default='all', choices=OUTPUTS, help='what to print (default: all)'
    )
    parser.add_argument(
        '--axes',
        default='sxyz',
        metavar='AXES',
        help='Euler convention for input and output (default sxyz = roll, pitch, yaw; one of '
        f"{', '.join(AXES_STRINGS)}, scipy's xyz/XYZ spellings, or rpy)",
    )
    parser.add_argument(
        '--degrees',
        action='store_true',
        help='every angle in degrees, in and out: Euler angles, the axis-angle angle and the '
        'rotation vector',
    )
    parser.add_argument(
        '--normalize', action='store_true', help='accept a quaternion whose norm is far from 1'
    )
    parser.add_argument(
        '--json', action='store_true', help='print one JSON object with every representation'
    )
    return parser


def _numbers(values: Sequence[float]) -> str:
    return ' '.join(f'{value:.10g}' for value in values)


def format_representations(result: Representations, which: str = 'all') -> str:
    """Format readable lines, one per representation (or only ``which``)."""
    unit = 'deg' if result.degrees else 'rad'
    names = ', '.join(euler_angle_names(result.axes))
    lines = {
        'quaternion': f'quaternion (x y z w):       {_numbers(result.quaternion)}',
        'euler': f'euler {result.axes} ({names}) [{unit}]: {_numbers(result.euler)}'
        + ('   (gimbal lock: third angle set to 0)' if result.gimbal_lock else ''),
        'axis_angle': f'axis_angle (axis; angle {unit}): '
        f'{_numbers(result.axis)}; {result.angle:.10g}',
        'rotation_vector': f'rotation_vector [{unit}]:     {_numbers(result.rotation_vector)}',
        'matrix': 'matrix (row-major):\n'
        + '\n'.join('  ' + _numbers(row) for row in result.matrix),
    }
    if which == 'all':
        return '\n'.join(lines.values())
    return lines[which]


def run_convert(argv: Sequence[str]) -> int:
    """Run the ``convert`` sub-command; return the exit status."""
    args = _convert_parser().parse_args(argv)
    size = REPRESENTATION_SIZES[args.source]
    if len(args.values) != size:
        return _fail(
            f'--from {args.source} takes {size} numbers, '
            f'got {len(args.values)}: {_numbers(args.values)}'
        )
    try:
        result = convert(
            args.source, args.values, args.axes, args.degrees, normalize=args.normalize
        )
    except ConversionError as exc:
        return _fail(str(exc))
    if args.json:
        print(json.dumps(result.as_dict()))
    else:
        print(format_representations(result, args.to))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``python -m rotation_converter`` and the ``rotation_converter`` command."""
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = ', '.join(('convert',) + tuple(FRONT_ENDS))
    if not argv or argv[0] in ('-h', '--help'):
        print(f'usage: {PROG} {{{commands}}} ...\n\n{__doc__.strip()}')
        return 0 if argv else EXIT_USAGE
    command, rest = argv[0], argv[1:]
    if command == 'convert':
        return run_convert(rest)
    if command in FRONT_ENDS:
        return run_front_end(command, rest)
    return _fail(f'unknown command {command!r}: expected one of {commands}')
