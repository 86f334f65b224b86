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
TF live: /tf and /tf_static (tf2_msgs/TFMessage) through the node, one output series per frame.

The ROS 2 wheels have no tf2_msgs: ``make test`` builds one from its
definition (test/interfaces/tf2_msgs) into .venv first.  An installed build
without tf2_msgs in its ROS prefix skips these tests; the development
environment fails without it.
"""

import math

from conftest import in_development_environment
from node_helpers import node_and_probe, Probe, reliable, start_node
import pytest
from rotation_converter import core

TOLERANCE = 1e-12
FRAMES = {  # child frame: (parent frame, quaternion (x, y, z, w))
    'base_link': ('odom', (0.0, 0.0, math.sin(0.3), math.cos(0.3))),
    'camera': ('base_link', (0.1, -0.3, 0.5, 0.8062257748298549)),
    'wheel_left': ('base_link', (math.sin(-0.6), 0.0, 0.0, math.cos(-0.6))),
}
STATIC_FRAMES = {
    'lidar': ('base_link', (0.0, math.sin(0.2), 0.0, math.cos(0.2))),
    'imu_link': ('base_link', (0.5, 0.5, 0.5, 0.5)),
}
HOSTILE = (
    (math.nan, 0.0, 0.0, 1.0),
    (0.0, 0.0, 0.0, 0.0),
    (math.inf, 0.0, 0.0, 1.0),
    (0.0, 0.0, 3.0, 0.0),
)


@pytest.fixture(scope='module')
def tf2_msgs():
    try:
        import tf2_msgs.msg
    except ImportError:
        if in_development_environment():
            pytest.fail('no tf2_msgs in .venv: make test builds it (test/interfaces/tf2_msgs)')
        pytest.skip('tf2_msgs is not installed in this ROS prefix')
    return tf2_msgs.msg


def tf_message(tf2_msgs, frames, sec, nanosec=0):
    """Return a TFMessage of ``frames``; transform i is stamped (sec, nanosec + i)."""
    from geometry_msgs.msg import TransformStamped

    transforms = []
    for index, (child, (parent, q)) in enumerate(frames.items()):
        t = TransformStamped()
        t.header.frame_id = parent
        t.header.stamp.sec, t.header.stamp.nanosec = sec, nanosec + index
        t.child_frame_id = child
        t.transform.translation.x = float(index)
        r = t.transform.rotation
        r.x, r.y, r.z, r.w = q
        transforms.append(t)
    return tf2_msgs.TFMessage(transforms=transforms)


def check_outputs(outputs, frames, stamps):
    """Every frame's Euler outputs: its transform's header, its own rotation's angles."""
    for index, (child, (parent, q)) in enumerate(frames.items()):
        assert outputs[child], child
        expected = list(core.quat_to_euler(q))
        for msg in outputs[child]:
            assert msg.header.frame_id == parent
            assert (msg.header.stamp.sec, msg.header.stamp.nanosec - index) in stamps
            assert [msg.vector.x, msg.vector.y, msg.vector.z] == pytest.approx(
                expected, abs=TOLERANCE
            )


def tf_counts(arrays):
    """Return (converted, rejected) of /tf in the newest /diagnostics array, or None."""
    for array in reversed(arrays):
        for status in array.status:
            values = {kv.key: kv.value for kv in status.values}
            if values.get('topic') == '/tf':
                return int(values['converted']), int(values['rejected'])
    return None


@pytest.fixture(scope='module')
def tf_node(rclpy, tf2_msgs):
    with node_and_probe(rclpy, '-p', 'inputs:=[/tf]', name='node_tf') as (_, probe):
        yield probe, probe.publisher(tf2_msgs.TFMessage, '/tf', reliable(100))


def test_tf_gives_one_output_series_per_child_frame(tf_node, tf2_msgs):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped

    probe, publisher = tf_node
    outputs = {child: probe.collect(Vector3Stamped, f'/tf/{child}/euler') for child in FRAMES}
    diagnostics = probe.collect(DiagnosticArray, '/diagnostics')
    probe.wait_connected([publisher])
    stamps = set()
    sent = 0

    def publish_until_every_frame_shows():
        nonlocal sent
        if all(outputs.values()):
            return True
        sent += 1
        stamps.add((sent, 1000))
        publisher.publish(tf_message(tf2_msgs, FRAMES, sent, 1000))
        probe.spin_for(0.05)
        return False

    # A frame's outputs are made when it first appears: publish until each has met the probe.
    probe.spin_until(publish_until_every_frame_shows, what='outputs of every child frame')
    for collected in outputs.values():
        collected.clear()
    for sec in range(sent + 1, sent + 11):
        stamps.add((sec, 1000))
        publisher.publish(tf_message(tf2_msgs, FRAMES, sec, 1000))
    sent += 10
    last_ten = set(range(sent - 9, sent + 1))
    probe.spin_until(
        lambda: all(last_ten <= {m.header.stamp.sec for m in c} for c in outputs.values()),
        what='the outputs of the last 10 messages for every child frame',
    )
    check_outputs(outputs, FRAMES, stamps)
    for child, collected in outputs.items():
        got = sorted(msg.header.stamp.sec for msg in collected)
        assert got[-10:] == sorted(last_ten), child  # each message once per frame
    graph = dict(probe.node.get_topic_names_and_types())
    assert {f'/tf/{child}/axis_angle' for child in FRAMES} <= set(graph)
    probe.spin_until(lambda: tf_counts(diagnostics) == (sent, 0), what='/tf counts')


def test_hostile_transforms_are_counted_as_rejected(tf_node, tf2_msgs):
    """A message with one transform that is not a rotation publishes nothing and is rejected."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped

    probe, publisher = tf_node
    outputs = {child: probe.collect(Vector3Stamped, f'/tf/{child}/euler') for child in FRAMES}
    diagnostics = probe.collect(DiagnosticArray, '/diagnostics')
    probe.wait_connected([publisher], outputs.values())
    probe.spin_until(lambda: tf_counts(diagnostics) is not None, what='/tf on /diagnostics')
    converted, rejected = tf_counts(diagnostics)
    for index, q in enumerate(HOSTILE):
        frames = dict(FRAMES)
        frames['camera'] = ('base_link', q)
        publisher.publish(tf_message(tf2_msgs, frames, 500 + index))
    publisher.publish(tf_message(tf2_msgs, FRAMES, 600))  # a good one after them
    probe.spin_until(
        lambda: all(any(m.header.stamp.sec == 600 for m in c) for c in outputs.values()),
        what='the good message after the hostile ones',
    )
    for collected in outputs.values():
        assert [msg.header.stamp.sec for msg in collected] == [600]
    diagnostics.clear()
    probe.spin_until(
        lambda: tf_counts(diagnostics) == (converted + 1, rejected + len(HOSTILE)),
        what=f'{len(HOSTILE)} more rejected on /diagnostics',
    )
    arrays = [a for a in diagnostics if tf_counts([a]) == (converted + 1, rejected + len(HOSTILE))]
    values = [{kv.key: kv.value for kv in s.values} for s in arrays[-1].status]
    (tf,) = [v for v in values if v.get('topic') == '/tf']
    assert '(0, 0, 3, 0) has norm 3' in tf['last_problem'], tf['last_problem']


def test_tf_static_reaches_a_node_that_starts_later(rclpy, tf2_msgs):
    """/tf_static is transient local: a node started after the one message still gets it."""
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    latched = QoSProfile(
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    probe = Probe(rclpy, 'test_node_tf_static')
    try:
        publisher = probe.publisher(tf2_msgs.TFMessage, '/tf_static', latched)
        publisher.publish(tf_message(tf2_msgs, STATIC_FRAMES, 42, 7))
        node = start_node(
            '-p', 'inputs:=[/tf_static]', '-p', 'output_qos:=input', name='node_tf_static'
        )
        probe.node_process = node
        try:
            outputs = {
                child: probe.collect(Vector3Stamped, f'/tf_static/{child}/euler', latched)
                for child in STATIC_FRAMES
            }
            probe.spin_until(
                lambda: all(outputs.values()), what='the static frames from the node'
            )
            check_outputs(outputs, STATIC_FRAMES, {(42, 7)})
            assert all(len(collected) == 1 for collected in outputs.values())
        finally:
            node.close()
    finally:
        probe.close()
