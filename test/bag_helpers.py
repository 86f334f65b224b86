"""Shared by the bag tests: a typestore with the test's custom types, message builders, running the command."""

import csv
import subprocess

from conftest import installed_command
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

# Custom types the package has never heard of: nested, in arrays, one with a single quaternion, one with several.
CUSTOM = {
    'test_msgs/msg/Tool': 'string name\ngeometry_msgs/Pose pose\n',
    'test_msgs/msg/RobotState': 'std_msgs/Header header\ngeometry_msgs/Pose base\ntest_msgs/Tool[] tools\nfloat64 battery\n',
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


def pose(q, position=(1.0, 2.0, 3.0)):
    point = T['geometry_msgs/msg/Point'](x=position[0], y=position[1], z=position[2])
    return T['geometry_msgs/msg/Pose'](position=point, orientation=quat(q))


def write_bag(path, storage, messages):
    """A ROS 2 bag at ``path`` in ``storage`` ('sqlite3' or 'mcap') of (topic, type, receive ns, message)."""
    with Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()]) as writer:
        connections = {}
        for topic, type_name, receive, msg in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, type_name, typestore=STORE)
            writer.write(connections[topic], receive, bytes(STORE.serialize_cdr(msg, type_name)))
    return path


def run_bag(*args, timeout=120):
    """``rotation_converter_bag ARGS`` (the installed executable) as a subprocess, as a user runs it."""
    return subprocess.run(
        [*installed_command('rotation_converter_bag'), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def read_csv(path):
    with open(path, newline='') as stream:
        return list(csv.DictReader(stream))


def one_line_error(result, *needles):
    """Assert exit status 2 and one stderr line holding every needle, no traceback; return the line."""
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]
