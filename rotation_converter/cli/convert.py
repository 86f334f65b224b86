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
``rotation_converter convert``: one rotation to every representation, no ROS needed.

Errors: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import json
from typing import Sequence

from .common import add_axes_option, add_degrees_option, EXIT_OK, fail, OneLineParser
from ..core import ConversionError, convert, euler_angle_names, Representations
from ..core.represent import REPRESENTATION_SIZES
from ..messages.vocabulary import angle_unit, REPRESENTATIONS

__all__ = ['format_representations', 'main', 'run_convert']

PROG = 'rotation_converter convert'
# Errors found after parsing start with the top-level command's name, as the dispatcher's do.
ERROR_PROG = 'rotation_converter'
OUTPUTS = REPRESENTATIONS + ('all',)


def _convert_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog=PROG,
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
    add_axes_option(parser, 'Euler convention for input and output')
    add_degrees_option(parser)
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
    unit = angle_unit(result.degrees)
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
        return fail(
            ERROR_PROG,
            f'--from {args.source} takes {size} numbers, '
            f'got {len(args.values)}: {_numbers(args.values)}'
        )
    try:
        result = convert(
            args.source, args.values, args.axes, args.degrees, normalize=args.normalize
        )
    except ConversionError as exc:
        return fail(ERROR_PROG, str(exc))
    if args.json:
        print(json.dumps(result.as_dict()))
    else:
        print(format_representations(result, args.to))
    return EXIT_OK


def main(argv: Sequence[str]) -> int:
    """Entry point of ``rotation_converter convert``."""
    return run_convert(argv)
