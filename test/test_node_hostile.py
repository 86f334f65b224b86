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
Hostile input: thousands of bad and good messages on every input.

The node survives and counts right.

Bad: NaN, Inf, zero and far-from-unit quaternions, huge values and random
bit patterns read as floats.  Whether a message is good is what the core says
about its numbers; the node must agree message by message: every good one
converted (with the core's values), every bad one dropped, and the counts on
/diagnostics equal to what was sent.
"""

import math

from node_helpers import NODE_NAME, Probe, reliable, start_node
import numpy as np
import pytest
from rotation_converter import core, messages
from rotation_converter.ros.message_classes import message_class

MESSAGES_PER_INPUT = 1000
INPUTS = {
    'pose': 'geometry_msgs/msg/PoseStamped',
    'quaternion': 'geometry_msgs/msg/QuaternionStamped',
    'vector': 'geometry_msgs/msg/Vector3Stamped',
    'in/imu': 'sensor_msgs/msg/Imu',
    'in/odometry': 'nav_msgs/msg/Odometry',
    'in/transform': 'geometry_msgs/msg/Transform',
}
# Reliable, and deep enough on both sides that no message of the flood is dropped by a queue.
DEPTH = 10000
FLOOD_TIMEOUT_S = 60.0
# Warnings are throttled to one per input per 2 s (node.WARNING_THROTTLE_S).
MAX_WARNINGS_PER_INPUT_PER_S = 0.5


def hostile_values(rng, size, count):
    """``count`` rows of ``size`` numbers: good ones mixed with every kind of bad one."""
    rows = []
    for index in range(count):
        kind = index % 10
        if kind in (0, 1, 2, 3):  # good: a random rotation (or rotation vector)
            v = rng.normal(size=size)
            row = v / np.linalg.norm(v) if size == 4 else v
        elif kind == 4:
            row = rng.normal(size=size)
            row[rng.integers(size)] = math.nan
        elif kind == 5:
            row = rng.normal(size=size)
            row[rng.integers(size)] = rng.choice([math.inf, -math.inf])
        elif kind == 6:
            row = np.zeros(size)
        elif kind == 7:
            row = rng.normal(size=size) * 1e300
        elif kind == 8:  # random bit patterns: NaNs, Infs, subnormals, huge and tiny numbers
            row = np.frombuffer(rng.bytes(8 * size), dtype=np.float64).copy()
        else:  # within the core's tolerance of unit norm (normalised) or far from it (rejected)
            v = rng.normal(size=size)
            row = v / np.linalg.norm(v) * rng.choice([1.004, 1.5, 1e-3])
        rows.append([float(x) for x in row])
    return rows


def core_quat(type_name, values):
    """Return the canonical quaternion the core gives for the values, or None if it refuses."""
    try:
        if type_name in messages.VECTOR_LAYOUTS:
            return core.rotation_vector_to_quat(values)
        return core.quat_canonical(values)
    except ValueError:  # ConversionError, and math errors of huge values
        return None


def make_message(type_name, values):
    msg = message_class(type_name)()
    target = messages.layout_for(type_name).get_value(msg)
    for name, value in zip('xyzw', values):
        setattr(target, name, value)
    return msg


@pytest.fixture(scope='module')
def flood(rclpy):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped

    extra = [t for t in INPUTS if t.startswith('in/')]
    node = start_node(
        '-p', f'queue_depth:={DEPTH}', '-p', f'inputs:=[{",".join(extra)}]', name='node_hostile'
    )
    probe = Probe(rclpy, 'test_node_hostile', node)
    try:
        rng = np.random.default_rng(1234)
        sent = {}
        publishers, eulers = {}, {}
        for topic, type_name in INPUTS.items():
            publishers[topic] = probe.publisher(message_class(type_name), topic, reliable(DEPTH))
            eulers[topic] = probe.collect(Vector3Stamped, f'/{topic}/euler', reliable(DEPTH))
        diagnostics = probe.collect(DiagnosticArray, '/diagnostics')
        probe.wait_connected(publishers.values(), eulers.values())
        for topic, type_name in INPUTS.items():
            size = 3 if type_name in messages.VECTOR_LAYOUTS else 4
            sent[topic] = hostile_values(rng, size, MESSAGES_PER_INPUT)
        # Interleave the inputs, as a robot would.
        for index in range(MESSAGES_PER_INPUT):
            for topic, type_name in INPUTS.items():
                publishers[topic].publish(make_message(type_name, sent[topic][index]))
        good = {
            topic: [q for q in (core_quat(INPUTS[topic], v) for v in values) if q is not None]
            for topic, values in sent.items()
        }
        probe.spin_until(
            lambda: all(len(eulers[t]) >= len(good[t]) for t in INPUTS),
            FLOOD_TIMEOUT_S,
            'every good message converted',
        )
        yield probe, node, sent, good, eulers, diagnostics
    finally:
        probe.close()
        node.close()


def test_every_good_message_converted_with_the_core_values(flood):
    probe, _, sent, good, eulers, _ = flood
    probe.spin_for(0.5)  # anything extra (a bad message converted) would arrive by now
    for topic in INPUTS:
        bad = MESSAGES_PER_INPUT - len(good[topic])
        assert 0.3 * MESSAGES_PER_INPUT < bad < 0.8 * MESSAGES_PER_INPUT, (
            topic,
            bad,
        )  # a real mix
        assert len(eulers[topic]) == len(good[topic]), topic
        got = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in eulers[topic]])
        expected = core.quat_to_euler(np.array(good[topic]))
        assert np.isfinite(got).all(), topic
        np.testing.assert_allclose(got, expected, atol=1e-9, err_msg=topic)


def test_diagnostics_counts_match_what_was_sent(flood):
    probe, _, _, good, _, diagnostics = flood
    name = NODE_NAME.lstrip('/')

    def counts_of(array):
        out = {}
        for status in array.status:
            values = {kv.key: kv.value for kv in status.values}
            if 'converted' in values:
                out[values['topic']] = (
                    int(values['converted']),
                    int(values['rejected']),
                    float(values['rate_hz']),
                )
        return out

    expected = {f'/{t}': (len(good[t]), MESSAGES_PER_INPUT - len(good[t])) for t in INPUTS}
    probe.spin_until(
        lambda: (
            diagnostics
            and all(
                counts_of(diagnostics[-1]).get(t, (0, 0, 0))[:2] == c for t, c in expected.items()
            )
        ),
        timeout=5.0,
        what=f'diagnostics with the counts {expected}',
    )
    # The measured rate was reported while the flood came in.
    for topic in expected:
        assert max(counts_of(a).get(topic, (0, 0, 0.0))[2] for a in diagnostics) > 0, topic
    statuses = {s.name: s for s in diagnostics[-1].status}
    assert statuses[f'{name}: /pose'].hardware_id == NODE_NAME


def test_alive_serving_and_warnings_throttled(flood, rclpy):
    from rotation_converter_interfaces.srv import Convert

    probe, node, _, _, _, _ = flood
    assert node.poll() is None
    client = probe.node.create_client(Convert, '/rotation_converter/convert')
    request = Convert.Request(representation='quaternion')
    request.quaternion.w = 1.0
    assert probe.call(client, request).success
    output = node.output()
    for topic in INPUTS:
        assert f'/{topic}: dropped a message:' in output, topic
    warnings = output.count('dropped a message:')
    assert warnings <= len(INPUTS) * 20, f'{warnings} warnings: not throttled'
    assert 'Traceback' not in output and 'error while' not in output, output


# rate_hz against the counts over the stamps of two reports: the node takes a report's period
# and its stamp with two clock reads, a scheduling delay apart; this bounds that delay.
RATE_TOLERANCE = 0.5
RATE_MESSAGES = 120


def quaternion_report(array):
    """Return (stamp in s, received, rate_hz) of /quaternion in a /diagnostics array, or None."""
    for status in array.status:
        values = {kv.key: kv.value for kv in status.values}
        if values.get('topic') == '/quaternion':
            stamp = array.header.stamp.sec + array.header.stamp.nanosec * 1e-9
            received = int(values['converted']) + int(values['rejected'])
            return stamp, received, float(values['rate_hz'])
    return None


def test_measured_input_rate(flood):
    """
    Check rate_hz: the messages received since the previous report, per second.

    About 40 Hz are sent for 3 s; every period between two reports must show
    its count over its length (exactly 0.0 when nothing arrived), whatever
    the machine's load makes of the sending rate.
    """
    from geometry_msgs.msg import QuaternionStamped

    probe, _, _, _, _, diagnostics = flood
    publisher = probe.publisher(QuaternionStamped, 'quaternion')
    probe.wait_connected([publisher], [])
    diagnostics.clear()
    diagnostics.wait_count(probe, 1)
    base = quaternion_report(diagnostics[-1])
    msg = QuaternionStamped()
    msg.quaternion.w = 1.0
    for _ in range(RATE_MESSAGES):
        publisher.publish(msg)
        probe.spin_for(0.025)
    probe.spin_until(
        lambda: quaternion_report(diagnostics[-1])[1] >= base[1] + RATE_MESSAGES,
        what=f'{RATE_MESSAGES} more messages counted on /diagnostics',
    )
    reports = [quaternion_report(array) for array in diagnostics]
    busy = 0
    for (t0, received0, _), (t1, received1, rate) in zip(reports, reports[1:]):
        count, period = received1 - received0, t1 - t0
        if count == 0:
            assert rate == 0.0, reports
            continue
        busy += 1
        assert abs(rate * period - count) <= RATE_TOLERANCE * count + 0.05 * period, reports
    assert busy >= 2, reports  # the messages were spread over several reports
