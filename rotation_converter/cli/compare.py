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
``rotation_converter compare BAG --reference TOPIC[:PATH] --estimate TOPIC[:PATH]``.

Prints the offset between two orientation sources, the residual and the
drift; writes the summary (--json), one row per pair (--csv, --parquet) and
the residual over time (--plot), all together or none.  Errors: one line on
stderr, exit status 2, nothing written.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys
from typing import Any, Optional, Sequence

from .bag import add_input_argument, add_reading_arguments
from .common import EXIT_USAGE, OneLineParser, run_until_stopped
from .entry_points import missing_module_message
from .progress import MessageProgress
from .. import core
from ..bag.compare import BagComparison, compare_bag, format_angle
from ..bag.paths import check_paths, NamedPath
from ..bag.plot import DPI, FIGURE_WIDTH_INCHES, LINE_WIDTH, ROW_HEIGHT_INCHES
from ..files.atomic import AtomicFile, publish_all
from ..files.errors import BagError

__all__ = ['build_parser', 'main', 'pairs_table', 'write_outputs']

PROG = 'rotation_converter compare'
PANEL_HEIGHT_SHARE = 0.7  # of the bag plot's row height: four panels of one line each


def build_parser() -> argparse.ArgumentParser:
    """Return the command's argument parser."""
    parser = OneLineParser(
        prog=PROG,
        description='Compare two orientation sources of a recording: the constant rotation '
        'between them (a mounting error), what is left (the residual) and how it drifts. '
        'No ROS needed.',
        epilog='TOPIC[:PATH]: any topic the bag tool reads, its orientation found by type or at '
        'the field path PATH; on a TF topic TOPIC:CHILD_FRAME (e.g. /tf:base_link). Times: '
        'header stamps, or receive times for a source without them. See docs/compare.md.',
    )
    add_input_argument(parser, 'BAG')
    parser.add_argument('--reference', required=True, metavar='TOPIC[:PATH]')
    parser.add_argument('--estimate', required=True, metavar='TOPIC[:PATH]')
    parser.add_argument(
        '--max-gap',
        type=float,
        default=core.DEFAULT_MAX_GAP,
        metavar='S',
        help='seconds: the farthest two paired samples may be apart, or with --interpolate the '
        'longest reference gap to interpolate over (default %(default)g)',
    )
    parser.add_argument(
        '--interpolate',
        action='store_true',
        help='slerp the reference at each estimate stamp instead of pairing nearest samples',
    )
    parser.add_argument(
        '--axes',
        default=core.DEFAULT_AXES,
        metavar='AXES',
        help='Euler convention of every angle reported (default sxyz = roll, pitch, yaw)',
    )
    parser.add_argument('--degrees', action='store_true', help='angles in degrees')
    parser.add_argument(
        '--nees',
        action='store_true',
        help="also the normalized error of the residual from both sources' rotational "
        'covariances (Imu, Odometry, PoseWithCovariance)',
    )
    add_reading_arguments(parser)
    parser.add_argument('--json', metavar='FILE', help='write the summary as JSON')
    parser.add_argument('--csv', metavar='FILE', help='write one CSV row per pair')
    parser.add_argument('--parquet', metavar='FILE', help='write one Parquet row per pair')
    parser.add_argument('--plot', metavar='FILE.png', help='plot the residual over time')
    parser.add_argument('--quiet', action='store_true', help='no summary')
    return parser


def pairs_table(result: BagComparison) -> Any:
    """
    Return one pyarrow row per pair.

    Columns: reference_stamp, estimate_stamp (timestamp[ns, UTC]),
    raw_angle, residual_<angle name> (3), residual_angle, and nees with
    --nees, in the comparison's unit.
    """
    import pyarrow as pa

    from ..files.tables import arrow_numbers

    c = result.comparison
    ref_ns, est_ns = result.pair_stamps_ns()
    stamp = pa.timestamp('ns', tz='UTC')
    columns = {
        'reference_stamp': arrow_numbers(ref_ns, stamp),
        'estimate_stamp': arrow_numbers(est_ns, stamp),
        'raw_angle': arrow_numbers(c.raw_angle),
    }
    for column, name in enumerate(c.angle_names):
        columns[f'residual_{name}'] = arrow_numbers(c.residual_euler[:, column])
    columns['residual_angle'] = arrow_numbers(c.residual_angle)
    if c.nees is not None:
        columns['nees'] = arrow_numbers(c.nees)
    metadata = {
        'rotation_converter': json.dumps(
            {'unit': c.unit, 'axes': c.axes, 'reference': result.reference.spec,
             'estimate': result.estimate.spec}
        )
    }
    table = pa.Table.from_arrays(list(columns.values()), names=list(columns))
    return table.replace_schema_metadata(metadata)


def _csv_text(result: BagComparison) -> bytes:
    """Return the pairs as CSV: exact decimal stamps, floats in their shortest exact text."""
    from ..files.tables import exact_seconds

    c = result.comparison
    ref_ns, est_ns = result.pair_stamps_ns()
    names = [f'residual_{name}' for name in c.angle_names]
    header = ['reference_stamp', 'estimate_stamp', 'raw_angle', *names, 'residual_angle']
    values = [c.raw_angle, *c.residual_euler.T, c.residual_angle]
    if c.nees is not None:
        header.append('nees')
        values.append(c.nees)
    stamps = zip(exact_seconds(ref_ns).to_pylist(), exact_seconds(est_ns).to_pylist())
    rows = [','.join(header)]
    for (ref, est), *numbers in zip(stamps, *(v.tolist() for v in values)):
        rows.append(','.join([ref, est, *map(repr, numbers)]))
    return ('\n'.join(rows) + '\n').encode()


def figure(result: BagComparison) -> Any:
    """Draw the residual Euler angles and angle over time, the offset written on top."""
    import matplotlib

    matplotlib.use('Agg')
    from matplotlib.figure import Figure

    c = result.comparison
    rows = 4
    height = ROW_HEIGHT_INCHES * rows * PANEL_HEIGHT_SHARE
    fig = Figure(figsize=(FIGURE_WIDTH_INCHES, height), dpi=DPI, layout='constrained')
    grid = fig.subplots(rows, 1, sharex=True, squeeze=True)
    t = c.t_est - (c.t_est[0] if len(c.t_est) else 0.0)
    series = [*c.residual_euler.T, c.residual_angle]
    labels = [*c.angle_names, 'angle']
    for axes, values, label in zip(grid, series, labels):
        axes.plot(t, values, linewidth=LINE_WIDTH, color='C0')
        stats = c.residual[label]
        axes.set_ylabel(f'{label} [{c.unit}]')
        axes.grid(True, alpha=0.3)
        text = f'rmse {stats.rmse:.3g}, max {stats.max:.3g}'
        if label in c.drift:
            text += f', drift {c.drift[label]:+.3g} {c.unit}/min'
            slope = c.drift[label] / 60.0
            if math.isfinite(slope):
                fit = stats.mean + slope * (c.t_est - c.t_est.mean())
                axes.plot(t, fit, linewidth=LINE_WIDTH, color='C3', linestyle='--')
        axes.set_title(text, loc='right', fontsize=9)
    grid[-1].set_xlabel(f'estimate stamp since the first pair [s] ({c.pairs} pairs)')
    offset = ', '.join(
        f'{n} {format_angle(v, c.degrees)}' for n, v in zip(c.angle_names, c.offset.euler.tolist())
    )
    fig.suptitle(
        f'{result.estimate.spec} against {result.reference.spec}: estimate = reference rotated '
        f'by {offset} {c.unit} (spread {c.offset.spread:.3g} {c.unit}); residual E = '
        r'$R_{est} R_{off}^{-1} R_{ref}^{-1}$' + f' ({c.axes})',
        fontsize=11,
        x=0.01,
        ha='left',
    )
    return fig


def write_outputs(
    result: BagComparison,
    *,
    json_path: Optional[str] = None,
    csv: Optional[str] = None,
    parquet: Optional[str] = None,
    plot: Optional[str] = None,
) -> list[str]:
    """Write the outputs asked for, all together or none (atomic); return what was written."""
    targets: list[tuple[AtomicFile, str]] = []
    try:
        if json_path is not None:
            target = AtomicFile(Path(json_path))
            target.create().write(
                (json.dumps(result.as_dict(), indent=2, allow_nan=True) + '\n').encode()
            )
            targets.append((target, json_path))
        if csv is not None:
            target = AtomicFile(Path(csv))
            target.create().write(_csv_text(result))
            targets.append((target, f'{csv} ({result.comparison.pairs} rows)'))
        if parquet is not None:
            import pyarrow.parquet as pq

            target = AtomicFile(Path(parquet))
            pq.write_table(pairs_table(result), target.create(), compression='zstd')
            targets.append((target, f'{parquet} ({result.comparison.pairs} rows)'))
        if plot is not None:
            target = AtomicFile(Path(plot))
            figure(result).savefig(target.create(), format='png', dpi=DPI)
            targets.append((target, plot))
        for target, _name in targets:
            target.finish()
        publish_all([target for target, _name in targets])
    except OSError as exc:
        for target, _name in targets:
            target.discard()
        raise BagError(str(exc.filename or 'output'), exc.strerror or str(exc)) from None
    except BaseException:
        for target, _name in targets:
            target.discard()
        raise
    return [name for _target, name in targets]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``rotation_converter compare``."""
    args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
    missing = args.plot is not None and missing_module_message('compare', 'matplotlib')
    if missing:
        print(missing, file=sys.stderr)
        return EXIT_USAGE
    outputs = [
        NamedPath(option, Path(path))
        for option, path in (
            ('json', args.json),
            ('csv', args.csv),
            ('parquet', args.parquet),
            ('plot', args.plot),
        )
        if path is not None
    ]

    def work() -> tuple[BagComparison, list[str]]:
        check_paths([Path(p) for p in args.inputs], outputs)
        result = compare_bag(
            args.inputs,
            args.reference,
            args.estimate,
            max_gap=args.max_gap,
            interpolate=args.interpolate,
            axes=args.axes,
            degrees=args.degrees,
            nees=args.nees,
            normalize=args.normalize,
            vector_input=args.vector_input,
        )
        written = write_outputs(
            result, json_path=args.json, csv=args.csv, parquet=args.parquet, plot=args.plot
        )
        return result, written

    done, status = run_until_stopped(PROG, work, MessageProgress(None), 'no output written')
    if done is None:
        return status
    result, written = done
    if not args.quiet:
        print(result.summary_text())
        if written:
            print(f'Wrote {", ".join(written)}.')
    return 0
