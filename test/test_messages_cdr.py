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
The node's bytes, in-process: every output encoder against rclpy's serializer, the raw reader.

Outputs: for random values and frame ids (empty, long, non-ASCII, every
length mod 8) each encoder's bytes are rclpy's serialize_message of the same
message, except padding bytes (rclpy leaves them uninitialized).  Inputs:
the reader gives what rclpy's deserializer gives for every standard type, and
refuses (CdrError) every kind of hostile bytes, which the node then hands to
rclpy's deserializer.
"""

import math
import struct

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rotation_converter import core, messages
from rotation_converter.messages import cdr
from rotation_converter.messages.vocabulary import OUTPUT_KINDS
from rotation_converter.ros import outputs, settings
from rotation_converter.ros.message_classes import message_class

FRAMES = ['', 'a', 'ab', 'abc', 'map', 'base_link', 'odom_frame', 'caméra_✓', 'ß' * 3, 'x' * 1000]
RANDOM_MESSAGES = 200
ALIGN = 8


def padding(raw):
    """Return the padding offsets of a stamped output after its header."""
    (length,) = struct.unpack_from('<I', raw, 12)
    header_end = 16 + length
    pads = set(range(header_end, 4 + cdr.align(header_end - 4, ALIGN)))
    return pads


def assert_same_but_padding(ours, theirs, extra_padding=()):
    assert len(ours) == len(theirs)
    pads = padding(ours) | set(extra_padding)
    differ = [i for i, (a, b) in enumerate(zip(ours, theirs)) if a != b]
    assert set(differ) <= pads, (differ, sorted(pads), ours.hex(), theirs.hex())
    assert all(ours[i] == 0 for i in pads)  # ours are zero


def random_header(rng, index):
    from std_msgs.msg import Header

    header = Header(frame_id=FRAMES[index % len(FRAMES)] + 'y' * int(rng.integers(0, 9)))
    header.stamp.sec = int(rng.integers(-(2**31), 2**31))
    header.stamp.nanosec = int(rng.integers(0, 2**32))
    return header


def encoded_header(header):
    return cdr.encode_header(header.stamp.sec, header.stamp.nanosec, header.frame_id)


def test_header_is_what_rclpy_serializes():
    from std_msgs.msg import Header

    rng = np.random.default_rng(1)
    for index in range(RANDOM_MESSAGES):
        header = random_header(rng, index)
        assert cdr.ENCAPSULATION_LITTLE_ENDIAN + encoded_header(header) == serialize_message(
            Header(stamp=header.stamp, frame_id=header.frame_id)
        )


def test_vector_and_quaternion_outputs_are_rclpy_bytes():
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped

    rng = np.random.default_rng(2)
    for index in range(RANDOM_MESSAGES):
        header = random_header(rng, index)
        values = rng.normal(size=4) * 10.0 ** rng.integers(-300, 300)
        vector = Vector3Stamped(header=header)
        vector.vector.x, vector.vector.y, vector.vector.z = values[:3]
        ours = cdr.encode_vector3_stamped(encoded_header(header), values[:3])
        assert_same_but_padding(ours, serialize_message(vector))
        quaternion = QuaternionStamped(header=header)
        q = quaternion.quaternion
        q.x, q.y, q.z, q.w = values
        ours = cdr.encode_quaternion_stamped(encoded_header(header), values)
        assert_same_but_padding(ours, serialize_message(quaternion))


def test_axis_angle_and_euler_covariance_outputs_are_rclpy_bytes():
    from rotation_converter_interfaces.msg import AxisAngleStamped, EulerWithCovarianceStamped

    rng = np.random.default_rng(3)
    for index in range(RANDOM_MESSAGES):
        header = random_header(rng, index)
        axis, angle = rng.normal(size=3), float(rng.normal())
        msg = AxisAngleStamped(header=header, angle=angle)
        msg.axis.x, msg.axis.y, msg.axis.z = axis
        ours = cdr.encode_axis_angle_stamped(encoded_header(header), axis, angle)
        assert_same_but_padding(ours, serialize_message(msg))
        axes = core.AXES_STRINGS[index % len(core.AXES_STRINGS)]
        degrees = bool(index % 2)
        angles, covariance = rng.normal(size=3), rng.normal(size=9)
        covariance[index % 9] = math.nan
        msg = EulerWithCovarianceStamped(header=header, axes=axes, degrees=degrees)
        msg.angles.x, msg.angles.y, msg.angles.z = angles
        msg.covariance = covariance.tolist()
        middle = cdr.euler_with_covariance_middle(axes, degrees)
        ours = cdr.encode_euler_with_covariance_stamped(
            encoded_header(header), angles, middle, covariance
        )
        angles_end = len(ours) - 72 - len(middle)
        bool_end = angles_end + 4 + len(axes) + 1 + 1
        assert_same_but_padding(
            ours, serialize_message(msg), range(bool_end, angles_end + len(middle))
        )


@pytest.mark.parametrize('kind', list(OUTPUT_KINDS))
def test_writers_give_the_core_values_in_every_unit(kind):
    """Each writer's bytes deserialize to the core's numbers; degrees covers every angle."""
    rng = np.random.default_rng(4)
    for degrees in (False, True):
        values = settings.from_values({'degrees': degrees, 'euler_axes': 'rzyx'})
        write = outputs.writer(kind, values)
        q = rng.normal(size=4)
        q = tuple(q / np.linalg.norm(q))
        covariance = np.diag([0.01, 0.02, 0.03]).reshape(9).tolist()
        header = cdr.encode_header(5, 6, 'caméra')
        msg = deserialize_message(
            write(header, q, covariance), message_class(OUTPUT_KINDS[kind].type_name)
        )
        assert msg.header.frame_id == 'caméra' and (
            msg.header.stamp.sec,
            msg.header.stamp.nanosec,
        ) == (5, 6)
        if kind == 'euler':
            got, expected = (
                [msg.vector.x, msg.vector.y, msg.vector.z],
                core.quat_to_euler(q, 'rzyx', degrees),
            )
        elif kind == 'axis_angle':
            axis, angle = core.quat_to_axis_angle(q, degrees)
            got, expected = [msg.axis.x, msg.axis.y, msg.axis.z, msg.angle], list(axis) + [angle]
        elif kind == 'rotation_vector':
            got, expected = (
                [msg.vector.x, msg.vector.y, msg.vector.z],
                core.quat_to_rotation_vector(q, degrees),
            )
        elif kind == 'quaternion':
            o = msg.quaternion
            got, expected = [o.x, o.y, o.z, o.w], core.quat_canonical(q)
        else:
            angles, propagated = core.euler_covariance(q, covariance, 'rzyx', degrees)
            got = [msg.angles.x, msg.angles.y, msg.angles.z] + list(msg.covariance)
            expected = list(angles) + list(np.asarray(propagated).reshape(9))
            assert msg.axes == 'rzyx' and msg.degrees is degrees
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_writers_refuse_what_the_core_refuses():
    values = settings.from_values({})
    for kind in OUTPUT_KINDS:
        with pytest.raises(core.ConversionError):
            outputs.writer(kind, values)(
                cdr.encode_header(0, 0, ''), (0.0, 0.0, 0.0, 0.0), [0.0] * 9
            )


def standard_message(type_name, rng, index):
    """Make a random message of a standard type with a random frame (child frame, covariance)."""
    msg = message_class(type_name)()
    layout = messages.layout_for(type_name)
    target = layout.get_value(msg)
    width = 3 if type_name in messages.VECTOR_LAYOUTS else 4
    for name, value in zip('xyzw'[:width], rng.normal(size=width)):
        setattr(target, name, float(value))
    header = messages.header_of(msg, layout)
    if header is not None:
        random = random_header(rng, index)
        header.frame_id, header.stamp = random.frame_id, random.stamp
    if layout.child_frame:
        setattr(msg, layout.child_frame, FRAMES[(index + 3) % len(FRAMES)])
    if layout.covariance:
        owner = msg
        *path, name = layout.covariance.split('.')
        for step in path:
            owner = getattr(owner, step)
        setattr(owner, name, rng.normal(size=layout.covariance_size).tolist())
    return msg


def test_reader_reads_what_rclpy_deserializes_for_every_standard_type():
    rng = np.random.default_rng(5)
    for type_name in messages.SUPPORTED_TYPES:
        layout = messages.layout_for(type_name)
        reader = cdr.RawReader(messages.STANDARD_TYPES[type_name], covariance=True)
        for index in range(len(FRAMES) * 2):
            msg = standard_message(type_name, rng, index)
            header, values, covariance = reader.read(bytes(serialize_message(msg)))
            target = layout.get_value(msg)
            assert values == tuple(getattr(target, n) for n in 'xyzw'[: len(values)]), type_name
            expected_header = messages.header_of(msg, layout)
            if expected_header is None:
                assert header is None
            else:
                assert header == encoded_header(expected_header), type_name
            if layout.covariance:
                assert covariance == messages.rotation_covariance_of(msg, layout), type_name
            else:
                assert covariance is None


def hostile_variants(raw):
    """Yield (what, bytes) of every kind of bad bytes made from a good stamped message."""
    yield from ((f'truncated to {n}', raw[:n]) for n in range(len(raw)))
    yield 'trailing bytes', raw + b'\x00' * 8
    yield 'big endian header bytes', b'\x00\x00' + raw[2:]
    yield 'XCDR2 encapsulation', b'\x00\x07' + raw[2:]
    yield 'garbage encapsulation', b'\x12\x34' + raw[2:]
    (length,) = struct.unpack_from('<I', raw, 12)
    for lie in (0, length - 1, length + 1, length + 8, 2**31, 2**32 - 1):
        data = bytearray(raw)
        struct.pack_into('<I', data, 12, lie)
        yield f'frame_id length {length} said as {lie}', bytes(data)
    data = bytearray(raw)
    data[16] = 0  # a NUL inside the frame id
    yield 'NUL in the frame id', bytes(data)
    data = bytearray(raw)
    data[16] = 0xFF  # not UTF-8
    yield 'not UTF-8', bytes(data)


def test_reader_refuses_every_kind_of_hostile_bytes():
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry

    for msg in (PoseStamped(), Odometry(child_frame_id='base_link')):
        msg.header.frame_id = 'frame'
        type_name = f'{type(msg).__module__.split(".")[0]}/msg/{type(msg).__name__}'
        reader = cdr.RawReader(messages.STANDARD_TYPES[type_name], covariance=True)
        raw = bytes(serialize_message(msg))
        assert reader.read(raw)[0] is not None
        for what, data in hostile_variants(raw):
            with pytest.raises(cdr.CdrError):
                reader.read(data)
                pytest.fail(f'{what} was read')


def test_big_endian_messages_are_left_to_rclpy_which_reads_them():
    """The reader takes little endian only; rclpy (the node's fallback) reads big endian."""
    from geometry_msgs.msg import PoseStamped
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    PoseType = store.types['geometry_msgs/msg/PoseStamped']
    Header = store.types['std_msgs/msg/Header']
    Time = store.types['builtin_interfaces/msg/Time']
    Pose = store.types['geometry_msgs/msg/Pose']
    Point = store.types['geometry_msgs/msg/Point']
    Quaternion = store.types['geometry_msgs/msg/Quaternion']
    msg = PoseType(
        Header(Time(7, 8), 'big'), Pose(Point(1.0, 2.0, 3.0), Quaternion(0.0, 0.6, 0.0, 0.8))
    )
    raw = bytes(store.serialize_cdr(msg, 'geometry_msgs/msg/PoseStamped', little_endian=False))
    with pytest.raises(cdr.CdrError):
        cdr.RawReader(messages.STANDARD_TYPES['geometry_msgs/msg/PoseStamped']).read(raw)
    parsed = deserialize_message(raw, PoseStamped)
    assert parsed.header.frame_id == 'big' and parsed.pose.orientation.w == 0.8
