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
A parameter is in force when set_parameters answers successful: set, publish at once, check.

For each parameter that changes conversion or outputs, CYCLES rounds of: set
a new value (through /rotation_converter/set_parameters, as `ros2 param
set`), publish one input message marked with the round (header.frame_id),
wait for its output.  Every output of a message marked ``m`` that arrives
while round ``c`` runs must be what the values of one of rounds m..c give
(the node may take the message after a later change, never before its
own): anything else is a stale output.  Where a change makes new
subscriptions or publishers (inputs, outputs, qos, output_qos, queue_depth)
a message may be published before the new endpoints have met the probe's,
and is lost: the round publishes again until an output arrives.  qos,
output_qos and queue_depth show in no output field: each of their rounds
also changes euler_axes, whose effect the output shows.
"""

import time

from node_helpers import ARRIVAL_TIMEOUT_S, node_and_probe, reliable
import pytest
from rotation_converter import core

CYCLES = 200
QUAT = (0.1, -0.3, 0.5, 0.8062257748298549)
# A second publish of a round's message when no output came within this (new endpoints).
REPUBLISH_S = 0.05
# How long to collect outputs still under way after the last round.
DRAIN_S = 0.5
DIGITS = 9  # outputs are compared rounded: the node computes with the same core
AXES = ('sxyz', 'rzyx', 'szxy', 'rxyz', 'syzx', 'rzxz')
IMU_COVARIANCE = (0.01, 0.002, -0.001, 0.002, 0.02, 0.003, -0.001, 0.003, 0.03)


def param(name, value):
    from rclpy.parameter import Parameter

    return Parameter(name, value=value)


def rounded(values):
    return tuple(round(float(v), DIGITS) for v in values)


def vector(msg):
    return rounded((msg.vector.x, msg.vector.y, msg.vector.z))


@pytest.fixture(scope='module')
def probe(rclpy):
    with node_and_probe(rclpy, name='node_in_force') as (_, probe):
        yield probe


def set_ok(probe, *parameters):
    results = probe.set_parameters(*parameters)
    assert all(result.successful for result in results), [r.reason for r in results]


def pose_message(marker, q=QUAT):
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = marker
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = q
    return msg


def run_rounds(probe, parameters_of, publish, outputs, expected_of, republish):
    """
    Run CYCLES rounds (see module) and return the stale outputs (none expected).

    ``parameters_of(i)``: round i's parameters; ``publish(marker)``;
    ``outputs``: {label: collected list}; an output is (label, value(msg));
    ``expected_of(i)``: the outputs round i's values give (a set);
    ``republish``: publish again while no output came (new endpoints).
    """
    arrived = []  # (marker, round it arrived in, output)
    seen = dict.fromkeys(outputs, 0)

    def take(now_round):
        for label, (collected, value) in outputs.items():
            for msg in collected[seen[label]:]:
                arrived.append((int(msg.header.frame_id), now_round, (label, value(msg))))
            seen[label] = len(collected)

    for i in range(CYCLES):
        set_ok(probe, *parameters_of(i))
        publish(str(i))
        published = time.monotonic()
        deadline = published + ARRIVAL_TIMEOUT_S
        done = False
        while not done:
            probe.rclpy.spin_once(probe.node, timeout_sec=0.005)
            start = len(arrived)
            take(i)
            done = any(m == i for m, _, _ in arrived[start:])
            now = time.monotonic()
            if not done and now > deadline:
                raise AssertionError(f'round {i}: no output within {ARRIVAL_TIMEOUT_S} s')
            if not done and republish and now - published > REPUBLISH_S:
                publish(str(i))
                published = now
    probe.spin_for(DRAIN_S)
    take(CYCLES - 1)
    stale = [
        (m, c, output)
        for m, c, output in arrived
        if not any(output in expected_of(j) for j in range(m, c + 1))
    ]
    rounds_seen = {m for m, _, _ in arrived}
    assert rounds_seen == set(range(CYCLES))
    return stale


def euler_of(axes, degrees=False):
    return {('euler', rounded(core.quat_to_euler(QUAT, axes, degrees)))}


@pytest.fixture
def pose(probe):
    from geometry_msgs.msg import Vector3Stamped

    publisher = probe.publisher(type(pose_message('')), 'pose')
    euler = probe.collect(Vector3Stamped, '/pose/euler')
    probe.wait_connected([publisher], [euler])
    yield publisher, euler
    probe.node.destroy_publisher(publisher)
    probe.node.destroy_subscription(euler.subscription)


def test_euler_axes_in_force_at_the_reply(probe, pose):
    publisher, euler = pose
    stale = run_rounds(
        probe,
        lambda i: [param('euler_axes', AXES[i % len(AXES)])],
        lambda marker: publisher.publish(pose_message(marker)),
        {'euler': (euler, vector)},
        lambda i: euler_of(AXES[i % len(AXES)]),
        republish=False,
    )
    set_ok(probe, param('euler_axes', 'sxyz'))
    assert stale == []


def test_degrees_in_force_at_the_reply(probe, pose):
    publisher, euler = pose
    stale = run_rounds(
        probe,
        lambda i: [param('degrees', i % 2 == 0)],
        lambda marker: publisher.publish(pose_message(marker)),
        {'euler': (euler, vector)},
        lambda i: euler_of('sxyz', i % 2 == 0),
        republish=False,
    )
    set_ok(probe, param('degrees', False))
    assert stale == []


def test_outputs_in_force_at_the_reply(probe, pose):
    from geometry_msgs.msg import Vector3Stamped

    publisher, euler = pose
    rotvec = probe.collect(Vector3Stamped, '/pose/rotation_vector')
    kinds = (['euler'], ['rotation_vector'])
    expected = {
        'euler': euler_of('sxyz'),
        'rotation_vector': {('rotation_vector', rounded(core.quat_to_rotation_vector(QUAT)))},
    }
    stale = run_rounds(
        probe,
        lambda i: [param('outputs', kinds[i % 2])],
        lambda marker: publisher.publish(pose_message(marker)),
        {'euler': (euler, vector), 'rotation_vector': (rotvec, vector)},
        lambda i: expected[kinds[i % 2][0]],
        republish=True,
    )
    set_ok(probe, param('outputs', ['euler', 'axis_angle']))
    assert stale == []


def test_vector_input_in_force_at_the_reply(probe):
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped

    publisher = probe.publisher(Vector3Stamped, 'vector')
    quaternion = probe.collect(QuaternionStamped, '/vector/quaternion')
    probe.wait_connected([publisher], [quaternion])
    angles = (0.2, -0.4, 1.1)
    meanings = ('euler', 'rotation_vector')
    quats = {
        'euler': core.euler_to_quat(angles),
        'rotation_vector': core.rotation_vector_to_quat(angles),
    }

    def publish(marker):
        msg = Vector3Stamped()
        msg.header.frame_id = marker
        msg.vector.x, msg.vector.y, msg.vector.z = angles
        publisher.publish(msg)

    def value(msg):
        q = msg.quaternion
        return rounded((q.x, q.y, q.z, q.w))

    stale = run_rounds(
        probe,
        lambda i: [param('vector_input', meanings[i % 2])],
        publish,
        {'quaternion': (quaternion, value)},
        lambda i: {('quaternion', rounded(core.quat_canonical(quats[meanings[i % 2]])))},
        republish=False,
    )
    set_ok(probe, param('vector_input', 'rotation_vector'))
    assert stale == []


def test_covariance_interpretation_in_force_at_the_reply(probe):
    from rotation_converter_interfaces.msg import EulerWithCovarianceStamped
    from sensor_msgs.msg import Imu

    interpretations = core.INTERPRETATIONS
    expected = {
        name: rounded(
            core.euler_covariance(QUAT, IMU_COVARIANCE, interpretation=name)[1].reshape(9)
        )
        for name in interpretations
    }
    assert len(set(expected.values())) == len(interpretations)  # each one shows
    publisher = probe.publisher(Imu, 'imu')
    covariance = probe.collect(EulerWithCovarianceStamped, '/imu/euler_covariance')
    set_ok(probe, param('inputs', ['imu']), param('outputs', ['euler_covariance']))
    probe.wait_connected([publisher], [covariance])

    def publish(marker):
        msg = Imu()
        msg.header.frame_id = marker
        o = msg.orientation
        o.x, o.y, o.z, o.w = QUAT
        msg.orientation_covariance = list(IMU_COVARIANCE)
        publisher.publish(msg)

    try:
        stale = run_rounds(
            probe,
            lambda i: [param('covariance_interpretation', interpretations[i % 3])],
            publish,
            {'covariance': (covariance, lambda msg: rounded(msg.covariance))},
            lambda i: {('covariance', expected[interpretations[i % 3]])},
            republish=False,
        )
    finally:
        set_ok(
            probe,
            param('inputs', []),
            param('outputs', ['euler', 'axis_angle']),
            param('covariance_interpretation', 'fixed_axes'),
        )
    assert stale == []


def test_inputs_in_force_at_the_reply(probe):
    from geometry_msgs.msg import PoseStamped, Vector3Stamped

    topics = ('in_force/a', 'in_force/b')
    publishers = [probe.publisher(PoseStamped, topic) for topic in topics]
    eulers = {topic: probe.collect(Vector3Stamped, f'/{topic}/euler') for topic in topics}
    euler = rounded(core.quat_to_euler(QUAT))

    def publish(marker):
        for publisher in publishers:
            publisher.publish(pose_message(marker))

    try:
        stale = run_rounds(
            probe,
            lambda i: [param('inputs', [topics[i % 2]])],
            publish,
            {topic: (eulers[topic], vector) for topic in topics},
            lambda i: {(topics[i % 2], euler)},
            republish=True,
        )
    finally:
        set_ok(probe, param('inputs', []))
    assert stale == []


@pytest.mark.parametrize(
    'name,values',
    [
        ('qos', ('reliable', 'auto', 'best_effort')),
        ('output_qos', ('best_effort', 'reliable', 'input')),
        ('queue_depth', (5, 10, 20)),
    ],
)
def test_subscription_and_publisher_settings_in_force_at_the_reply(probe, name, values):
    """Each round sets the parameter and euler_axes at once; the output shows the axes."""
    from geometry_msgs.msg import PoseStamped, Vector3Stamped
    from rclpy.qos import qos_profile_sensor_data

    publisher = probe.publisher(PoseStamped, 'pose', reliable(10))
    # Best effort: also meets a best-effort output publisher.
    euler = probe.collect(Vector3Stamped, '/pose/euler', qos_profile_sensor_data)
    probe.wait_connected([publisher], [euler])
    try:
        stale = run_rounds(
            probe,
            lambda i: [param(name, values[i % 3]), param('euler_axes', AXES[i % len(AXES)])],
            lambda marker: publisher.publish(pose_message(marker)),
            {'euler': (euler, vector)},
            lambda i: euler_of(AXES[i % len(AXES)]),
            republish=True,
        )
    finally:
        default = {'qos': 'auto', 'output_qos': 'reliable', 'queue_depth': 10}[name]
        set_ok(probe, param(name, default), param('euler_axes', 'sxyz'))
        probe.node.destroy_publisher(publisher)
        probe.node.destroy_subscription(euler.subscription)
    assert stale == []
