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
Every input type in, every output out: values against the core, headers and types.

One node subprocess for the module (its installed entry point), with every
output enabled and one extra input per supported type through ``inputs``.
"""

import math
import time

from node_helpers import node_and_probe, NODE_NAME
import numpy as np
import pytest
from rotation_converter import core, messages
from rotation_converter.ros.message_classes import message_class

EXTRA_INPUTS = {
    'in/pose': 'geometry_msgs/msg/Pose',
    'in/pose_with_covariance': 'geometry_msgs/msg/PoseWithCovariance',
    'in/pose_with_covariance_stamped': 'geometry_msgs/msg/PoseWithCovarianceStamped',
    'in/quaternion': 'geometry_msgs/msg/Quaternion',
    'in/transform': 'geometry_msgs/msg/Transform',
    'in/transform_stamped': 'geometry_msgs/msg/TransformStamped',
    'in/vector3': 'geometry_msgs/msg/Vector3',
    'in/imu': 'sensor_msgs/msg/Imu',
    'in/odometry': 'nav_msgs/msg/Odometry',
}
CASES = {
    'pose': 'geometry_msgs/msg/PoseStamped',
    'quaternion': 'geometry_msgs/msg/QuaternionStamped',
    'vector': 'geometry_msgs/msg/Vector3Stamped',
    **EXTRA_INPUTS,
}
UNSUPPORTED_INPUT = 'in/unsupported'
ALL_OUTPUTS = ['euler', 'axis_angle', 'rotation_vector', 'quaternion']
OUTPUT_TYPES = {
    'euler': 'geometry_msgs/msg/Vector3Stamped',
    'axis_angle': 'rotation_converter_interfaces/msg/AxisAngleStamped',
    'rotation_vector': 'geometry_msgs/msg/Vector3Stamped',
    'quaternion': 'geometry_msgs/msg/QuaternionStamped',
}
# The node and the test run the same core; they differ only by rounding of the normalisation.
TOLERANCE = 1e-9
# Unstamped inputs get the node clock's time: the same machine's clock as the test's.
CLOCK_SLACK_S = 30.0


def outputs_of(type_name):
    if type_name in messages.VECTOR_LAYOUTS:  # vector_input=rotation_vector (default)
        return ['euler', 'axis_angle', 'quaternion']
    return ALL_OUTPUTS


def rotations(type_name):
    """Input values for a type: quaternions (x, y, z, w), or rotation vectors for vector types."""
    rng = np.random.default_rng(sum(map(ord, type_name)))
    if type_name in messages.VECTOR_LAYOUTS:
        axes = rng.normal(size=(3, 3))
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
        return [tuple(a * angle) for a, angle in zip(axes, (0.3, 2.0, 3.1))] + [(0.0, 0.0, 0.0)]
    quats = rng.normal(size=(3, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    values = [tuple(q) for q in quats]
    values.append(tuple(1.005 * q for q in values[0]))  # within QUAT_NORM_TOLERANCE: normalised
    values.append((0.0, 0.0, 0.0, 1.0))
    return values


def make_message(type_name, values, index):
    msg = message_class(type_name)()
    layout = messages.layout_for(type_name)
    target = layout.get_value(msg)
    for name, value in zip('xyzw', values):
        setattr(target, name, float(value))
    header = messages.header_of(msg, layout)
    if header is not None:
        header.frame_id = f'frame_{index}'
        header.stamp.sec, header.stamp.nanosec = 1000 + index, 123456789
    return msg


def expected_outputs(type_name, values):
    q = (
        core.rotation_vector_to_quat(values)
        if type_name in messages.VECTOR_LAYOUTS
        else core.quat_canonical(values)
    )
    axis, angle = core.quat_to_axis_angle(q)
    return {
        'euler': list(core.quat_to_euler(q)),
        'axis_angle': list(axis) + [angle],
        'rotation_vector': list(core.quat_to_rotation_vector(q)),
        'quaternion': list(q),
    }


def output_values(kind, msg):
    if kind == 'axis_angle':
        return [msg.axis.x, msg.axis.y, msg.axis.z, msg.angle]
    if kind == 'quaternion':
        q = msg.quaternion
        return [q.x, q.y, q.z, q.w]
    v = msg.vector
    return [v.x, v.y, v.z]


@pytest.fixture(scope='module')
def topics_node(rclpy):
    inputs = list(EXTRA_INPUTS) + [UNSUPPORTED_INPUT]
    with node_and_probe(
        rclpy,
        '-p',
        f'outputs:=[{",".join(ALL_OUTPUTS)}]',
        '-p',
        f'inputs:=[{",".join(inputs)}]',
        name='node_topics',
    ) as (node, probe):
        publishers, received = {}, {}
        for topic, type_name in CASES.items():
            publishers[topic] = probe.publisher(message_class(type_name), topic)
            for kind in outputs_of(type_name):
                received[topic, kind] = probe.collect(
                    message_class(OUTPUT_TYPES[kind]), f'/{topic}/{kind}'
                )
        from std_msgs.msg import String

        publishers[UNSUPPORTED_INPUT] = probe.publisher(String, UNSUPPORTED_INPUT)
        probe.wait_connected(
            [p for topic, p in publishers.items() if topic != UNSUPPORTED_INPUT], received.values()
        )
        yield probe, node, publishers, received


@pytest.mark.parametrize('topic', list(CASES))
def test_every_output_of_every_input_type(topics_node, topic):
    probe, _, publishers, received = topics_node
    type_name = CASES[topic]
    values = rotations(type_name)
    for index, value in enumerate(values):
        publishers[topic].publish(make_message(type_name, value, index))
    stamped = messages.layout_for(type_name).header is not None
    for kind in outputs_of(type_name):
        got = received[topic, kind].wait_count(probe, len(values))
        assert len(got) == len(values)
        for index, (value, msg) in enumerate(zip(values, got)):
            expected = expected_outputs(type_name, value)[kind]
            assert output_values(kind, msg) == pytest.approx(expected, abs=TOLERANCE), (
                topic,
                kind,
                value,
            )
            if stamped:
                assert msg.header.frame_id == f'frame_{index}'
                assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (
                    1000 + index,
                    123456789,
                )
            else:
                assert msg.header.frame_id == ''
                assert (
                    abs(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - time.time())
                    < CLOCK_SLACK_S
                )
        got.clear()


def test_output_topics_have_the_documented_types(topics_node):
    probe = topics_node[0]
    graph = dict(probe.node.get_topic_names_and_types())
    for topic, type_name in CASES.items():
        for kind in outputs_of(type_name):
            assert graph.get(f'/{topic}/{kind}') == [OUTPUT_TYPES[kind]], (topic, kind)
    assert '/vector/rotation_vector' not in graph  # a vector input never republishes what it holds


def test_unsupported_type_is_reported_once_and_skipped(topics_node):
    probe, node, _, _ = topics_node
    needle = f'/{UNSUPPORTED_INPUT}: unsupported type std_msgs/msg/String'
    probe.spin_until(lambda: needle in node.output(), what='the unsupported-type error')
    probe.spin_for(1.5)  # several discovery periods
    assert node.output().count(needle) == 1, node.output()
    graph = dict(probe.node.get_topic_names_and_types())
    assert not any(name.startswith(f'/{UNSUPPORTED_INPUT}/') for name in graph)


def test_diagnostics_report_each_input(topics_node, rclpy):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    probe = topics_node[0]
    arrays = probe.collect(DiagnosticArray, '/diagnostics')
    arrays.wait_count(probe, 1, timeout=5.0)
    statuses = {s.name: s for s in arrays[-1].status}
    name = NODE_NAME.lstrip('/')
    for topic in CASES:
        status = statuses[f'{name}: /{topic}']
        values = {kv.key: kv.value for kv in status.values}
        assert values['type'] == CASES[topic]
        assert set(values) >= {'converted', 'rejected', 'rate_hz'}
    unsupported = statuses[f'{name}: /{UNSUPPORTED_INPUT}']
    assert unsupported.level == DiagnosticStatus.ERROR
    assert 'unsupported type' in unsupported.message
    assert math.isfinite(float({kv.key: kv.value for kv in unsupported.values}['rate_hz']))
