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
Benchmark of the bag and fleet commands: every ratio the checks ask, in one run (not a test).

Ratios within one run, in alternating rounds (the order rotates every round),
medians and every round printed; each measurement is a whole process (wall
time; peak RSS: ru_maxrss of the command, the largest of its process and the
children it waited for, started from a small launcher so that none of this
script's own memory is counted), as a user runs it.
Parts (--parts, default all but cluster):

single  one Imu bag of --messages (default 500,000) per storage (--storages:
        sqlite3, mcap, mcap-zstd = mcap with zstd-compressed chunks):
        `bag BAG --parquet` and `bag BAG --csv` against rosbags alone (open
        the bag, deserialize every message, keep its orientation);
rss     peak RSS of `bag BAG --parquet` and `--csv` at each of --rss-messages (default
        100,000, 1,000,000 and --messages) per storage: at most 256 MiB and
        flat in the bag's length (among the lengths of at least four of the
        tool's chunks of 65,536 messages, the largest at most 10 % above the
        smallest; a shorter bag never holds a whole chunk's working set);
        both judged on the largest peak of the rounds of each length;
fleet   --bags bags of --fleet-messages (default 8 x 150,000, mcap):
        `fleet --jobs 2` against `fleet --jobs 1`;
cluster `fleet --cluster` on a running 2-worker Dask cluster (a scheduler and
        two workers on 127.0.0.1, started here and stopped at the end)
        against --jobs 2;
small   --small-bags bags of --small-messages (default 4 x 7,500), `fleet`
        with its defaults, this version against an older one: --baseline SRC
        (a source tree), else the package of git revision --baseline-rev
        (default ab2759c) exported into a temporary folder.

Interpreters read their modules' bytecode from bench/out/pycache
(PYTHONPYCACHEPREFIX, filled once by compileall), as an installed package
has its .pyc files, unless --no-bytecode-cache (then every import compiles
its source again, as under PYTHONDONTWRITEBYTECODE without .pyc files).
The last table lists every check, its target and whether it is met.

    python bench/bench_fleet.py --rounds 3
    python bench/bench_fleet.py --parts fleet small --rounds 5
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import shutil
import statistics
import struct
import subprocess
import sys
import sysconfig
import tempfile
import time
from typing import Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_bag import (  # noqa: E402
    generate,
    generate_timed,
    measure,
    OUT,
    ROSBAGS_ALONE,
    run_measured,
    STORAGES,
)
from rotation_converter.bag.reading import CHUNK_MESSAGES  # noqa: E402

# DDS never leaves this machine (nothing here uses it, but a child might import rclpy).
os.environ.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'SHM')
os.environ.setdefault('ROS_DOMAIN_ID', '101')
PYTHON = sys.executable
DASK = str(Path(sys.executable).parent / 'dask')
START_SECONDS = 60
REPO = Path(__file__).resolve().parent.parent
PYCACHE = OUT / 'pycache'
SITE_PACKAGES = Path(sysconfig.get_paths()['purelib'])
MCAP_MAGIC = b'\x89MCAP0\r\n'
MCAP_CHUNK = 0x06  # opcode of a Chunk record
# The targets of the checks.
PARQUET_TARGETS = {'sqlite3': 4.0, 'mcap': 6.0, 'mcap-zstd': 6.0}  # x rosbags alone
CSV_TARGET = 4.0  # x rosbags alone, every storage
RSS_LIMIT_MIB = 256
RSS_FLAT = 0.10  # the largest peak at most 10 % above the smallest, among the steady lengths
# The tool reads in chunks of CHUNK_MESSAGES: a bag of fewer than a few chunks never reaches the
# working set of one, so flatness is judged among the lengths of at least this many messages.
RSS_STEADY_MESSAGES = 4 * CHUNK_MESSAGES
FLEET_TARGET = 1.7  # --jobs 2 against --jobs 1
SMALL_TARGET = 2.0  # the defaults against the baseline on the small bags


def _command(args: list[str]):
    return lambda: measure(args)


def _tool(*args: str) -> list[str]:
    return [PYTHON, '-m', 'rotation_converter', *args]


def measure_fleet(
    args: list[str], source: Optional[Path] = None, cwd: Optional[Path] = None
) -> tuple[float, float]:
    """Return (wall seconds, peak RSS MiB of the largest process) of one fleet run."""
    seconds, mib, _out = run_measured(args, source, cwd)
    return seconds, mib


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


def bytecode_cache(sources: list[Path]) -> None:
    """Have every child read bytecode from bench/out/pycache; compile ``sources`` into it once."""
    os.environ.pop('PYTHONDONTWRITEBYTECODE', None)
    os.environ['PYTHONPYCACHEPREFIX'] = str(PYCACHE)
    stamp = PYCACHE / '.compiled'
    wanted = '\n'.join(sorted(str(source) for source in sources))
    if stamp.is_file() and stamp.read_text() == wanted:
        return
    print(f'compiling bytecode into {PYCACHE} (once)', file=sys.stderr, flush=True)
    subprocess.run(
        [PYTHON, '-m', 'compileall', '-q', '-j', '0', *map(str, sources)],
        stdout=subprocess.DEVNULL,
        check=False,  # a few files of some packages do not compile (templates): no matter
    )
    stamp.write_text(wanted)


def export_revision(revision: str, folder: Path) -> None:
    """Export the package of git ``revision`` into ``folder`` (the source tree)."""
    archive = subprocess.run(
        ['git', '-C', str(REPO), 'archive', revision, 'rotation_converter'],
        check=True,
        capture_output=True,
    ).stdout
    subprocess.run(['tar', '-x', '-C', str(folder)], input=archive, check=True)


def chunk_compression(bag: Path) -> str:
    """Return the compression of the first chunk of the bag's mcap file ('' for none)."""
    data = next(bag.glob('*.mcap')).read_bytes()
    position = len(MCAP_MAGIC)
    while position < len(data):
        opcode = data[position]
        (length,) = struct.unpack_from('<Q', data, position + 1)
        body = position + 9
        if opcode == MCAP_CHUNK:
            (size,) = struct.unpack_from('<I', data, body + 28)
            return data[body + 32:body + 32 + size].decode()
        position = body + length
    raise SystemExit(f'{bag} has no chunk')


def main() -> int:
    """Generate the bags (kept in bench/out), measure, print the tables and the checks."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--messages', type=int, default=500_000)
    parser.add_argument('--rss-messages', nargs='+', type=int, default=[100_000, 1_000_000])
    parser.add_argument('--bags', type=int, default=8)
    parser.add_argument('--fleet-messages', type=int, default=150_000)
    parser.add_argument('--small-bags', type=int, default=4)
    parser.add_argument('--small-messages', type=int, default=7_500)
    parser.add_argument('--baseline', type=Path, help='source tree of the version for small')
    parser.add_argument('--baseline-rev', default='ab2759c', help='else this git revision')
    parser.add_argument('--storages', nargs='+', default=list(STORAGES), choices=STORAGES)
    parser.add_argument('--fleet-storage', default='mcap', choices=STORAGES)
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--no-bytecode-cache', action='store_true')
    parser.add_argument(
        '--parts',
        nargs='+',
        default=['single', 'rss', 'fleet', 'small'],
        choices=['single', 'rss', 'fleet', 'cluster', 'small'],
    )
    args = parser.parse_args()
    OUT.mkdir(exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix='bench_fleet_', dir=OUT))
    try:
        baseline = None
        if 'small' in args.parts and args.baseline is not None:
            baseline = args.baseline.resolve()
        elif 'small' in args.parts:
            baseline = OUT / f'baseline-{args.baseline_rev}'
            if not baseline.exists():
                baseline.mkdir()
                export_revision(args.baseline_rev, baseline)
        if not args.no_bytecode_cache:
            bytecode_cache([SITE_PACKAGES, REPO / 'rotation_converter'] + (
                [baseline / 'rotation_converter'] if baseline is not None else []
            ))
        return _measure_all(args, scratch, baseline)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _bag(messages: int, storage: str) -> Path:
    bag = OUT / f'fleet_imu_{storage}_{messages}'
    if not bag.exists():
        generate_timed(bag, messages, storage)
    if storage.startswith('mcap'):
        found = chunk_compression(bag)
        wanted = storage.partition('-')[2]
        if found != wanted:
            raise SystemExit(f'{bag} has chunks compressed {found!r}, not {wanted!r}')
    return bag


def _fleet_folder(bags: int, messages: int, storage: str) -> Path:
    folder = OUT / f'fleet_{bags}x{messages}_{storage}'
    for index in range(bags):
        bag = folder / f'robot{index % 2}' / f'drive_{index}'
        if not bag.exists():
            generate(bag, messages, storage)
    return folder


def _measure_all(args: argparse.Namespace, scratch: Path, baseline: Optional[Path]) -> int:
    parts = set(args.parts)
    bigs = {s: _bag(args.messages, s) for s in args.storages} if 'single' in parts else {}
    rss_sizes = sorted(set(args.rss_messages) | {args.messages})
    rss_bags = (
        {(s, n): _bag(n, s) for s in args.storages for n in rss_sizes} if 'rss' in parts else {}
    )
    fleet = (
        _fleet_folder(args.bags, args.fleet_messages, args.fleet_storage)
        if parts & {'fleet', 'cluster'}
        else None
    )
    small = (
        _fleet_folder(args.small_bags, args.small_messages, args.fleet_storage)
        if 'small' in parts
        else None
    )
    started_load = load()
    print(f'load before: {started_load}', file=sys.stderr)
    single_results = _single(bigs, scratch, args.rounds) if bigs else {}
    rss_results = (
        _rss(rss_bags, single_results, args.messages, scratch, args.rounds) if rss_bags else {}
    )
    fleet_results = (
        _fleet(fleet, scratch, args.rounds, 'cluster' in parts) if fleet is not None else {}
    )
    small_results = (
        _small(small, scratch, args.rounds, baseline) if small is not None else {}
    )
    print(
        f'\nPython {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average (1, 5, 15 min) '
        f'{started_load} before and {load()} after; {args.rounds} rounds, order rotated each '
        'round; bytecode '
        + ('compiled at every import' if args.no_bytecode_cache else f'cached in {PYCACHE}')
        + '\n'
    )
    checks: list[tuple[str, str, str, bool]] = []
    if single_results:
        _print_single(single_results, args.messages)
        for storage in bigs:
            alone = _median(single_results[f'rosbags alone ({storage})'])
            for job, target in (('parquet', PARQUET_TARGETS[storage]), ('csv', CSV_TARGET)):
                ratio = alone / _median(single_results[f'bag --{job} ({storage})'])
                checks.append(
                    (
                        f'bag --{job} vs rosbags alone, {storage}, {args.messages:,} messages',
                        f'{ratio:.2f}x',
                        f'>= {target}x',
                        ratio >= target,
                    )
                )
    if rss_results:
        checks += _print_rss(rss_results)
    if fleet_results:
        total = args.bags * args.fleet_messages
        print(
            f'\n{args.bags} bags of {args.fleet_messages:,} Imu messages '
            f'({args.fleet_storage}):\n'
        )
        _print_fleet(fleet_results, total)
        ratio = _median(fleet_results['--jobs 1']) / _median(fleet_results['--jobs 2'])
        checks.append(
            (
                f'fleet --jobs 2 vs --jobs 1, {args.bags} x {args.fleet_messages:,}',
                f'{ratio:.2f}x',
                f'>= {FLEET_TARGET}x',
                ratio >= FLEET_TARGET,
            )
        )
    if small_results:
        total = args.small_bags * args.small_messages
        print(
            f'\n{args.small_bags} bags of {args.small_messages:,} Imu messages '
            f'({args.fleet_storage}), `fleet` with its defaults, baseline {baseline}:\n'
        )
        _print_small(small_results, total)
        ratio = _median(small_results['baseline']) / _median(small_results['this'])
        checks.append(
            (
                f'fleet defaults vs the baseline, {args.small_bags} x {args.small_messages:,}',
                f'{ratio:.2f}x',
                f'>= {SMALL_TARGET}x',
                ratio >= SMALL_TARGET,
            )
        )
    print('\nChecks (medians of the rounds; peak RSS: the largest of them):\n')
    print('| check | measured | target | met |')
    print('| --- | ---: | ---: | --- |')
    for name, measured, target, met in checks:
        print(f'| {name} | {measured} | {target} | {"yes" if met else "NO"} |')
    return 0


def _rss(bags: dict, single: dict, messages: int, scratch: Path, rounds: int) -> dict:
    """Peak RSS of `bag --parquet` and `--csv` per (storage, size); reuses the single part's."""
    cases = {}
    for (storage, size), bag in bags.items():
        for output, file in (('--parquet', 'r.parquet'), ('--csv', 'r.csv')):
            name = f'bag {output} ({storage})'
            if size == messages and name in single:
                continue
            cases[f'{name} {size}'] = _command(
                _tool('bag', str(bag), output, str(scratch / file), '--quiet')
            )
    results = _rounds(cases, rounds) if cases else {}
    for (storage, size) in bags:
        for output in ('--parquet', '--csv'):
            name = f'bag {output} ({storage})'
            if size == messages and name in single:
                results[f'{name} {size}'] = single[name]
    return {key: results[key] for key in sorted(results, key=_rss_order)}


def _rss_order(key: str) -> tuple[str, int]:
    name, size = key.rsplit(' ', 1)
    return name, int(size)


def _print_rss(results: dict) -> list[tuple[str, str, str, bool]]:
    print('\nPeak RSS of `bag BAG --parquet` and `--csv` (ru_maxrss of the child):\n')
    # The checks take the largest peak of the rounds: a peak is a worst case, and whether two
    # chunks' buffers meet at one moment varies from run to run (the medians jump by 20 MiB).
    print('| run | messages | peak RSS, every round (MiB) | median | largest |')
    print('| --- | ---: | --- | ---: | ---: |')
    by_storage: dict[str, list[tuple[int, float]]] = {}
    for key, samples in results.items():
        name, size = key.rsplit(' ', 1)
        peaks = [mib for _s, mib in samples]
        median = statistics.median(peaks)
        by_storage.setdefault(name, []).append((int(size), max(peaks)))
        every = ', '.join(f'{mib:.0f}' for mib in peaks)
        print(f'| {name} | {int(size):,} | {every} | {median:.0f} MiB | {max(peaks):.0f} MiB |')
    checks = []
    for name, points in by_storage.items():
        largest = max(mib for _n, mib in points)
        sizes = '/'.join(f'{n // 1000}k' for n, _m in points)
        checks.append(
            (f'peak RSS {name}, {sizes}', f'{largest:.0f} MiB', f'<= {RSS_LIMIT_MIB} MiB',
             largest <= RSS_LIMIT_MIB)
        )
        steady = [(n, mib) for n, mib in points if n >= RSS_STEADY_MESSAGES]
        if len(steady) < 2:
            continue
        growth = max(m for _n, m in steady) / min(m for _n, m in steady) - 1
        lengths = '/'.join(f'{n // 1000}k' for n, _m in steady)
        checks.append(
            (f'peak RSS {name} flat in the length ({lengths})', f'+{100 * growth:.0f} %',
             f'<= +{100 * RSS_FLAT:.0f} %', growth <= RSS_FLAT)
        )
    return checks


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


def _fleet(fleet: Path, scratch: Path, rounds: int, cluster: bool) -> dict:
    """--jobs 1 and --jobs 2; with ``cluster``, a running 2-worker Dask cluster too."""

    def fleet_run(*options: str):
        def run() -> tuple[float, float]:
            out = scratch / 'ds'
            shutil.rmtree(out, ignore_errors=True)
            return measure_fleet(_tool('fleet', str(fleet), '--out', str(out), *options))

        return run

    cases = {'--jobs 1': fleet_run('--jobs', '1'), '--jobs 2': fleet_run('--jobs', '2')}
    if not cluster:
        return _rounds(cases, rounds)
    running = Cluster(scratch)
    try:
        cases['--cluster (2 workers)'] = fleet_run('--cluster', running.address)
        return _rounds(cases, rounds)
    finally:
        running.close()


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
    columns = ' | '.join(references)
    print(f'| run | median | every round (s) | {columns} | peak RSS of a process of the run |')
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
