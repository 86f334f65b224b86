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
QoS that just works, startup logs, SIGINT, and subscriptions handed over while messages flow.

* A best-effort IMU publisher (as IMU drivers are) and a default (reliable)
  subscriber on the output exchange messages: outputs are reliable by
  default, which serves reliable and best-effort subscribers alike.
* ``output_qos`` chooses otherwise.
* A publisher whose QoS cannot reach an input subscription shows as WARN on
  /diagnostics with the reason, and is logged once.
* The node logs its resolved inputs and outputs at startup, and exits 0 on
  SIGINT.
"""

import signal
import time

from node_helpers import NODE_NAME, Probe, reliable, start_node
import pytest
from rotation_converter import core

QUAT = (0.1, -0.3, 0.5, 0.8062257748298549)
SIGINT_TIMEOUT_S = 10.0
INCOMPATIBLE_WAIT_S = 3.0


def best_effort(depth=10):
    from rclpy.qos import qos_profile_sensor_data, QoSProfile

    profile = QoSProfile(depth=depth)
    profile.reliability = qos_profile_sensor_data.reliability
    profile.durability = qos_profile_sensor_data.durability
    return profile


def imu_message():
    from sensor_msgs.msg import Imu

    msg = Imu()
    msg.header.frame_id = 'imu_link'
    o = msg.orientation
    o.x, o.y, o.z, o.w = QUAT
    return msg


def status_of(array, topic):
    name = NODE_NAME.lstrip('/')
    for status in array.status:
        if status.name == f'{name}: {topic}':
            return status
    return None


@pytest.fixture(scope='module')
def node(rclpy):
    process = start_node('-p', 'inputs:=[imu/data]', name='node_qos')
    probe = Probe(rclpy, 'test_node_qos', process)
    try:
        yield probe, process
    finally:
        probe.close()
        process.close()


def test_best_effort_imu_and_a_default_reliable_subscriber_exchange_messages(node):
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.qos import ReliabilityPolicy
    from sensor_msgs.msg import Imu

    probe, _ = node
    imu = probe.publisher(Imu, 'imu/data', best_effort())
    euler = probe.collect(Vector3Stamped, '/imu/data/euler', reliable(10))
    probe.wait_connected([imu], [euler])
    probe.spin_until(
        lambda: (imu.publish(imu_message()), probe.spin_for(0.05), len(euler))[-1],
        what='an Euler output of a best-effort IMU on a reliable subscription',
    )
    v = euler[0].vector
    assert [v.x, v.y, v.z] == pytest.approx(list(core.quat_to_euler(QUAT)))
    (info,) = probe.node.get_publishers_info_by_topic('/imu/data/euler')
    assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    (subscription,) = [
        i
        for i in probe.node.get_subscriptions_info_by_topic('/imu/data')
        if i.node_name == NODE_NAME.lstrip('/')
    ]
    assert subscription.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT  # auto


def test_output_qos_chooses_the_publishers_qos(node):
    from rclpy.parameter import Parameter
    from rclpy.qos import ReliabilityPolicy

    probe, _ = node

    def output_reliability():
        infos = probe.node.get_publishers_info_by_topic('/imu/data/euler')
        return infos[0].qos_profile.reliability if len(infos) == 1 else None

    for choice, expected in (
        ('best_effort', ReliabilityPolicy.BEST_EFFORT),
        ('input', ReliabilityPolicy.BEST_EFFORT),  # the best-effort IMU's
        ('reliable', ReliabilityPolicy.RELIABLE),
    ):
        (result,) = probe.set_parameters(Parameter('output_qos', value=choice))
        assert result.successful, result.reason
        probe.spin_until(lambda: output_reliability() == expected, what=f'output_qos {choice}')


def test_startup_log_names_the_resolved_inputs_and_outputs(node):
    _, process = node
    output = process.output()
    assert '/pose (geometry_msgs/msg/PoseStamped) -> /pose/euler, /pose/axis_angle' in output
    assert (
        '/vector (geometry_msgs/msg/Vector3Stamped) -> /vector/euler, /vector/axis_angle, '
        in output
    )
    assert '/imu/data (type from the graph) -> /imu/data/euler, /imu/data/axis_angle' in output
    assert 'outputs: reliable (output_qos)' in output
    assert 'service: /rotation_converter/convert' in output


def test_incompatible_qos_is_a_warning_on_diagnostics_and_logged_once(rclpy):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import PoseStamped

    # In a namespace of its own: the module's node runs meanwhile.
    process = start_node(
        '-r', '__ns:=/incompatible', '-p', 'qos:=reliable', name='node_qos_incompatible'
    )
    probe = Probe(rclpy, 'test_node_qos_incompatible', process)
    try:
        diagnostics = probe.collect(DiagnosticArray, '/diagnostics')
        publisher = probe.publisher(PoseStamped, '/incompatible/pose', best_effort())

        def warned():
            if not diagnostics:
                return None
            status = status_of(diagnostics[-1], '/incompatible/pose')
            return status if status is not None and status.level == DiagnosticStatus.WARN else None

        status = probe.spin_until(warned, what='a WARN status for /pose')
        assert 'incompatible' in status.message and 'RELIABILITY' in status.message, status.message
        values = {kv.key: kv.value for kv in status.values}
        assert 'RELIABILITY' in values['qos_problem']
        publisher.publish(PoseStamped())
        probe.spin_for(INCOMPATIBLE_WAIT_S)
        needle = '/incompatible/pose: a publisher offers a QoS incompatible with this subscription'
        assert process.output().count(needle) == 1, process.output()
    finally:
        probe.close()
        process.close()


def test_subscriptions_handed_over_while_messages_flow_and_sigint_exits_cleanly(rclpy):
    """Rebuild subscriptions and outputs repeatedly under a 500 Hz stream; then SIGINT."""
    from geometry_msgs.msg import PoseStamped, Vector3Stamped
    from rclpy.parameter import Parameter

    process = start_node('-r', '__ns:=/handover', name='node_qos_handover')
    probe = Probe(rclpy, 'test_node_qos_handover', process)
    try:
        publisher = probe.publisher(PoseStamped, '/handover/pose')
        euler = probe.collect(Vector3Stamped, '/handover/pose/euler')
        probe.wait_connected([publisher], [euler])
        msg = PoseStamped()
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = QUAT
        changes = [
            ('qos', 'best_effort'),
            ('outputs', ['euler', 'rotation_vector', 'quaternion']),
            ('queue_depth', 20),
            ('qos', 'auto'),
            ('outputs', ['euler', 'axis_angle']),
            ('output_qos', 'input'),
            ('euler_axes', 'rzyx'),
            ('output_qos', 'reliable'),
            ('euler_axes', 'sxyz'),
        ]
        for name, value in changes:
            future = probe.set_parameters_async(
                Parameter(name, value=value), node_name='/handover/rotation_converter'
            )
            end = time.monotonic() + 0.4
            while time.monotonic() < end or not future.done():
                publisher.publish(msg)
                probe.spin_for(0.002)
                probe.check_alive()
            assert future.result().results[0].successful, (name, value)
        probe.wait_connected([publisher], [euler])
        euler.clear()
        probe.spin_until(
            lambda: (publisher.publish(msg), probe.spin_for(0.02), len(euler))[-1],
            what='outputs after the changes',
        )
        v = euler[-1].vector
        assert [v.x, v.y, v.z] == pytest.approx(list(core.quat_to_euler(QUAT)))
        output = process.output()
        assert 'Traceback' not in output and 'error while' not in output, output
        started = time.monotonic()
        process._signal_group(signal.SIGINT)
        code = process.popen.wait(timeout=SIGINT_TIMEOUT_S)
        assert code == 0, process.output()
        assert time.monotonic() - started < SIGINT_TIMEOUT_S
    finally:
        probe.close()
        process.close()


def test_the_executor_option_is_gone():
    process = start_node(args=('--executor', 'events'), name='node_executor')
    try:
        code = process.popen.wait(timeout=30)
        assert code == 2 and 'unrecognized arguments: --executor' in process.output()
    finally:
        process.close()
