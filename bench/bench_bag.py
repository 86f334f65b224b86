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
Benchmark the bag tool against rosbags alone, on generated Imu bags.

This is not a test; `make bench` runs it.

For each size and storage: (a) rosbags reads and deserializes every message,
(b) `rotation_converter bag BAG --csv FILE` converts the same bag.  Each runs
in its own process; wall time and peak RSS (os.wait4: the largest of the
process and the children it waited for) are measured.  Prints a markdown table.

    python bench/bench_bag.py --sizes 1000000 5000000 --storages sqlite3 mcap

With ``--baseline SRC`` (a source tree of another version, e.g. made with
``git archive COMMIT rotation_converter | tar -x -C SRC``), it instead times
this version against that one on the same bags, for --csv and for --out-bag,
in alternating rounds (the order swaps every round), and prints every round,
the medians and their ratio:

    python bench/bench_bag.py --baseline /tmp/base --sizes 1000000 --rounds 5
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from typing import Optional

import numpy as np
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

OUT = Path(__file__).resolve().parent / 'out'
# The bag tool needs no DDS, but nothing started from here may reach the network.
os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ.setdefault('ROS_DOMAIN_ID', '100')
DISTINCT_MESSAGES = 4096
STORAGES = ('sqlite3', 'mcap', 'mcap-zstd')  # mcap-zstd: mcap with zstd-compressed chunks
RATE_HZ = 200
BASE_SEC = 1_700_000_000
# (a): what a throw-away script with rosbags does, minus the math: open the bag, deserialize
# every message, keep its orientation.
ROSBAGS_ALONE = """
import sys
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
store = get_typestore(Stores.ROS2_JAZZY)
orientations = []
with Reader(sys.argv[1]) as reader:
    for connection, timestamp, data in reader.messages():
        q = store.deserialize_cdr(data, connection.msgtype).orientation
        orientations.append((q.x, q.y, q.z, q.w))
"""


def generate(path: Path, messages: int, storage: str) -> None:
    """
    Write an Imu bag at RATE_HZ with random orientations and a true header stamp per message.

    ``storage``: 'sqlite3', 'mcap', or 'mcap-zstd' (mcap with zstd-compressed
    chunks, rosbag2's storage compression mode).
    """
    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    rng = np.random.default_rng(0)
    q = rng.normal(size=(DISTINCT_MESSAGES, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    zero9 = np.zeros(9)
    vec = t['geometry_msgs/msg/Vector3'](x=0.1, y=0.2, z=9.8)
    templates = [
        bytes(
            store.serialize_cdr(
                t['sensor_msgs/msg/Imu'](
                    header=t['std_msgs/msg/Header'](
                        stamp=t['builtin_interfaces/msg/Time'](sec=0, nanosec=0),
                        frame_id='imu_link',
                    ),
                    orientation=t['geometry_msgs/msg/Quaternion'](x=x, y=y, z=z, w=w),
                    orientation_covariance=zero9,
                    angular_velocity=vec,
                    angular_velocity_covariance=zero9,
                    linear_acceleration=vec,
                    linear_acceleration_covariance=zero9,
                ),
                'sensor_msgs/msg/Imu',
            )
        )
        for x, y, z, w in q.tolist()
    ]
    period_ns = 1_000_000_000 // RATE_HZ
    stamp = struct.Struct('<iI')
    plugin, _, chunks = storage.partition('-')
    writer = Writer(path, version=9, storage_plugin=StoragePlugin[plugin.upper()])
    if chunks:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat[chunks.upper()])
    with writer:
        conn = writer.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=store)
        for i in range(messages):
            ns = BASE_SEC * 1_000_000_000 + i * period_ns
            raw = bytearray(templates[i % DISTINCT_MESSAGES])
            stamp.pack_into(raw, 4, ns // 1_000_000_000, ns % 1_000_000_000)
            writer.write(conn, ns + 150_000, bytes(raw))


def generate_timed(path: Path, messages: int, storage: str) -> None:
    """Generate the bag (see generate) and say on stderr how long it took."""
    started = time.perf_counter()
    generate(path, messages, storage)
    print(
        f'generated {path.name} ({messages} messages) in {time.perf_counter() - started:.1f} s',
        file=sys.stderr,
        flush=True,
    )


# Runs the command given in argv[2:] as its child and writes that child's peak RSS (KiB) to
# argv[1].  A child's ru_maxrss starts at the RSS of the process that started it (Linux keeps the
# high-water mark across exec), so the command is started from this small interpreter and not
# from the benchmark, whose own memory would be counted.
LAUNCHER = """
import os, sys
pid = os.fork()
if pid == 0:
    try:
        os.execv(sys.argv[2], sys.argv[2:])
    finally:
        os._exit(127)
_pid, status, usage = os.wait4(pid, 0)
with open(sys.argv[1], 'w') as out:
    out.write(str(usage.ru_maxrss))
sys.exit(os.waitstatus_to_exitcode(status))
"""


def run_measured(
    args: list[str],
    source: Optional[Path] = None,
    cwd: Optional[Path] = None,
    capture: bool = False,
) -> tuple[float, float, str]:
    """
    Return (wall seconds, peak RSS MiB, stdout if ``capture``) of one command.

    It imports from ``source`` (first on PYTHONPATH) and runs in ``cwd``.  The
    peak RSS is the largest of the command's process and the children it
    waited for.  A command that fails ends the benchmark with its stderr.
    """
    env = dict(os.environ)
    if source is not None:
        env['PYTHONPATH'] = os.pathsep.join(filter(None, [str(source), env.get('PYTHONPATH')]))
    with tempfile.NamedTemporaryFile('r', suffix='.maxrss') as peak:
        started = time.perf_counter()
        result = subprocess.run(
            [sys.executable, '-c', LAUNCHER, peak.name, *args],
            env=env,
            cwd=cwd,
            stdout=subprocess.PIPE if capture else subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        seconds = time.perf_counter() - started
        if result.returncode != 0:
            raise SystemExit(f'failed: {" ".join(args)}\n{result.stderr}')
        kib = int(peak.read() or 0)
    return seconds, kib / 1024, result.stdout or ''


def measure(args: list[str], source: Optional[Path] = None) -> tuple[float, float]:
    """Return (wall seconds, peak RSS MiB) of one command (see run_measured)."""
    seconds, mib, _out = run_measured(args, source)
    return seconds, mib


def _tool(bag: Path, job: str, out: Path) -> list[str]:
    """Return the command line of one job: 'csv' or 'out-bag'."""
    return [
        sys.executable,
        '-m',
        'rotation_converter',
        'bag',
        str(bag),
        f'--{job}',
        str(out),
        '--quiet',
    ]


def _remove(path: Path) -> None:
    if path.is_dir():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)


def compare(baseline: Path, sizes: list[int], storages: list[str], rounds: int, keep: bool) -> int:
    """Time this version against ``baseline`` in alternating rounds: each round, medians, ratio."""
    print(f'Python {sys.version.split()[0]}, {os.cpu_count()} CPUs; baseline {baseline}\n')
    print('| storage | messages | job | round | baseline | this | this / baseline |')
    print('| --- | ---: | --- | ---: | ---: | ---: | ---: |')
    summary = []
    for storage in storages:
        for size in sizes:
            bag = OUT / f'imu_{storage}_{size}'
            shutil.rmtree(bag, ignore_errors=True)
            generate(bag, size, storage)
            for job in ('csv', 'out-bag'):
                out = OUT / f'imu_{storage}_{size}.{job}'
                times: dict[str, list[float]] = {'baseline': [], 'this': []}
                for number in range(rounds):
                    order = ('baseline', 'this') if number % 2 == 0 else ('this', 'baseline')
                    for which in order:
                        _remove(out)
                        seconds, _rss = measure(
                            _tool(bag, job, out), baseline if which == 'baseline' else None
                        )
                        times[which].append(seconds)
                    a, b = times['baseline'][-1], times['this'][-1]
                    print(
                        f'| {storage} | {size:,} | {job} | {number + 1} | {a:.2f} s | {b:.2f} s '
                        f'| {b / a:.3f} |',
                        flush=True,
                    )
                _remove(out)
                a, b = statistics.median(times['baseline']), statistics.median(times['this'])
                summary.append((storage, size, job, a, b))
            if not keep:
                shutil.rmtree(bag, ignore_errors=True)
    print('\n| storage | messages | job | median baseline | median this | this / baseline |')
    print('| --- | ---: | --- | ---: | ---: | ---: |')
    for storage, size, job, a, b in summary:
        print(f'| {storage} | {size:,} | {job} | {a:.2f} s | {b:.2f} s | {b / a:.3f} |')
    return 0


def main() -> int:
    """Generate, measure, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--sizes', nargs='+', type=int, default=[1_000_000, 5_000_000])
    parser.add_argument(
        '--storages', nargs='+', default=['sqlite3', 'mcap'], choices=STORAGES
    )
    parser.add_argument('--keep', action='store_true', help='keep the generated bags in bench/out')
    parser.add_argument(
        '--baseline',
        type=Path,
        metavar='SRC',
        help='compare with the rotation_converter package in this source tree instead',
    )
    parser.add_argument('--rounds', type=int, default=3, help='rounds of --baseline (default 3)')
    args = parser.parse_args()
    OUT.mkdir(exist_ok=True)
    if args.baseline is not None:
        return compare(args.baseline.resolve(), args.sizes, args.storages, args.rounds, args.keep)
    rows = []
    for storage in args.storages:
        for size in args.sizes:
            bag = OUT / f'imu_{storage}_{size}'
            csv = OUT / f'imu_{storage}_{size}.csv'
            shutil.rmtree(bag, ignore_errors=True)
            generate_timed(bag, size, storage)
            alone = measure([sys.executable, '-c', ROSBAGS_ALONE, str(bag)])
            ours = measure(
                [
                    sys.executable,
                    '-m',
                    'rotation_converter',
                    'bag',
                    str(bag),
                    '--csv',
                    str(csv),
                    '--quiet',
                ]
            )
            rows.append((storage, size, alone, ours))
            print(
                f'{storage} {size}: rosbags {alone[0]:.1f} s, bag tool {ours[0]:.1f} s',
                file=sys.stderr,
                flush=True,
            )
            if not args.keep:
                shutil.rmtree(bag, ignore_errors=True)
                csv.unlink(missing_ok=True)
    print(
        f'\nPython {sys.version.split()[0]}, {os.cpu_count()} CPUs; Imu messages of {324} bytes\n'
    )
    print(
        '| storage | messages | (a) rosbags read + deserialize | (b) bag tool to CSV '
        '| (b) / (a) speed | peak RSS (a) | peak RSS (b) |'
    )
    print('| --- | ---: | ---: | ---: | ---: | ---: | ---: |')
    for storage, size, (a_s, a_mb), (b_s, b_mb) in rows:
        print(
            f'| {storage} | {size:,} | {a_s:.1f} s ({size / a_s / 1000:.0f} k/s) '
            f'| {b_s:.1f} s ({size / b_s / 1000:.0f} k/s) '
            f'| {a_s / b_s:.1f}x | {a_mb:.0f} MiB | {b_mb:.0f} MiB |'
        )
    return 0


if __name__ == '__main__':
    sys.exit(main())
