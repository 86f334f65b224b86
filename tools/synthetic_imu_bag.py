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

r"""
Write a synthetic recorded IMU bag whose orientation covariance shows a growing yaw uncertainty.

A vehicle weaving left and right (yaw +-60 degrees over a minute, small roll
and pitch), as an attitude filter without a magnetometer reports it: roll and
pitch are held by gravity (0.3 degrees), yaw drifts (its standard deviation
grows from 1 degree with the square root of time) until a heading fix every
20 s resets it; for 3 s the filter has no estimate (orientation_covariance[0]
= -1).  The covariance is diagonal about the fixed axes, in rad^2, as ROS
defines it.  Rotation math goes through the core.

    python tools/synthetic_imu_bag.py bench/out/imu_yaw_uncertainty
    python -m rotation_converter bag bench/out/imu_yaw_uncertainty --covariance --degrees \
        --plot docs/imu_yaw_uncertainty.png
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore, Stores
from rotation_converter import core

TOPIC = '/imu'
IMU_TYPE = 'sensor_msgs/msg/Imu'
FRAME_ID = 'imu_link'
RATE_HZ = 50
DEFAULT_SECONDS = 60.0
BASE_SEC = 1_700_000_000
NANOSECONDS_PER_SECOND = 1_000_000_000
GRAVITY = 9.81  # m/s^2
YAW_AMPLITUDE_DEG = 60.0
YAW_PERIOD_S = 40.0
ROLL_AMPLITUDE_DEG, ROLL_PERIOD_S = 3.0, 7.0
PITCH_AMPLITUDE_DEG, PITCH_PERIOD_S = 2.0, 11.0
LEVEL_STD_DEG = 0.3  # roll and pitch: held by gravity
YAW_STD_AFTER_FIX_DEG = 1.0
YAW_STD_GROWTH_DEG2_PER_S = 5.0  # variance growth of integrated gyro heading
HEADING_FIX_PERIOD_S = 20.0
NO_ESTIMATE_S = (44.0, 47.0)  # orientation_covariance[0] = -1 ("no estimate") in this window
NO_ESTIMATE_MARKER = -1.0


def attitude(t: np.ndarray) -> np.ndarray:
    """(N, 3) sxyz roll, pitch, yaw in radians at times t (seconds)."""
    roll = ROLL_AMPLITUDE_DEG * np.sin(2 * math.pi * t / ROLL_PERIOD_S)
    pitch = PITCH_AMPLITUDE_DEG * np.sin(2 * math.pi * t / PITCH_PERIOD_S)
    yaw = YAW_AMPLITUDE_DEG * np.sin(2 * math.pi * t / YAW_PERIOD_S)
    return np.radians(np.column_stack((roll, pitch, yaw)))


def covariances(t: np.ndarray) -> np.ndarray:
    """
    Return (N, 9) orientation covariances at times t (rad^2, row-major, fixed axes).

    Inside NO_ESTIMATE_S the first element is the 'no estimate' marker and the rest are zero.
    """
    since_fix = np.mod(t, HEADING_FIX_PERIOD_S)
    yaw_var = math.radians(1.0) ** 2 * (
        YAW_STD_AFTER_FIX_DEG**2 + YAW_STD_GROWTH_DEG2_PER_S * since_fix
    )
    level_var = math.radians(LEVEL_STD_DEG) ** 2
    cov = np.zeros((len(t), 3, 3))
    cov[:, 0, 0] = level_var
    cov[:, 1, 1] = level_var
    cov[:, 2, 2] = yaw_var
    flat = cov.reshape(len(t), 9)
    gap = (t >= NO_ESTIMATE_S[0]) & (t < NO_ESTIMATE_S[1])
    flat[gap] = 0.0
    flat[gap, 0] = NO_ESTIMATE_MARKER
    return flat


def write(path: Path, seconds: float) -> int:
    """Write the bag (sqlite3) and return how many messages it holds."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    t = np.arange(0.0, seconds, 1.0 / RATE_HZ)
    quats = core.euler_to_quat(attitude(t))
    covs = covariances(t)
    zero9 = np.zeros(9)
    stamps = BASE_SEC * NANOSECONDS_PER_SECOND + np.round(t * NANOSECONDS_PER_SECOND).astype(
        np.int64
    )
    with Writer(path, version=9) as writer:
        conn = writer.add_connection(TOPIC, IMU_TYPE, typestore=store)
        for stamp, (x, y, z, w), cov in zip(stamps.tolist(), quats.tolist(), covs):
            sec, nanosec = divmod(stamp, NANOSECONDS_PER_SECOND)
            msg = types[IMU_TYPE](
                header=types['std_msgs/msg/Header'](
                    stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec),
                    frame_id=FRAME_ID,
                ),
                orientation=types['geometry_msgs/msg/Quaternion'](x=x, y=y, z=z, w=w),
                orientation_covariance=cov,
                angular_velocity=types['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0),
                angular_velocity_covariance=zero9,
                linear_acceleration=types['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=GRAVITY),
                linear_acceleration_covariance=zero9,
            )
            writer.write(conn, stamp, bytes(store.serialize_cdr(msg, IMU_TYPE)))
    return len(t)


def main() -> None:
    """Command line: the output bag folder (must not exist) and the duration."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('output', type=Path, help='bag folder to create')
    parser.add_argument(
        '--seconds', type=float, default=DEFAULT_SECONDS, help='recording length (default 60)'
    )
    args = parser.parse_args()
    count = write(args.output, args.seconds)
    print(f'wrote {count} {IMU_TYPE} messages on {TOPIC} to {args.output}')


if __name__ == '__main__':
    main()
