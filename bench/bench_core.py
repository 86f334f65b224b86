#!/usr/bin/env python3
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
Benchmark the conversion core against scipy and transforms3d in one run; print ratios.

Batch: N rotations at once (default 1,000,000).  Single: one quaternion given
as a Python tuple, the node's shape of work.  Every case is measured in
alternating rounds (ours, then the others, case by case, round after round)
so that a shift in machine load hits all libraries alike; each round gives
a ratio, and the tables show the median of the rounds and every round.
Within a round a time is the best of a few repeats.  Only the ratios mean
anything across machines.  Usage:
    python bench/bench_core.py [--batch N] [--rounds R]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import timeit
from typing import Callable, Sequence

import numpy as np
import rotation_converter.core as rc
from scipy.spatial.transform import Rotation
import transforms3d.euler as t3_euler
import transforms3d.quaternions as t3_quat

BATCH_MIN_RATIO = 3.0  # scipy time / ours, batch
SINGLE_MIN_RATIO_SCIPY = 5.0  # scipy time / ours, one quat -> euler
SINGLE_MIN_RATIO_T3D = 2.0  # transforms3d time / ours, one quat -> euler
BATCH_REPEATS = 3  # best of this many calls per batch measurement
SINGLE_CALLS = 5_000  # calls per single-item measurement
SINGLE_REPEATS = 3  # best of this many runs of SINGLE_CALLS


def seconds_per_call(function: Callable[[], object], number: int, repeat: int) -> float:
    """Return the best time of one call, from ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def rounds_of(
    functions: Sequence[Callable[[], object]], number: int, repeat: int, rounds: int
) -> list[list[float]]:
    """Time each function once per round, in turn, for ``rounds`` rounds: [round][function]."""
    return [[seconds_per_call(f, number, repeat) for f in functions] for _ in range(rounds)]


def inline_quat_to_euler(q: tuple) -> tuple:
    """Compute sxyz the way people paste it (asin, no checks): a floor for one call."""
    x, y, z, w = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def ratios(times: list[list[float]], other: int) -> list[float]:
    """Return per round the time of function ``other`` over ours (function 0)."""
    return [round_times[other] / round_times[0] for round_times in times]


def rounds_text(values: list[float], digits: int = 1) -> str:
    """Format every round's value."""
    return ' '.join(f'{v:.{digits}f}' for v in values)


def main() -> int:
    """Run the benchmark and print its tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--batch', type=int, default=1_000_000, help='rotations per batch call')
    parser.add_argument('--rounds', type=int, default=5, help='alternating rounds per case')
    args = parser.parse_args()
    n, rounds = args.batch, args.rounds

    rng = np.random.default_rng(0)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    euler = rc.quat_to_euler(q)
    matrix = rc.quat_to_matrix(q)

    batch_cases = [
        (
            'quat -> euler (sxyz)',
            lambda: rc.quat_to_euler(q),
            lambda: Rotation.from_quat(q).as_euler('xyz'),
        ),
        (
            'euler -> quat (sxyz)',
            lambda: rc.euler_to_quat(euler),
            lambda: Rotation.from_euler('xyz', euler).as_quat(),
        ),
        (
            'matrix -> quat',
            lambda: rc.matrix_to_quat(matrix),
            lambda: Rotation.from_matrix(matrix).as_quat(),
        ),
        (
            'quat -> rotvec',
            lambda: rc.quat_to_rotation_vector(q),
            lambda: Rotation.from_quat(q).as_rotvec(),
        ),
    ]
    print(
        f'numpy {np.__version__}, Python {sys.version.split()[0]}, core from {rc.__file__}\n'
        f'batch of {n:,}; {rounds} alternating rounds, median ratio and every round\n'
    )
    print('| batch | ours (M/s) | scipy (M/s) | scipy / ours (median) | rounds | minimum |')
    print('|---|---:|---:|---:|---|---|')
    ok = True
    for name, ours, scipy_call in batch_cases:
        times = rounds_of([ours, scipy_call], 1, BATCH_REPEATS, rounds)
        per_round = ratios(times, 1)
        median = statistics.median(per_round)
        ok &= median >= BATCH_MIN_RATIO
        t_ours = statistics.median(t[0] for t in times)
        t_scipy = statistics.median(t[1] for t in times)
        print(
            f'| {name} | {n / t_ours / 1e6:.1f} | {n / t_scipy / 1e6:.1f} | {median:.1f}x '
            f'| {rounds_text(per_round)} | >= {BATCH_MIN_RATIO:g}x |'
        )

    one = tuple(q[0].tolist())
    one_wxyz = (one[3], one[0], one[1], one[2])
    one_euler = tuple(euler[0].tolist())
    one_rotvec = tuple(rc.quat_to_rotation_vector(one).tolist())
    rotvec_angle = math.sqrt(sum(v * v for v in one_rotvec))
    single_cases = [
        (
            'quat -> euler',
            lambda: rc.quat_to_euler(one),
            lambda: Rotation.from_quat(one).as_euler('xyz'),
            lambda: t3_euler.quat2euler(one_wxyz, 'sxyz'),
        ),
        (
            'euler -> quat',
            lambda: rc.euler_to_quat(one_euler),
            lambda: Rotation.from_euler('xyz', one_euler).as_quat(),
            lambda: t3_euler.euler2quat(*one_euler, 'sxyz'),
        ),
        (
            'quat -> axis-angle',
            lambda: rc.quat_to_axis_angle(one),
            lambda: Rotation.from_quat(one).as_rotvec(),
            lambda: t3_quat.quat2axangle(one_wxyz),
        ),
        (
            'rotvec -> quat',
            lambda: rc.rotation_vector_to_quat(one_rotvec),
            lambda: Rotation.from_rotvec(one_rotvec).as_quat(),
            lambda: t3_quat.axangle2quat(one_rotvec, rotvec_angle),
        ),
    ]
    print(
        '\n| one item (tuple) | ours (us) | scipy (us) | transforms3d (us) '
        '| scipy / ours (median) | rounds | transforms3d / ours (median) | rounds |'
    )
    print('|---|---:|---:|---:|---:|---|---:|---|')
    for index, (name, ours, scipy_call, t3d_call) in enumerate(single_cases):
        times = rounds_of([ours, scipy_call, t3d_call], SINGLE_CALLS, SINGLE_REPEATS, rounds)
        scipy_ratios, t3d_ratios = ratios(times, 1), ratios(times, 2)
        scipy_median, t3d_median = statistics.median(scipy_ratios), statistics.median(t3d_ratios)
        if index == 0:
            ok &= scipy_median >= SINGLE_MIN_RATIO_SCIPY and t3d_median >= SINGLE_MIN_RATIO_T3D
        t_ours, t_scipy, t_t3d = (statistics.median(t[i] for t in times) for i in range(3))
        print(
            f'| {name} | {t_ours * 1e6:.2f} | {t_scipy * 1e6:.2f} | {t_t3d * 1e6:.2f} '
            f'| {scipy_median:.1f}x | {rounds_text(scipy_ratios)} '
            f'| {t3d_median:.1f}x | {rounds_text(t3d_ratios)} |'
        )
    spellings = [
        ('tuple of floats', one),
        ('numpy array (4,)', np.array(one)),
        ('list of ints', [0, 0, 0, 1]),
        ('numpy float32 scalars', tuple(np.array(one, dtype=np.float32))),
    ]
    times = rounds_of(
        [lambda value=value: rc.quat_to_euler(value) for _, value in spellings],
        SINGLE_CALLS,
        SINGLE_REPEATS,
        rounds,
    )
    print('\n| one quat -> euler, written as | ours (us) | rounds (us) |')
    print('|---|---:|---|')
    for index, (name, _) in enumerate(spellings):
        per_round = [t[index] * 1e6 for t in times]
        print(f'| {name} | {statistics.median(per_round):.2f} | {rounds_text(per_round, 2)} |')
    floor = rounds_of([lambda: inline_quat_to_euler(one)], SINGLE_CALLS, SINGLE_REPEATS, rounds)
    t_inline = statistics.median(t[0] for t in floor)
    print(
        '\nfloor: the bare inline sxyz expression (no checks, no array) takes '
        f'{t_inline * 1e6:.2f} us per call'
    )
    print(
        f'\nminimum ratios (batch >= {BATCH_MIN_RATIO:g}x scipy; one quat -> euler >= '
        f'{SINGLE_MIN_RATIO_SCIPY:g}x scipy and >= {SINGLE_MIN_RATIO_T3D:g}x transforms3d, '
        f'medians): {"met" if ok else "NOT met"}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
