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
``rotation_converter bag INPUT [INPUT ...]``: recorded orientations to CSV, bag topics and a plot.

Errors: one line on stderr naming the file and the problem, exit status 2,
before anything is written when an output is (or lies inside) an input bag.
Ctrl-C or SIGTERM: temporary outputs are removed, exit status 130 / 143.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from .common import (
    add_axes_option,
    add_degrees_option,
    EXIT_OK,
    EXIT_USAGE,
    OneLineParser,
    run_until_stopped,
)
from .entry_points import missing_module_message
from .progress import MessageProgress
from ..bag import convert_bag, Options, STORAGES, TARGETS
from ..core import INTERPRETATIONS
from ..messages.vocabulary import VECTOR_INPUTS

__all__ = ['add_conversion_arguments', 'build_parser', 'conversion_options', 'main']

PROG = 'rotation_converter bag'


def build_parser() -> argparse.ArgumentParser:
    """Return the command's argument parser."""
    parser = OneLineParser(
        prog=PROG,
        description='Convert the orientations recorded in ROS bags (ROS 2 sqlite3/mcap, ROS 1) '
        'to Euler angles, axis-angle, ... as CSV, as new topics of a copy of the bag, and as a '
        'plot. No ROS needed.',
        epilog='Several INPUTs are read as one recording (e.g. the parts of a split bag), in '
        'receive-time order. Invalid samples (NaN, Inf, zero or non-unit quaternions) are '
        'counted and written as NaN rows.',
    )
    add_input_argument(parser, 'INPUT')
    add_conversion_arguments(parser)
    add_output_arguments(parser)
    return parser


def add_input_argument(parser: argparse.ArgumentParser, metavar: str) -> None:
    """Add the bags to read (shared with the compare command)."""
    parser.add_argument(
        'inputs', nargs='+', metavar=metavar, help='bag folder, .db3, .mcap or ROS 1 .bag file'
    )


def add_reading_arguments(parser: argparse.ArgumentParser) -> None:
    """Add how rotations are read: Vector3 input and far-from-unit quaternions (also compare's)."""
    parser.add_argument(
        '--vector-input',
        choices=VECTOR_INPUTS,
        help='also convert Vector3/Vector3Stamped topics, read as rotation vectors or Euler '
        'angles (--axes)',
    )
    parser.add_argument(
        '--normalize', action='store_true', help='accept quaternions whose norm is far from 1'
    )


def add_conversion_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options that say what to convert and how (shared with the fleet command)."""
    parser.add_argument(
        '--topics',
        nargs='+',
        metavar='TOPIC',
        help='topics to convert (default: every topic whose type carries an orientation)',
    )
    parser.add_argument(
        '--field',
        action='append',
        metavar='TOPIC:PATH',
        help="where a topic's orientation is, e.g. /robot_state:base.orientation, "
        '/poses:poses[2].orientation, /model_states:pose[*].orientation ([*]: one series per '
        'element); repeatable; other topics are introspected',
    )
    parser.add_argument(
        '--to', default='euler', choices=TARGETS, help='output representation (default: euler)'
    )
    add_axes_option(parser)
    add_degrees_option(parser, 'Vector3 input with --vector-input too')
    add_reading_arguments(parser)
    parser.add_argument(
        '--unwrap',
        action='store_true',
        help='Euler angles continuous over time (no jumps at +-180 deg); quaternion sign '
        'continuity',
    )
    parser.add_argument(
        '--covariance',
        action='store_true',
        help='propagate the orientation covariance (Imu, Odometry, PoseWithCovariance[Stamped]) '
        'to the Euler angles: <angle>_std CSV columns, <topic>/euler_covariance in --out-bag, '
        '+-1 sigma in --plot',
    )
    parser.add_argument(
        '--covariance-interpretation',
        default='fixed_axes',
        choices=INTERPRETATIONS,
        help="what the message's 3x3 rotation covariance is: rotation about the fixed axes "
        '(default, the ROS definition), about the body axes, or roll/pitch/yaw '
        '(robot_localization); see docs/conventions.md',
    )


def add_output_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the bag command's outputs."""
    parser.add_argument('--csv', metavar='FILE', help='write one CSV row per sample')
    parser.add_argument(
        '--parquet',
        metavar='FILE',
        help="write the CSV's rows as a Parquet file (exact nanosecond stamps, typed columns)",
    )
    parser.add_argument(
        '--out-bag',
        metavar='DIR',
        help='write a new bag: every message of the input, byte for byte, plus <series>/euler '
        'and <series>/axis_angle (and <series>/euler_covariance with --covariance); a ROS 1 '
        'input gives a ROS 1 .bag file',
    )
    parser.add_argument(
        '--storage',
        choices=STORAGES,
        help="storage of --out-bag from a ROS 2 input (default: the input's)",
    )
    parser.add_argument('--plot', metavar='FILE.png', help='plot the Euler angles of every series')
    parser.add_argument('--quiet', action='store_true', help='no summary')


def conversion_options(args: argparse.Namespace) -> Options:
    """Return the Options of parsed add_conversion_arguments options."""
    return Options(
        to=args.to,
        axes=args.axes,
        degrees=args.degrees,
        unwrap=args.unwrap,
        normalize=args.normalize,
        vector_input=args.vector_input,
        covariance=args.covariance,
        covariance_interpretation=args.covariance_interpretation,
    )


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``rotation_converter bag`` and ``rotation_converter_bag``."""
    args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
    missing = args.plot is not None and missing_module_message('bag', 'matplotlib')
    if missing:
        print(missing, file=sys.stderr)
        return EXIT_USAGE
    options = conversion_options(args)
    progress = MessageProgress(sys.stderr)
    summary, status = run_until_stopped(
        PROG,
        lambda: convert_bag(
            args.inputs,
            options,
            topics=args.topics,
            fields=args.field,
            csv=args.csv,
            parquet=args.parquet,
            out_bag=args.out_bag,
            storage=args.storage,
            plot=args.plot,
            progress=progress,
        ),
        progress,
        'no output written',
    )
    if summary is None:
        return status
    progress.finish()
    for note in summary.notes:
        print(f'{PROG}: note: {note}', file=sys.stderr)
    if summary.truncated is not None:
        print(f'{PROG}: {summary.truncated.line()}', file=sys.stderr)
    if not args.quiet:
        print(summary.paragraph(options))
    return EXIT_OK
