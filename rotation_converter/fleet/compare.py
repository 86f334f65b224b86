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
``fleet --compare REFERENCE ESTIMATE``: one row per bag of the comparison, next to the dataset.

Layout: beside the dataset DIR, ``DIR_compare/bag=<bag>/part-0.parquet`` (or
``.csv``), one row per bag: the sources, the pairs, the offset (quaternion,
Euler angles, axis-angle angle, spread), the raw and residual statistics and
the drift, in the fleet's --axes and --degrees; ``problem`` says why a bag
has no numbers (a topic missing, no overlap, ...).  Beside, not inside: a
glob over DIR (``DIR/**/*.parquet``) still reads only orientations.  Read
``DIR_compare`` as its own Hive dataset.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
import shutil
from typing import Any, Optional

from .discovery import escape
from .. import core
from ..bag import compare_bag
from ..bag import Options
from ..files.atomic import AtomicFile, publish_all
from ..files.errors import BagError

__all__ = [
    'COMPARE_SUFFIX',
    'CompareOptions',
    'add_compare_arguments',
    'check_compare_folder',
    'compare_folder',
    'compare_options',
    'comparison_path',
    'comparisons_line',
    'remove_comparison',
    'row_schema',
    'update_comparison',
]

COMPARE_SUFFIX = '_compare'
BAG_KEY = 'bag'
PART_NAME = 'part-0'
STATISTICS = ('rmse', 'mean', 'median', 'max', 'min', 'std')


@dataclass(frozen=True)
class CompareOptions:
    """What to compare in each bag: two sources (TOPIC[:PATH]), the pairing rule."""

    reference: str
    estimate: str
    max_gap: float = core.DEFAULT_MAX_GAP
    interpolate: bool = False


def add_compare_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --compare, --max-gap and --interpolate to the fleet command."""
    parser.add_argument(
        '--compare',
        nargs=2,
        metavar=('REFERENCE', 'ESTIMATE'),
        help='also compare two orientation sources (TOPIC[:PATH]) of each bag: one row per bag '
        'in DIR_compare, beside DIR (see docs/compare.md)',
    )
    parser.add_argument(
        '--max-gap',
        type=float,
        default=core.DEFAULT_MAX_GAP,
        metavar='S',
        help='with --compare: seconds between paired samples (default %(default)g)',
    )
    parser.add_argument(
        '--interpolate',
        action='store_true',
        help='with --compare: slerp the reference at the estimate stamps',
    )


def compare_options(args: argparse.Namespace) -> Optional[CompareOptions]:
    """Return the CompareOptions of parsed arguments, or None without --compare."""
    if args.compare is None:
        return None
    if not (args.max_gap >= 0.0 and args.max_gap != float('inf')):
        raise BagError(
            '--max-gap', f'must be a non-negative number of seconds, got {args.max_gap}'
        )
    reference, estimate = args.compare
    check_compare_folder(Path(args.out))
    return CompareOptions(reference, estimate, args.max_gap, args.interpolate)


def compare_folder(out: Path) -> Path:
    """Return the folder of the comparison rows beside the dataset DIR: DIR_compare."""
    return out.parent / f'{out.name}{COMPARE_SUFFIX}'


def _bag_folder(out: Path, bag: str) -> Path:
    return compare_folder(out) / f'{BAG_KEY}={escape(bag)}'


def comparison_path(out: Path, bag: str, fmt: str) -> Path:
    """Return the file of one bag's comparison row."""
    return _bag_folder(out, bag) / f'{PART_NAME}.{fmt}'


def remove_comparison(out: Path, bag: str) -> None:
    """Remove a bag's comparison row (before the bag is converted again, or when it fails)."""
    folder = _bag_folder(out, bag)
    if folder.is_dir():
        shutil.rmtree(folder)
    try:
        compare_folder(out).rmdir()  # once no bag has a row
    except OSError:
        pass  # other bags' rows are there, or it never was


def check_compare_folder(out: Path) -> None:
    """Refuse (BagError) a DIR_compare that is a file or holds other files than comparison rows."""
    folder = compare_folder(Path(out).absolute())
    if folder.is_file():
        raise BagError(f'--compare: {folder}', 'is a file; the comparison rows go in this folder')
    if folder.is_dir():
        others = [
            name
            for name in sorted(p.name for p in folder.iterdir())
            if not (name.startswith('.') or name.startswith(f'{BAG_KEY}='))
        ]
        if others:
            raise BagError(
                f'--compare: {folder}',
                f'holds other files than comparison rows ({", ".join(others[:3])}); '
                'move them or choose another --out',
            )


def _number_columns(axes: str) -> list[str]:
    names = core.euler_angle_names(axes)
    columns = ['offset_qx', 'offset_qy', 'offset_qz', 'offset_qw']
    columns += [f'offset_{name}' for name in names]
    columns += ['offset_angle', 'offset_spread']
    columns += [f'raw_angle_{stat}' for stat in STATISTICS]
    for part in ('angle', *names):
        columns += [f'residual_{part}_{stat}' for stat in STATISTICS]
    columns += [f'drift_{name}' for name in names]
    return columns


def row_schema(axes: str) -> Any:
    """Return the pyarrow schema of a comparison row."""
    import pyarrow as pa

    fields = [
        ('reference', pa.string()),
        ('estimate', pa.string()),
        ('axes', pa.string()),
        ('unit', pa.string()),
        ('pairs', pa.int64()),
        ('unpaired_reference', pa.int64()),
        ('unpaired_estimate', pa.int64()),
    ]
    fields += [(name, pa.float64()) for name in _number_columns(axes)]
    fields.append(('problem', pa.string()))
    return pa.schema(fields)


def _row(options: CompareOptions, conversion: Options, bag: Path) -> dict[str, Any]:
    """Compare one bag; return its row (numbers None and ``problem`` set when it cannot be)."""
    unit = 'deg' if conversion.degrees else 'rad'
    row: dict[str, Any] = {
        'reference': options.reference,
        'estimate': options.estimate,
        'axes': core.euler_convention(conversion.axes).name,
        'unit': unit,
    }
    try:
        result = compare_bag(
            bag,
            options.reference,
            options.estimate,
            max_gap=options.max_gap,
            interpolate=options.interpolate,
            axes=conversion.axes,
            degrees=conversion.degrees,
            normalize=conversion.normalize,
            vector_input=conversion.vector_input,
        )
    except BagError as exc:
        # an option's problem names the option; a bag's needs no path: the row is the bag's
        row['problem'] = str(exc) if exc.path.startswith('--') else exc.problem
        return row
    c = result.comparison
    row['pairs'] = c.pairs
    row['unpaired_reference'] = sum(c.unpaired['reference'].values())
    row['unpaired_estimate'] = sum(c.unpaired['estimate'].values())
    numbers = [*c.offset.quaternion.tolist(), *c.offset.euler.tolist()]
    numbers += [c.offset.angle, c.offset.spread, *c.raw]
    for part in ('angle', *c.angle_names):
        numbers += list(c.residual[part])
    numbers += [c.drift[name] for name in c.angle_names]
    row.update(zip(_number_columns(c.axes), numbers))
    return row


def update_comparison(
    out: Path,
    bag: str,
    path: Path,
    options: Optional[CompareOptions],
    conversion: Options,
    fmt: str,
) -> Optional[str]:
    """
    Write (atomically) the comparison row of one bag; nothing without --compare.

    Return a note for the bag's summary when the comparison has a problem.
    """
    if options is None:
        return None
    import pyarrow as pa

    folder = _bag_folder(out, bag)
    row = _row(options, conversion, path)
    schema = row_schema(conversion.axes)
    table = pa.Table.from_pylist([row], schema=schema)
    folder.mkdir(parents=True, exist_ok=True)
    target = AtomicFile(comparison_path(out, bag, fmt))
    try:
        stream = target.create()
        if fmt == 'csv':
            import pyarrow.csv as pa_csv

            pa_csv.write_csv(table, stream)
        else:
            import pyarrow.parquet as pq

            pq.write_table(table, stream, compression='zstd')
        target.finish()
        publish_all([target])
    except BaseException:
        target.discard()
        raise
    problem = row.get('problem')
    return f'compare: {problem}' if problem else None


def comparisons_line(out: Path) -> str:
    """Return the fleet command's line about DIR_compare: rows, and those with a problem."""
    import pyarrow.dataset as ds

    folder = compare_folder(out)
    files = sorted(str(p) for p in folder.glob('bag=*/part-0.*')) if folder.is_dir() else []
    if not files:
        return f'Comparisons: none in {folder}.'
    fmt = 'csv' if files[0].endswith('.csv') else 'parquet'
    problems = ds.dataset(files, format=fmt).to_table(columns=['problem']).column('problem')
    bad = len(problems) - problems.null_count
    return f'Comparisons: {len(files)} rows in {folder}' + (
        f', {bad} with a problem (see its problem column).' if bad else '.'
    )
