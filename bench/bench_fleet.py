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
Benchmark of Parquet/CSV output and of the fleet command (not a test; `make bench` runs it).

Ratios within one run, in alternating rounds (the order rotates every round),
medians and every round printed; each measurement is a whole process (wall
time, peak RSS), as a user runs it:

(a) one Imu bag of --messages to Parquet (`bag BAG --parquet`) against
    rosbags alone reading and deserializing it (bench_bag.py's script);
(b) the same bag to CSV (`bag BAG --csv`) against the same baseline;
(c) --bags bags of --fleet-messages each: `fleet --jobs 2` against
    `fleet --jobs 1` (the command's own worker processes), and `fleet
    --cluster` on a running 2-worker cluster (a `dask scheduler` and two
    `dask worker` processes on 127.0.0.1, started here and stopped at the end)
    against `--jobs 2`.  Peak memory per worker is what the fleet summary reports;
(d) with ``--baseline SRC`` (a source tree of another version, made with
    ``git archive COMMIT rotation_converter | tar -x -C SRC``): --small-bags
    bags of --small-messages each, `fleet` with its defaults, this version
    against that one (run from SRC through PYTHONPATH, from a scratch folder).

    python bench/bench_fleet.py --rounds 3
    python bench/bench_fleet.py --parts small --baseline /tmp/base --rounds 7
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_bag import generate, measure, OUT, ROSBAGS_ALONE  # noqa: E402

# DDS never leaves this machine (nothing here uses it, but a child might import rclpy).
os.environ.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'SHM')
os.environ.setdefault('ROS_DOMAIN_ID', '101')
PYTHON = sys.executable
DASK = str(Path(sys.executable).parent / 'dask')
START_SECONDS = 60
PEAK_PATTERN = re.compile(r'peak memory of a worker (\d+) MiB')


def _command(args: list[str]):
    return lambda: measure(args)


def _tool(*args: str) -> list[str]:
    return [PYTHON, '-m', 'rotation_converter', *args]


def measure_fleet(
    args: list[str], source: Optional[Path] = None, cwd: Optional[Path] = None
) -> tuple[float, float]:
    """(wall seconds, peak RSS MiB of a worker) of one fleet run, importing from ``source``."""
    env = dict(os.environ)
    if source is not None:
        env['PYTHONPATH'] = str(source)
    started = time.perf_counter()
    result = subprocess.run(args, capture_output=True, text=True, env=env, cwd=cwd)
    seconds = time.perf_counter() - started
    if result.returncode != 0:
        raise SystemExit(f'failed: {" ".join(args)}\n{result.stderr}')
    found = PEAK_PATTERN.search(result.stdout)
    return seconds, float(found.group(1)) if found else float('nan')


class Cluster:
    """A Dask scheduler and two single-thread workers on 127.0.0.1 (stopped by close())."""

    def __init__(self, folder: Path) -> None:
        self.processes: list[subprocess.Popen] = []
        scheduler_file = folder / 'scheduler.json'
        self._start(
            'scheduler',
            '--host',
            '127.0.0.1',
            '--port',
            '0',
            '--no-dashboard',
            '--scheduler-file',
            str(scheduler_file),
        )
        deadline = time.monotonic() + START_SECONDS
        while not scheduler_file.is_file():
            if time.monotonic() > deadline:
                raise SystemExit('the Dask scheduler did not start')
            time.sleep(0.1)
        self.address = json.loads(scheduler_file.read_text())['address']
        for name in ('w1', 'w2'):
            self._start(
                'worker',
                '--scheduler-file',
                str(scheduler_file),
                '--host',
                '127.0.0.1',
                '--nthreads',
                '1',
                '--no-nanny',
                '--no-dashboard',
                '--name',
                name,
            )
        from distributed import Client

        with Client(self.address, timeout=START_SECONDS) as client:
            client.wait_for_workers(2, timeout=START_SECONDS)

    def _start(self, *args: str) -> None:
        self.processes.append(
            subprocess.Popen([DASK, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        )

    def close(self) -> None:
        """Stop every process (terminate, then kill)."""
        for process in self.processes:
            process.terminate()
        for process in self.processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def load() -> str:
    """Return the 1, 5 and 15 minute load averages."""
    return ', '.join(f'{value:.2f}' for value in os.getloadavg())


def _rounds(cases: dict, rounds: int) -> dict[str, list[tuple[float, float]]]:
    """Run every case once per round, the order rotated each round; {case: [(seconds, MiB)]}."""
    names = list(cases)
    results: dict[str, list[tuple[float, float]]] = {name: [] for name in names}
    for index in range(rounds):
        order = names[index % len(names):] + names[: index % len(names)]
        for name in order:
            results[name].append(cases[name]())
            print(
                f'round {index + 1} {name}: {results[name][-1][0]:.2f} s',
                file=sys.stderr,
                flush=True,
            )
    return results


def _median(samples: list[tuple[float, float]]) -> float:
    return statistics.median(seconds for seconds, _mib in samples)


def _all(samples: list[tuple[float, float]]) -> str:
    return ', '.join(f'{seconds:.2f}' for seconds, _mib in samples)


def main() -> int:
    """Generate the bags (kept in bench/out), measure, print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--messages', type=int, default=1_000_000)
    parser.add_argument('--bags', type=int, default=8)
    parser.add_argument('--fleet-messages', type=int, default=150_000)
    parser.add_argument('--small-bags', type=int, default=4)
    parser.add_argument('--small-messages', type=int, default=7_500)
    parser.add_argument(
        '--baseline', type=Path, help='source tree of the version to compare (d) against'
    )
    parser.add_argument(
        '--storages', nargs='+', default=['sqlite3', 'mcap'], choices=['sqlite3', 'mcap']
    )
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument(
        '--parts',
        nargs='+',
        default=['single', 'fleet'],
        choices=['single', 'fleet', 'small'],
        help='single: (a) and (b); fleet: (c) and the cluster; small: (d), needs --baseline',
    )
    args = parser.parse_args()
    if 'small' in args.parts and args.baseline is None:
        parser.error('--parts small needs --baseline SRC')
    OUT.mkdir(exist_ok=True)
    bigs = {storage: OUT / f'fleet_imu_{storage}_{args.messages}' for storage in args.storages}
    fleet_storage = args.storages[-1]
    fleet = OUT / f'fleet_{args.bags}x{args.fleet_messages}_{fleet_storage}'
    if 'single' in args.parts:
        for storage, big in bigs.items():
            if not big.exists():
                generate(big, args.messages, storage)
    small = OUT / f'fleet_{args.small_bags}x{args.small_messages}_{fleet_storage}'
    for folder, bags, messages, part in (
        (fleet, args.bags, args.fleet_messages, 'fleet'),
        (small, args.small_bags, args.small_messages, 'small'),
    ):
        if part in args.parts and not folder.exists():
            for index in range(bags):
                generate(folder / f'robot{index % 2}' / f'drive_{index}', messages, fleet_storage)
    scratch = Path(tempfile.mkdtemp(prefix='bench_fleet_', dir=OUT))
    started_load = load()
    print(f'load before: {started_load}', file=sys.stderr)
    try:
        single_results = _single(bigs, scratch, args.rounds) if 'single' in args.parts else {}
        fleet_results = _fleet(fleet, scratch, args.rounds) if 'fleet' in args.parts else {}
        small_results = (
            _small(small, scratch, args.rounds, args.baseline.resolve())
            if 'small' in args.parts
            else {}
        )
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    print(
        f'\nPython {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average (1, 5, 15 min) '
        f'{started_load} before and {load()} after; {args.rounds} rounds, order rotated each '
        'round\n'
    )
    if single_results:
        _print_single(single_results, args.messages)
    if fleet_results:
        total = args.bags * args.fleet_messages
        print(f'\n{args.bags} bags of {args.fleet_messages:,} Imu messages ({fleet_storage}):\n')
        _print_fleet(fleet_results, total)
    if small_results:
        total = args.small_bags * args.small_messages
        print(
            f'\n{args.small_bags} bags of {args.small_messages:,} Imu messages ({fleet_storage}), '
            f'`fleet` with its defaults, baseline {args.baseline}:\n'
        )
        _print_small(small_results, total)
    return 0


def _single(bigs: dict, scratch: Path, rounds: int) -> dict:
    """Measure (a) and (b): the bag command against rosbags alone, per storage."""
    cases = {}
    for storage, big in bigs.items():
        cases[f'rosbags alone ({storage})'] = _command([PYTHON, '-c', ROSBAGS_ALONE, str(big)])
        cases[f'bag --parquet ({storage})'] = _command(
            _tool('bag', str(big), '--parquet', str(scratch / 'o.parquet'), '--quiet')
        )
        cases[f'bag --csv ({storage})'] = _command(
            _tool('bag', str(big), '--csv', str(scratch / 'o.csv'), '--quiet')
        )
    return _rounds(cases, rounds)


def _fleet(fleet: Path, scratch: Path, rounds: int) -> dict:
    """(c): --jobs 1, --jobs 2 and a running 2-worker cluster."""

    def fleet_run(*options: str):
        def run() -> tuple[float, float]:
            out = scratch / 'ds'
            shutil.rmtree(out, ignore_errors=True)
            return measure_fleet(_tool('fleet', str(fleet), '--out', str(out), *options))

        return run

    cluster = Cluster(scratch)
    try:
        cases = {
            '--jobs 1': fleet_run('--jobs', '1'),
            '--jobs 2': fleet_run('--jobs', '2'),
            '--cluster (2 workers)': fleet_run('--cluster', cluster.address),
        }
        return _rounds(cases, rounds)
    finally:
        cluster.close()


def _small(fleet: Path, scratch: Path, rounds: int, baseline: Path) -> dict:
    """(d): the defaults, this version against the source tree ``baseline``."""
    where = subprocess.run(
        [PYTHON, '-c', 'import rotation_converter; print(rotation_converter.__file__)'],
        capture_output=True, text=True, env={**os.environ, 'PYTHONPATH': str(baseline)},
        cwd=scratch, check=True,
    ).stdout.strip()
    if not where.startswith(str(baseline)):
        raise SystemExit(f'the baseline imports {where}, not {baseline}')

    def fleet_run(source: Optional[Path]):
        def run() -> tuple[float, float]:
            out = scratch / 'small_ds'
            shutil.rmtree(out, ignore_errors=True)
            return measure_fleet(_tool('fleet', str(fleet), '--out', str(out)), source, scratch)

        return run

    return _rounds({'baseline': fleet_run(baseline), 'this': fleet_run(None)}, rounds)


def _print_small(results: dict, total: int) -> None:
    _print_ratios(results, total, {'faster than the baseline': _median(results['baseline'])})
    ratios = [b[0] / t[0] for b, t in zip(results['baseline'], results['this'])]
    print(f'\nper round, baseline / this: {", ".join(f"{r:.2f}x" for r in ratios)}')


def _print_single(results: dict, messages: int) -> None:
    print(f'One bag of {messages:,} Imu messages:\n')
    print('| run | median | every round (s) | speed vs rosbags alone | peak RSS (median) |')
    print('| --- | ---: | --- | ---: | ---: |')
    for name, samples in results.items():
        storage = name.split('(')[1].rstrip(')')
        base = _median(results[f'rosbags alone ({storage})'])
        median = _median(samples)
        rss = statistics.median(mib for _s, mib in samples)
        print(
            f'| {name} | {median:.2f} s ({messages / median / 1000:.0f} k msg/s) | '
            f'{_all(samples)} | {base / median:.2f}x | {rss:.0f} MiB |'
        )


def _print_fleet(results: dict, total: int) -> None:
    references = {'speed vs --jobs 1': '--jobs 1', 'vs --jobs 2': '--jobs 2'}
    _print_ratios(results, total, {k: _median(results[v]) for k, v in references.items()})


def _print_ratios(results: dict, total: int, references: dict[str, float]) -> None:
    """Print one row per case: median, every round, the ratio to each reference, peak RSS."""
    print(f'| run | median | every round (s) | {" | ".join(references)} | peak RSS of a worker |')
    print(f'| --- | ---: | --- | {"---: | " * len(references)}---: |')
    for name, samples in results.items():
        median = _median(samples)
        rss = statistics.median(mib for _s, mib in samples)
        ratios = ' | '.join(f'{reference / median:.2f}x' for reference in references.values())
        print(
            f'| {name} | {median:.2f} s ({total / median / 1000:.1f} k msg/s) | {_all(samples)} | '
            f'{ratios} | {rss:.0f} MiB |'
        )


if __name__ == '__main__':
    sys.exit(main())
