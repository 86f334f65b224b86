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
The node's raw path, end to end: hostile bytes are rejected; outputs are rclpy's bytes.

One node subprocess.  The test publishes serialized messages as bytes:
good ones with empty, long and non-ASCII frame ids, and hostile ones
(truncated, another encapsulation, lying string lengths, a NUL or non-UTF-8
byte in the frame id, trailing bytes, NaN, big endian).  What the node must
do with each is decided here, independently: rclpy's deserializer says
whether the bytes are a message (and what it holds), the core whether its
numbers are a rotation.  The outputs, taken raw, must be the bytes rclpy
serializes for the expected message, padding aside.
"""

import struct

from node_helpers import NODE_NAME, Probe, reliable, start_node
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rotation_converter import core

DEPTH = 1000
FRAMES = ['', 'base_link', 'caméra_✓', 'ß' * 3, 'x' * 2000]
# The middleware pads a payload to a multiple of 4 bytes: truncated bytes end on one.
PAYLOAD_ALIGNMENT = 4


def pose(q, frame, sec=11, nanosec=12):
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id, msg.header.stamp.sec, msg.header.stamp.nanosec = frame, sec, nanosec
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = q
    return msg


def hostile(raw):
    """
    Yield (what, bytes) of bad bytes made from a good serialized PoseStamped.

    Not an empty payload: with it, Fast DDS stops delivering anything more
    from that publisher.
    """
    for end in range(PAYLOAD_ALIGNMENT, len(raw), PAYLOAD_ALIGNMENT):
        yield f'truncated to {end}', raw[:end]
    yield 'XCDR2 encapsulation', b'\x00\x07' + raw[2:]
    yield 'garbage encapsulation', b'\x12\x34' + raw[2:]
    (length,) = struct.unpack_from('<I', raw, 12)
    for lie in (0, length - 1, length + 1, length + 8, 2**31, 2**32 - 1):
        data = bytearray(raw)
        struct.pack_into('<I', data, 12, lie)
        yield f'frame_id length {length} said as {lie}', bytes(data)
    for byte, what in ((0, 'a NUL in the frame id'), (0xFF, 'a frame id that is not UTF-8')):
        data = bytearray(raw)
        data[16] = byte
        yield what, bytes(data)
    yield 'trailing bytes', raw + b'\x00' * 8


def big_endian(q, frame):
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    msg = t['geometry_msgs/msg/PoseStamped'](
        t['std_msgs/msg/Header'](t['builtin_interfaces/msg/Time'](21, 22), frame),
        t['geometry_msgs/msg/Pose'](
            t['geometry_msgs/msg/Point'](0.0, 0.0, 0.0), t['geometry_msgs/msg/Quaternion'](*q)
        ),
    )
    return bytes(store.serialize_cdr(msg, 'geometry_msgs/msg/PoseStamped', little_endian=False))


def cases():
    """Every payload sent, in order, with rclpy's parse of it (None: not a message)."""
    from geometry_msgs.msg import PoseStamped

    rng = np.random.default_rng(7)
    out = []
    for index in range(40):
        q = rng.normal(size=4)
        q = q / np.linalg.norm(q)
        if index % 7 == 3:
            q[index % 4] = np.nan
        msg = pose(q.tolist(), FRAMES[index % len(FRAMES)] + 'y' * (index % 8))
        out.append((f'message {index}', bytes(serialize_message(msg))))
    for what, data in hostile(bytes(serialize_message(pose((0.0, 0.6, 0.0, 0.8), 'frame')))):
        out.append((what, data))
    out.append(('big endian', big_endian((0.0, 0.0, 0.6, 0.8), 'big_endian_frame')))
    parsed = []
    for what, data in out:
        try:
            msg = deserialize_message(data, PoseStamped)
        except Exception:
            msg = None
        parsed.append((what, data, msg))
    return parsed


def core_quat(msg):
    o = msg.pose.orientation
    try:
        return core.quat_canonical((o.x, o.y, o.z, o.w))
    except ValueError:
        return None


@pytest.fixture(scope='module')
def sent(rclpy):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, Vector3Stamped

    node = start_node('-p', f'queue_depth:={DEPTH}', name='node_raw')
    probe = Probe(rclpy, 'test_node_raw', node)
    try:
        publisher = probe.publisher(PoseStamped, 'pose', reliable(DEPTH))
        euler = probe.collect(Vector3Stamped, '/pose/euler', reliable(DEPTH))
        raw_euler = []
        raw_subscription = probe.node.create_subscription(
            Vector3Stamped, '/pose/euler', raw_euler.append, reliable(DEPTH), raw=True
        )
        diagnostics = probe.collect(DiagnosticArray, '/diagnostics')
        probe.wait_connected([publisher], [euler])
        probe.spin_until(lambda: raw_subscription.get_publisher_count() > 0)
        payloads = cases()
        for _what, data, _msg in payloads:
            publisher.publish(data)
        good = [
            (what, msg)
            for what, data, msg in payloads
            if msg is not None and core_quat(msg) is not None
        ]
        probe.spin_until(
            lambda: len(euler) >= len(good) and len(raw_euler) >= len(good),
            what=f'{len(good)} euler outputs',
        )
        yield probe, node, payloads, good, euler, raw_euler, diagnostics
    finally:
        probe.close()
        node.close()


def test_hostile_bytes_are_rejected_and_good_ones_converted(sent):
    probe, node, payloads, good, euler, _raw, diagnostics = sent
    probe.spin_for(0.5)  # anything extra would arrive by now
    assert len(euler) == len(good)
    for (what, msg), out in zip(good, euler):
        assert out.header.frame_id == msg.header.frame_id, what
        assert (out.header.stamp.sec, out.header.stamp.nanosec) == (
            msg.header.stamp.sec,
            msg.header.stamp.nanosec,
        ), what
        expected = core.quat_to_euler(core_quat(msg))
        np.testing.assert_allclose(
            [out.vector.x, out.vector.y, out.vector.z], expected, atol=1e-12
        )
    kinds = {what for what, _data, msg in payloads if msg is None}
    assert any(k.startswith('truncated') for k in kinds) and 'garbage encapsulation' in kinds
    assert 'big endian' in [what for what, _msg in good]  # read by the fallback path
    rejected = len(payloads) - len(good)
    name = NODE_NAME.lstrip('/')

    def counts():
        if not diagnostics:
            return None
        for status in diagnostics[-1].status:
            if status.name == f'{name}: /pose':
                values = {kv.key: kv.value for kv in status.values}
                return int(values['converted']), int(values['rejected'])
        return None

    probe.spin_until(
        lambda: counts() == (len(good), rejected),
        what=f'/diagnostics to count {len(good)} converted, {rejected} rejected (has {counts()})',
    )
    output = node.output()
    assert node.poll() is None and 'Traceback' not in output and 'error while' not in output


def test_outputs_are_the_bytes_rclpy_would_serialize(sent):
    """Check that outputs are serialize_message's bytes of the message they hold, padding aside."""
    from geometry_msgs.msg import Vector3Stamped

    _probe, _node, _payloads, good, euler, raw_euler, _diagnostics = sent
    assert len(raw_euler) == len(good)
    for (what, msg), raw, parsed in zip(good, raw_euler, euler):
        theirs = bytes(serialize_message(parsed))
        assert len(raw) == len(theirs), what
        (length,) = struct.unpack_from('<I', theirs, 12)
        header_end = 16 + length
        values_start = len(theirs) - 24
        assert raw[:header_end] == theirs[:header_end], what
        assert raw[values_start:] == theirs[values_start:], what
        assert raw[header_end:values_start] == b'\x00' * (values_start - header_end), what
        assert deserialize_message(raw, Vector3Stamped).header.frame_id == msg.header.frame_id
