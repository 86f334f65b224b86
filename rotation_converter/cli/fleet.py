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
``rotation_converter fleet SOURCE... --out DIR``: a fleet's bags to one Hive dataset.

Exit status: 0 when every bag converted (or was complete already), 1 when
any bag failed (each is listed in the summary with its reason), 2 for a
usage error (one line on stderr, nothing written), 130 / 143 on Ctrl-C /
SIGTERM (what finished stays; a rerun goes on from there).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
import sys
from typing import Any, Optional, Sequence
import warnings

from .bag import add_conversion_arguments, conversion_options
from .common import error_text, EXIT_FAILED, EXIT_OK, fail, OneLineParser, run_until_stopped
from .progress import FleetProgress
from ..files.errors import BagError
from ..fleet import ClusterSecurityWarning, convert_fleet, FleetOptions, FORMATS, tls_security
from ..fleet.compare import add_compare_arguments, compare_options, comparisons_line

__all__ = ['build_parser', 'main']

PROG = 'rotation_converter fleet'
TLS_OPTIONS = {
    '--tls-ca-file': "the CA that signed the scheduler's certificate",
    '--tls-cert': "this client's certificate",
    '--tls-key': "this client's private key",
}


def build_parser() -> OneLineParser:
    """Build the options: the dataset, the engine, and the bag command's conversion options."""
    parser = OneLineParser(
        prog=PROG,
        description='Convert the orientations of many recordings (ROS 2 sqlite3/mcap, ROS 1 bags) '
        'into one Hive-partitioned Parquet or CSV dataset, DIR/topic=<topic>/bag=<bag>/part-0.*, '
        'one task per bag on every core here or on a Dask cluster. Reruns skip finished bags.',
        epilog='Each SOURCE is a bag (a folder with metadata.yaml, a .db3, .mcap or ROS 1 .bag '
        'file) or a folder searched for bags. See docs/fleet.md.',
    )
    parser.add_argument('sources', nargs='+', metavar='SOURCE', help='bag, or folder of bags')
    parser.add_argument('--out', required=True, metavar='DIR', help='dataset folder')
    parser.add_argument(
        '--format', default='parquet', choices=FORMATS, help='partition files (default: parquet)'
    )
    parser.add_argument(
        '--jobs',
        type=int,
        metavar='N',
        help=f'worker processes on this machine (default: the cores, {os.cpu_count()})',
    )
    parser.add_argument(
        '--cluster',
        metavar='ADDRESS',
        help='send the tasks to this Dask scheduler (e.g. tls://10.0.0.5:8786) instead; its '
        'workers must see the bags and DIR at the same paths',
    )
    for option, what in TLS_OPTIONS.items():
        parser.add_argument(option, metavar='FILE', help=f'{what} (PEM), for a tls:// --cluster')
    parser.add_argument(
        '--force', action='store_true', help='convert every bag again, also finished ones'
    )
    parser.add_argument('--quiet', action='store_true', help='no summary (failures still listed)')
    add_conversion_arguments(parser)
    add_compare_arguments(parser)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``rotation_converter fleet``."""
    args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
    if args.jobs is not None and args.cluster is not None:
        return fail(PROG, 'give --jobs or --cluster, not both')
    tls_files = (args.tls_ca_file, args.tls_cert, args.tls_key)
    if args.cluster is None and any(tls_files):
        return fail(PROG, 'the --tls-* options need --cluster tls://...')
    try:
        compare = compare_options(args)
    except BagError as exc:
        return fail(PROG, error_text(exc))
    options = FleetOptions(
        conversion=conversion_options(args),
        topics=tuple(args.topics) if args.topics else None,
        fields=tuple(args.field) if args.field else None,
        file_format=args.format,
        compare=compare,
    )
    # Dask's own log lines (a worker lost, a task retried) would bury the summary.
    logging.getLogger('distributed').setLevel(logging.ERROR)
    progress = FleetProgress(sys.stderr)

    def run() -> Any:
        security = tls_security(*tls_files) if any(tls_files) else None
        return convert_fleet(
            args.sources,
            args.out,
            options,
            jobs=args.jobs,
            cluster=args.cluster,
            security=security,
            force=args.force,
            progress=progress,
        )

    with warnings.catch_warnings():
        warnings.simplefilter('always', ClusterSecurityWarning)
        warnings.showwarning = _one_line_warning
        summary, status = run_until_stopped(
            PROG, run, progress, 'finished bags are kept, a rerun goes on'
        )
    if summary is None:
        return status
    progress.finish()
    for bag in summary.converted:
        if bag.truncated:
            print(f'{PROG}: {bag.name}: {bag.truncated}', file=sys.stderr)
    if args.quiet:
        for bag in summary.failed:
            print(f'{PROG}: failed: {bag.name} ({bag.path}): {bag.reason}', file=sys.stderr)
    else:
        print(summary.paragraph())
        if compare is not None:
            print(comparisons_line(Path(summary.out)))
    return EXIT_FAILED if summary.failed else EXIT_OK


def _one_line_warning(message: Any, category: Any, *_args: Any, **_kwargs: Any) -> None:
    print(f'{PROG}: warning: {message}', file=sys.stderr)
