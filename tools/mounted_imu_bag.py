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
Write a synthetic bag of two orientation sources: 30 Hz odometry and a mis-mounted 200 Hz IMU.

A vehicle weaving left and right (yaw +-60 degrees, roll and pitch of a
few degrees) publishes its true orientation on /odom (nav_msgs/Odometry,
30 Hz).  Its IMU (/imu, sensor_msgs/Imu, 200 Hz, stamps offset by 2.5 ms) is
mounted turned: R_imu = R_drift R_noise R_odom R_mount, R_mount = Rz(-90 deg)
Rx(180 deg) (upside down, turned a quarter to the right), with a random
world-frame noise of 0.02 degrees per axis and a yaw drifting by 0.5 degrees
per minute.  The IMU claims an orientation covariance of (0.02 deg)^2 per
axis, the odometry (1e-4 deg)^2: honest without the drift.  Rotation math
goes through the core.

    python tools/mounted_imu_bag.py bench/out/mounted_imu
    python -m rotation_converter compare bench/out/mounted_imu --reference /odom \
        --estimate /imu --interpolate --max-gap 0.05 --degrees --plot docs/compare.png
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore, Stores
from rotation_converter import core

ODOM_TOPIC, IMU_TOPIC = '/odom', '/imu'
ODOM_TYPE, IMU_TYPE = 'nav_msgs/msg/Odometry', 'sensor_msgs/msg/Imu'
ODOM_HZ, IMU_HZ = 30.0, 200.0
IMU_DELAY_S = 0.0025  # the IMU's stamps fall between the odometry's
DEFAULT_SECONDS = 120.0
DEFAULT_NOISE_DEG = 0.02
DEFAULT_DRIFT_DEG_PER_MIN = 0.5
MOUNT_SXYZ_DEG = (180.0, 0.0, -90.0)  # roll, pitch, yaw: Rz(-90) Rx(180)
ODOM_STD_DEG = 1e-4
BASE_SEC = 1_700_000_000
NANOSECONDS_PER_SECOND = 1_000_000_000
GRAVITY = 9.81  # m/s^2
SEED = 18


def attitude(t: np.ndarray) -> np.ndarray:
    """Return the vehicle's true (N, 4) quaternions at times t (s): a weave, slightly rolling."""
    roll = 3.0 * np.sin(2 * math.pi * t / 7.0)
    pitch = 2.0 * np.sin(2 * math.pi * t / 11.0)
    yaw = 60.0 * np.sin(2 * math.pi * t / 40.0)
    return core.euler_to_quat(np.column_stack((roll, pitch, yaw)), degrees=True)


def imu_orientation(
    t: np.ndarray,
    noise_deg: float,
    drift_deg_per_min: float,
    mount_deg: tuple[float, float, float] = MOUNT_SXYZ_DEG,
    seed: int = SEED,
) -> np.ndarray:
    """Return the IMU's (N, 4) quaternions: R_drift R_noise R_true R_mount."""
    rng = np.random.default_rng(seed)
    mount = core.euler_to_quat(mount_deg, degrees=True)
    noise = core.rotation_vector_to_quat(
        rng.standard_normal((len(t), 3)) * noise_deg, degrees=True
    )
    zeros = np.zeros(len(t))
    drift = core.euler_to_quat(
        np.column_stack((zeros, zeros, drift_deg_per_min * t / 60.0)), degrees=True
    )
    world_error = core.quat_multiply(drift, noise)
    return core.quat_canonical(
        core.quat_multiply(core.quat_multiply(world_error, attitude(t)), mount), normalize=True
    )


def _stamps(t: np.ndarray) -> list[int]:
    offsets = np.round(t * NANOSECONDS_PER_SECOND).astype(np.int64)  # exact: int64, not float
    return (BASE_SEC * NANOSECONDS_PER_SECOND + offsets).tolist()


def write(
    path: Path,
    seconds: float = DEFAULT_SECONDS,
    noise_deg: float = DEFAULT_NOISE_DEG,
    drift_deg_per_min: float = DEFAULT_DRIFT_DEG_PER_MIN,
    mount_deg: tuple[float, float, float] = MOUNT_SXYZ_DEG,
) -> tuple[int, int]:
    """Write the bag (sqlite3); return the numbers of odometry and IMU messages."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    t_odom = np.arange(0.0, seconds, 1.0 / ODOM_HZ)
    t_imu = np.arange(IMU_DELAY_S, seconds, 1.0 / IMU_HZ)
    q_odom = attitude(t_odom)
    q_imu = imu_orientation(t_imu, noise_deg, drift_deg_per_min, mount_deg)
    imu_var = math.radians(noise_deg) ** 2
    odom_var = math.radians(ODOM_STD_DEG) ** 2
    imu_cov = [imu_var, 0.0, 0.0, 0.0, imu_var, 0.0, 0.0, 0.0, imu_var]
    pose_cov = np.zeros(36)
    pose_cov[[0, 7, 14]] = 0.01  # x, y, z in m^2
    pose_cov[[21, 28, 35]] = odom_var
    zero9 = np.zeros(9)
    messages = []

    def header(stamp: int, frame: str):
        sec, nanosec = divmod(stamp, NANOSECONDS_PER_SECOND)
        return types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame
        )

    def quat(q):
        return types['geometry_msgs/msg/Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3])

    def vector(x: float = 0.0, y: float = 0.0, z: float = 0.0):
        return types['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)

    for stamp, q in zip(_stamps(t_odom), q_odom.tolist()):
        pose = types['geometry_msgs/msg/Pose'](
            position=types['geometry_msgs/msg/Point'](x=0.0, y=0.0, z=0.0), orientation=quat(q)
        )
        msg = types[ODOM_TYPE](
            header=header(stamp, 'odom'),
            child_frame_id='base_link',
            pose=types['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=pose_cov),
            twist=types['geometry_msgs/msg/TwistWithCovariance'](
                twist=types['geometry_msgs/msg/Twist'](linear=vector(), angular=vector()),
                covariance=np.zeros(36),
            ),
        )
        messages.append((stamp, ODOM_TOPIC, ODOM_TYPE, msg))
    for stamp, q in zip(_stamps(t_imu), q_imu.tolist()):
        msg = types[IMU_TYPE](
            header=header(stamp, 'imu_link'),
            orientation=quat(q),
            orientation_covariance=np.array(imu_cov),
            angular_velocity=vector(),
            angular_velocity_covariance=zero9,
            linear_acceleration=vector(z=GRAVITY),
            linear_acceleration_covariance=zero9,
        )
        messages.append((stamp, IMU_TOPIC, IMU_TYPE, msg))
    messages.sort(key=lambda item: item[0])
    with Writer(path, version=9) as writer:
        connections = {
            ODOM_TOPIC: writer.add_connection(ODOM_TOPIC, ODOM_TYPE, typestore=store),
            IMU_TOPIC: writer.add_connection(IMU_TOPIC, IMU_TYPE, typestore=store),
        }
        for stamp, topic, type_name, msg in messages:
            writer.write(connections[topic], stamp, bytes(store.serialize_cdr(msg, type_name)))
    return len(t_odom), len(t_imu)


def main() -> None:
    """Command line: the output bag folder (must not exist), duration, noise, drift."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('output', type=Path, help='bag folder to create')
    parser.add_argument(
        '--seconds', type=float, default=DEFAULT_SECONDS, help='recording length (default 120)'
    )
    parser.add_argument(
        '--noise', type=float, default=DEFAULT_NOISE_DEG, help='IMU noise, deg per axis'
    )
    parser.add_argument(
        '--drift',
        type=float,
        default=DEFAULT_DRIFT_DEG_PER_MIN,
        help='IMU yaw drift, deg per minute (default 0.5)',
    )
    parser.add_argument(
        '--mount',
        type=float,
        nargs=3,
        default=MOUNT_SXYZ_DEG,
        metavar=('ROLL', 'PITCH', 'YAW'),
        help='the IMU in the vehicle frame, sxyz degrees (default 180 0 -90)',
    )
    args = parser.parse_args()
    odom, imu = write(args.output, args.seconds, args.noise, args.drift, tuple(args.mount))
    print(f'wrote {odom} {ODOM_TYPE} messages on {ODOM_TOPIC} and {imu} {IMU_TYPE} on '
          f'{IMU_TOPIC} to {args.output}')


if __name__ == '__main__':
    main()
