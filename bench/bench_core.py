#!/usr/bin/env python3
"""Benchmark the conversion core against scipy and transforms3d in one run; prints ratios.

Batch: N rotations at once (default 1,000,000).  Single: one quaternion given as
a Python tuple, the node's shape of work, measured in alternating rounds so a
shift in machine load hits all three libraries alike.  Times are the best of
several repeats; only the ratios mean anything across machines.  Usage:
    python bench/bench_core.py [--batch N] [--repeat R]
"""

from __future__ import annotations

import argparse
import math
import sys
import timeit
from typing import Callable

import numpy as np
import transforms3d.euler as t3_euler
import transforms3d.quaternions as t3_quat
from scipy.spatial.transform import Rotation

import rotation_converter.core as rc

BATCH_TARGET = 3.0  # ours / scipy throughput
SINGLE_TARGET_SCIPY = 5.0  # scipy time / ours, one quat -> euler
SINGLE_TARGET_T3D = 2.0  # transforms3d time / ours, one quat -> euler


def best_seconds(function: Callable[[], object], number: int, repeat: int) -> float:
    """Best time of one call, from ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def best_interleaved(
    functions: list[Callable[[], object]], number: int, rounds: int
) -> list[float]:
    """Best time of one call of each function, measured in alternating rounds (fair under shifting load)."""
    best = [float('inf')] * len(functions)
    for _ in range(rounds):
        for index, function in enumerate(functions):
            best[index] = min(best[index], timeit.timeit(function, number=number) / number)
    return best


def inline_quat_to_euler(q: tuple) -> tuple:
    """The bare sxyz expression people paste (asin, no checks): a floor for one call, not a rival."""
    x, y, z, w = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--batch', type=int, default=1_000_000, help='rotations per batch call')
    parser.add_argument(
        '--repeat', type=int, default=5, help='repeats per measurement (best is kept)'
    )
    args = parser.parse_args()
    n, repeat = args.batch, args.repeat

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
            lambda: rc.quat_to_rotvec(q),
            lambda: Rotation.from_quat(q).as_rotvec(),
        ),
    ]
    print(
        f'numpy {np.__version__}, Python {sys.version.split()[0]}; batch of {n:,}, best of {repeat}\n'
    )
    print('| batch | ours (M/s) | scipy (M/s) | ours / scipy | target |')
    print('|---|---:|---:|---:|---|')
    ok = True
    for name, ours, scipy_call in batch_cases:
        t_ours = best_seconds(ours, 1, repeat)
        t_scipy = best_seconds(scipy_call, 1, repeat)
        ratio = t_scipy / t_ours
        ok &= ratio >= BATCH_TARGET
        print(
            f'| {name} | {n / t_ours / 1e6:.1f} | {n / t_scipy / 1e6:.1f} | {ratio:.1f}x | >= {BATCH_TARGET:g}x |'
        )

    one = tuple(q[0].tolist())
    one_wxyz = (one[3], one[0], one[1], one[2])
    one_euler = tuple(euler[0].tolist())
    one_rotvec = tuple(rc.quat_to_rotvec(one).tolist())
    calls = 5_000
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
            lambda: rc.rotvec_to_quat(one_rotvec),
            lambda: Rotation.from_rotvec(one_rotvec).as_quat(),
            lambda: t3_quat.axangle2quat(one_rotvec, math.sqrt(sum(v * v for v in one_rotvec))),
        ),
    ]
    print(
        '\n| one item (tuple) | ours (us) | scipy (us) | transforms3d (us) | scipy / ours | transforms3d / ours |'
    )
    print('|---|---:|---:|---:|---:|---:|')
    for index, (name, ours, scipy_call, t3d_call) in enumerate(single_cases):
        t_ours, t_scipy, t_t3d = best_interleaved([ours, scipy_call, t3d_call], calls, 4 * repeat)
        if index == 0:
            ok &= t_scipy / t_ours >= SINGLE_TARGET_SCIPY and t_t3d / t_ours >= SINGLE_TARGET_T3D
        print(
            f'| {name} | {t_ours * 1e6:.2f} | {t_scipy * 1e6:.2f} | {t_t3d * 1e6:.2f} '
            f'| {t_scipy / t_ours:.1f}x | {t_t3d / t_ours:.1f}x |'
        )
    t_inline = best_interleaved([lambda: inline_quat_to_euler(one)], calls, 4 * repeat)[0]
    print(
        f'\nfloor: the bare inline sxyz expression (no checks, no array) takes {t_inline * 1e6:.2f} us per call'
    )
    print(
        f'\ntargets (batch >= {BATCH_TARGET:g}x scipy; one quat -> euler >= {SINGLE_TARGET_SCIPY:g}x scipy and '
        f'>= {SINGLE_TARGET_T3D:g}x transforms3d): {"met" if ok else "NOT met"}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
