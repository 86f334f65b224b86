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
Plot the node's RSS over time from soak_node.py --csv files (not a test).

``.venv/bin/python bench/plot_soak.py --out soak.png LABEL=FILE.csv [...]``:
one line per file, RSS in KiB above its first sample after ``--warmup``
seconds (300), against minutes; the warm-up is shaded.
"""

from __future__ import annotations

import argparse
import csv
import sys
from typing import Optional, Sequence

SECONDS_PER_MINUTE = 60.0
KIB = 1024


def read(path: str) -> tuple[list[float], list[int]]:
    """Return the times (s) and RSS values (bytes) of a soak CSV."""
    with open(path, newline='') as f:
        rows = list(csv.DictReader(f))
    return [float(r['t_s']) for r in rows], [int(r['rss_bytes']) for r in rows]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Write the plot (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('series', nargs='+', metavar='LABEL=FILE.csv')
    parser.add_argument('--out', required=True, help='the PNG to write')
    parser.add_argument('--warmup', type=float, default=300.0, help='warm-up, s (default 300)')
    options = parser.parse_args(argv)
    import matplotlib

    matplotlib.use('Agg')
    from matplotlib import pyplot

    figure, axes = pyplot.subplots(figsize=(8, 4), dpi=100)
    for item in options.series:
        label, _, path = item.partition('=')
        times, rss = read(path)
        base = next((r for t, r in zip(times, rss) if t >= options.warmup), rss[0])
        axes.plot(
            [t / SECONDS_PER_MINUTE for t in times], [(r - base) / KIB for r in rss], label=label
        )
    axes.axvspan(0, options.warmup / SECONDS_PER_MINUTE, color='0.9', label='warm-up')
    axes.set_xlabel('minutes')
    axes.set_ylabel('RSS since warm-up (KiB)')
    axes.grid(True, alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(options.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
