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
Benchmark the batch decoder: decode_packed against an older version's decode, in one process.

This is not a test.  On N serialized sensor_msgs/Imu messages (rosbags'
serializer, little endian), with one frame id for all ("uniform") or frame
ids of 10 distinct lengths and names ("varying"), it times:

* ``baseline decode(list)``: messages/batch.py of git revision --baseline-rev
  (default 8fa7277), loaded over this tree's cdr.py and layouts.py, given a
  list of bytes (what the bag tool gave it);
* ``decode_packed``: this tree's, given one buffer with offsets and lengths
  (what the storage reader hands out);
* ``decode(list)``: this tree's, given the list (it packs it first).

Rounds alternate (the order rotates every round); every round is printed,
then the medians and the ratios baseline / this tree.  Every result is
checked equal to the baseline's, bit for bit.

    python bench/bench_decode.py --messages 500000 --rounds 5
"""

from __future__ import annotations

import argparse
import importlib.util
import os
from pathlib import Path
import statistics
import subprocess
import sys
import time
from typing import Any, Callable

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
# Nothing here uses DDS; nothing started from here may reach the network.
os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ.setdefault('ROS_DOMAIN_ID', '100')
TYPE = 'sensor_msgs/msg/Imu'


def baseline_batch(revision: str) -> Any:
    """Return messages/batch.py of ``revision`` as a module of this tree's messages package."""
    source = subprocess.run(
        ['git', '-C', str(REPO), 'show', f'{revision}:rotation_converter/messages/batch.py'],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    name = 'rotation_converter.messages._baseline_batch'
    spec = importlib.util.spec_from_loader(name, loader=None)
    module = importlib.util.module_from_spec(spec)
    module.__package__ = 'rotation_converter.messages'
    sys.modules[name] = module
    exec(compile(source, f'{revision}:batch.py', 'exec'), module.__dict__)  # noqa: S102
    return module


def messages(count: int, varying: bool) -> list[bytes]:
    """Return serialized Imu messages: 4096 distinct orientations; frame ids uniform or varying."""
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    rng = np.random.default_rng(0)
    q = rng.normal(size=(4096, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    vec = t['geometry_msgs/msg/Vector3'](x=0.1, y=0.2, z=9.8)
    frames = [f'imu_{k}' + 'x' * k for k in range(10)] if varying else ['imu_link']
    distinct = []
    for k in range(4096):
        msg = t['sensor_msgs/msg/Imu'](
            header=t['std_msgs/msg/Header'](
                stamp=t['builtin_interfaces/msg/Time'](sec=k, nanosec=k * 1000),
                frame_id=frames[k % len(frames)],
            ),
            orientation=t['geometry_msgs/msg/Quaternion'](*q[k]),
            orientation_covariance=np.full(9, 0.01),
            angular_velocity=vec,
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=vec,
            linear_acceleration_covariance=np.zeros(9),
        )
        distinct.append(bytes(store.serialize_cdr(msg, TYPE)))
    return [distinct[i % 4096] for i in range(count)]


def packed(raws: list[bytes]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lengths = np.array([len(raw) for raw in raws], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    return np.frombuffer(b''.join(raws), dtype=np.uint8), offsets, lengths


def same(a: Any, b: Any) -> bool:
    return (
        a.frame_ids.tolist() == b.frame_ids.tolist()
        and np.array_equal(a.values.view(np.uint64), b.values.view(np.uint64))
        and np.array_equal(a.covariance.view(np.uint64), b.covariance.view(np.uint64))
        and np.array_equal(a.sec, b.sec)
        and np.array_equal(a.nanosec, b.nanosec)
    )


def main() -> int:
    """Run the rounds and print them, the medians and the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--messages', type=int, default=500_000)
    parser.add_argument('--rounds', type=int, default=5)
    parser.add_argument('--baseline-rev', default='8fa7277')
    args = parser.parse_args()
    from rotation_converter.messages import batch

    old = baseline_batch(args.baseline_rev)
    for label, varying in (('uniform frame ids', False), ('varying frame ids', True)):
        raws = messages(args.messages, varying)
        buffer, offsets, lengths = packed(raws)
        runs: dict[str, Callable[[], Any]] = {
            'baseline decode(list)': lambda: old.decode(raws, TYPE, covariance=True),
            'decode_packed': lambda: batch.decode_packed(
                buffer, offsets, lengths, TYPE, covariance=True
            ),
            'decode(list)': lambda: batch.decode(raws, TYPE, covariance=True),
        }
        names = list(runs)
        times: dict[str, list[float]] = {name: [] for name in names}
        reference = None
        print(f'\n{args.messages} Imu messages, {label} ({args.baseline_rev} = baseline)')
        for round_index in range(args.rounds):
            order = names[round_index % len(names):] + names[:round_index % len(names)]
            line = []
            for name in order:
                start = time.perf_counter()
                result = runs[name]()
                times[name].append(time.perf_counter() - start)
                reference = reference if reference is not None else result
                if not same(result, reference):
                    print(f'{name} gave other rows than the first run', file=sys.stderr)
                    return 1
                line.append(f'{name} {times[name][-1]:.3f} s')
            print(f'  round {round_index + 1}: ' + ', '.join(line))
        medians = {name: statistics.median(values) for name, values in times.items()}
        base = medians['baseline decode(list)']
        print('  | run | median (s) | baseline / run |')
        print('  |---|---:|---:|')
        for name in names:
            print(f'  | {name} | {medians[name]:.3f} | {base / medians[name]:.2f}x |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
