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
Benchmark the storage reader against rosbags' raw reader: the floor of reading a bag.

This is not a test. On generated Imu bags (sqlite3, mcap, mcap with zstd chunks), in alternating
rounds (the order swaps every round), times (a) rosbags' ``Reader.messages()`` over every
message (raw bytes, nothing deserialized) and (b) ``open_bag`` plus every batch of the storage
reader; prints every round, the medians of wall and CPU time (CPU time is steadier on a
shared machine) and their ratios.

    python bench/bench_storage.py --messages 500000 --rounds 5
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import statistics
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench_bag import generate, OUT  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rotation_converter.storage import open_bag  # noqa: E402

# Nothing here uses DDS; nothing started from here may reach the network.
os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ.setdefault('ROS_DOMAIN_ID', '100')
# The storages bench_bag.generate writes: 'mcap-zstd' is mcap with zstd-compressed chunks.
KINDS = ('sqlite3', 'mcap', 'mcap-zstd')


def rosbags_alone(bag: Path) -> int:
    count = 0
    with Reader(bag) as reader:
        for _connection, _timestamp, data in reader.messages():
            count += len(data) > 0
    return count


def storage_reader(bag: Path) -> int:
    count = 0
    with open_bag([bag]) as storage:
        for batch in storage.batches([c.id for c in storage.channels]):
            count += len(batch)
    return count


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--messages', type=int, default=500_000)
    parser.add_argument('--rounds', type=int, default=5)
    parser.add_argument('--kinds', nargs='+', default=list(KINDS), choices=list(KINDS))
    args = parser.parse_args()
    print('| bag | rosbags Reader.messages() s | open_bag + batches s | ratio | '
          'CPU s rosbags | CPU s storage | CPU ratio |')
    print('| --- | --- | --- | --- | --- | --- | --- |')
    rows = []
    for kind in args.kinds:
        bag = OUT / f'storage_{kind}_{args.messages}'
        if not (bag / 'metadata.yaml').exists():
            generate(bag, args.messages, kind)
        times: dict[str, list[float]] = {'rosbags': [], 'storage': []}
        cpu: dict[str, list[float]] = {'rosbags': [], 'storage': []}
        jobs = [('rosbags', rosbags_alone), ('storage', storage_reader)]
        for number in range(args.rounds):
            order = jobs if number % 2 == 0 else jobs[::-1]
            for name, job in order:
                started, cpu_started = time.perf_counter(), time.process_time()
                count = job(bag)
                times[name].append(time.perf_counter() - started)
                cpu[name].append(time.process_time() - cpu_started)
                assert count == args.messages, (name, count)
            print(f'  {kind} round {number + 1}: rosbags {times["rosbags"][-1]:.3f} s '
                  f'(CPU {cpu["rosbags"][-1]:.3f} s), storage {times["storage"][-1]:.3f} s '
                  f'(CPU {cpu["storage"][-1]:.3f} s)', file=sys.stderr)
        a, b = statistics.median(times['rosbags']), statistics.median(times['storage'])
        c, d = statistics.median(cpu['rosbags']), statistics.median(cpu['storage'])
        rows.append(f'| {kind} {args.messages} | {a:.3f} | {b:.3f} | {a / b:.1f}x | {c:.3f} | '
                    f'{d:.3f} | {c / d:.1f}x |')
        print(rows[-1])
    return 0


if __name__ == '__main__':
    sys.exit(main())
