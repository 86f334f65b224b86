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
Helpers shared by the bag tests.

Custom types, message builders, running the command, hashes, the real bags.
"""

import csv
import hashlib
import os
from pathlib import Path
import subprocess

from conftest import installed_command, REPO_ROOT, run_installed
import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

# Custom types the package has never heard of: nested, in arrays, one with a single quaternion,
# one with several.
CUSTOM = {
    'test_msgs/msg/Tool': 'string name\ngeometry_msgs/Pose pose\n',
    'test_msgs/msg/RobotState': (
        'std_msgs/Header header\ngeometry_msgs/Pose base\ntest_msgs/Tool[] tools\n'
        'float64 battery\n'
    ),
    'test_msgs/msg/Gripper': 'std_msgs/Header header\ntest_msgs/Tool tool\nfloat64 opening\n',
    'test_msgs/msg/ModelStates': 'string[] name\ngeometry_msgs/Pose[] pose\n',
}
STORE = get_typestore(Stores.ROS2_JAZZY)
for _name, _text in CUSTOM.items():
    STORE.register(get_types_from_msg(_text, _name))
T = STORE.types


def header(sec, nanosec, frame):
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame
    )


def quat(q):
    return T['geometry_msgs/msg/Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3])


def vec(v):
    return T['geometry_msgs/msg/Vector3'](x=v[0], y=v[1], z=v[2])


def imu(header, q, orientation_covariance=None, other_covariance=None, types=T):
    """
    Return a sensor_msgs/Imu of ``types`` (a typestore's types) with orientation ``q``.

    ``orientation_covariance`` (9, row-major) and the rates' covariances ``other_covariance``
    default to zeros.
    """
    zero9 = np.zeros(9)
    other = zero9 if other_covariance is None else other_covariance
    vector = types['geometry_msgs/msg/Vector3']
    return types['sensor_msgs/msg/Imu'](
        header=header,
        orientation=types['geometry_msgs/msg/Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3]),
        orientation_covariance=zero9
        if orientation_covariance is None
        else np.asarray(orientation_covariance, dtype=np.float64).reshape(9),
        angular_velocity=vector(x=0.0, y=0.0, z=0.0),
        angular_velocity_covariance=other,
        linear_acceleration=vector(x=0.0, y=0.0, z=9.8),
        linear_acceleration_covariance=other,
    )


def odometry(header, q, pose_covariance=None, twist_covariance=None):
    """Return a nav_msgs/Odometry of child frame base_link with orientation ``q``."""
    return T['nav_msgs/msg/Odometry'](
        header=header,
        child_frame_id='base_link',
        pose=T['geometry_msgs/msg/PoseWithCovariance'](
            pose=pose(q),
            covariance=np.zeros(36) if pose_covariance is None else pose_covariance,
        ),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](
            twist=T['geometry_msgs/msg/Twist'](linear=vec((0, 0, 0)), angular=vec((0, 0, 0))),
            covariance=np.zeros(36) if twist_covariance is None else twist_covariance,
        ),
    )


def quat_of(msg, layout):
    """(x, y, z, w) of a message's quaternion, at its standard layout's path."""
    q = layout.get_value(msg)
    return (q.x, q.y, q.z, q.w)


def vector_of(msg, layout):
    """(x, y, z) of a message's Vector3, at its standard layout's path."""
    v = layout.get_value(msg)
    return (v.x, v.y, v.z)


def child_frame_of(msg, layout):
    """Return the child frame id of a message (TransformStamped, Odometry), or None."""
    return getattr(msg, layout.child_frame) if layout.child_frame else None


def pose(q, position=(1.0, 2.0, 3.0)):
    point = T['geometry_msgs/msg/Point'](x=position[0], y=position[1], z=position[2])
    return T['geometry_msgs/msg/Pose'](position=point, orientation=quat(q))


def write_bag(path, storage, messages):
    """
    Write a ROS 2 bag at ``path`` in ``storage`` ('sqlite3' or 'mcap'); return ``path``.

    ``messages`` are (topic, type, receive ns, message) tuples.
    """
    with Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()]) as writer:
        connections = {}
        for topic, type_name, receive, msg in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, type_name, typestore=STORE)
            writer.write(connections[topic], receive, bytes(STORE.serialize_cdr(msg, type_name)))
    return path


def run_bag(*args, timeout=120):
    """Run ``rotation_converter_bag ARGS`` (the installed executable) as a user runs it."""
    return run_installed('rotation_converter_bag', *args, timeout=timeout)


def read_csv(path):
    with open(path, newline='') as stream:
        return list(csv.DictReader(stream))


def one_line_error(result, *needles):
    """Assert exit status 2 and one stderr line with every needle, no traceback; return it."""
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def tree_hashes(*paths):
    """{path: sha256} of every file under the given files and folders (symlinks not followed)."""
    hashes = {}
    for path in map(Path, paths):
        files = [path] if not path.is_dir() else sorted(p for p in path.rglob('*') if p.is_file())
        for file in files:
            hashes[str(file)] = hashlib.sha256(file.read_bytes()).hexdigest()
    return hashes


def listing(folder):
    """Every name under ``folder`` (hidden ones too), relative, sorted: what a run left behind."""
    folder = Path(folder)
    return sorted(str(p.relative_to(folder)) for p in folder.rglob('*'))


# ---- the real recorded bags (../shared/realbags beside the repository) --------------------------

REALBAGS = Path(REPO_ROOT).parent / 'shared' / 'realbags'
# Jazzy recordings with service events, kept apart so that REALBAGS keeps its expected list.
REALBAGS_JAZZY = REALBAGS.parent / 'realbags-jazzy'


def has_bags(folder):
    """Whether a real-bags folder is here (with its README, as shared/ has it)."""
    return (folder / 'README.md').is_file()


def require_realbags():
    """Return the folder of real bags; skip the calling module when absent (a plain clone)."""
    if not has_bags(REALBAGS):
        pytest.skip(
            f'no real bags at {REALBAGS} (shared/realbags beside the repository, as in CI); '
            'these tests need them',
            allow_module_level=True,
        )
    return REALBAGS


def readme_hashes(folder):
    """{relative path: sha256} as the real bags' README lists them."""
    hashes = {}
    for line in (Path(folder) / 'README.md').read_text().splitlines():
        parts = line.split()
        if len(parts) == 2 and len(parts[0]) == 64 and set(parts[0]) <= set('0123456789abcdef'):
            hashes[parts[1]] = parts[0]
    return hashes


def set_file_size_limit(limit):
    """
    Return a preexec_fn that keeps the files of the child process under ``limit`` bytes.

    Writes past the limit fail with EFBIG.
    """

    def apply():
        import resource
        import signal

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a failing write, not a killed process
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


def run_bag_limited(*args, file_size_limit, timeout=120):
    """run_bag with a file size limit on the process (RLIMIT_FSIZE)."""
    return subprocess.run(
        [*installed_command('rotation_converter_bag'), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        preexec_fn=set_file_size_limit(file_size_limit),
        env=dict(os.environ),
    )
