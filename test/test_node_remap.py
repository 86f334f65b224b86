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
Remapping and a namespace: outputs follow the input's resolved name.

The service and the parameters move with the namespace.

One node in namespace /robot with remapped inputs (as `ros2 run rotation_converter
rotation_converter_node --ros-args -r __ns:=/robot -r pose:=/elsewhere/pose ...`).
"""

from node_helpers import probed_node
import pytest
from rotation_converter import core

ROS_ARGS = [
    '-r',
    '__ns:=/robot',
    '-r',
    'pose:=/elsewhere/pose',  # absolute target: outputs at /elsewhere/pose/*
    '-r',
    'vector:=arm/tcp_rotation',  # relative target: in the namespace
    '-r',
    'imu:=/sensors/imu',  # an `inputs` topic remapped
    '-r',
    'quaternion/axis_angle:=/out/quaternion_axis_angle',  # an output remapped
    '-p',
    'inputs:=[imu]',
]
QUAT = (0.2, 0.4, -0.1, 0.8888194417315589)


@pytest.fixture(scope='module')
def setup(rclpy):
    with probed_node(rclpy, 'node_remap', *ROS_ARGS) as probe:
        yield probe


def check_orientation_flow(probe, msg_type, input_topic, output_topics, fill):
    from geometry_msgs.msg import Vector3Stamped
    from rotation_converter_interfaces.msg import AxisAngleStamped

    publisher = probe.publisher(msg_type, input_topic)
    euler = probe.collect(Vector3Stamped, output_topics[0])
    axis_angle = probe.collect(AxisAngleStamped, output_topics[1])
    probe.wait_connected([publisher], [euler, axis_angle])
    msg = msg_type()
    fill(msg)
    publisher.publish(msg)
    euler.wait_count(probe, 1)
    axis_angle.wait_count(probe, 1)
    return euler[0], axis_angle[0]


def set_quat(o):
    o.x, o.y, o.z, o.w = QUAT


def test_remapped_absolute_input(setup):
    from geometry_msgs.msg import PoseStamped

    euler, _ = check_orientation_flow(
        setup,
        PoseStamped,
        '/elsewhere/pose',
        ['/elsewhere/pose/euler', '/elsewhere/pose/axis_angle'],
        lambda m: set_quat(m.pose.orientation),
    )
    assert [euler.vector.x, euler.vector.y, euler.vector.z] == pytest.approx(
        list(core.quat_to_euler(QUAT))
    )


def test_namespaced_input_and_remapped_output(setup):
    from geometry_msgs.msg import QuaternionStamped

    _, axis_angle = check_orientation_flow(
        setup,
        QuaternionStamped,
        '/robot/quaternion',
        ['/robot/quaternion/euler', '/out/quaternion_axis_angle'],
        lambda m: set_quat(m.quaternion),
    )
    axis, angle = core.quat_to_axis_angle(QUAT)
    assert [
        axis_angle.axis.x,
        axis_angle.axis.y,
        axis_angle.axis.z,
        axis_angle.angle,
    ] == pytest.approx(list(axis) + [angle])


def test_remapped_inputs_parameter_topic(setup):
    from sensor_msgs.msg import Imu

    check_orientation_flow(
        setup,
        Imu,
        '/sensors/imu',
        ['/sensors/imu/euler', '/sensors/imu/axis_angle'],
        lambda m: set_quat(m.orientation),
    )


def test_remapped_relative_vector_input(setup):
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped

    probe = setup
    publisher = probe.publisher(Vector3Stamped, '/robot/arm/tcp_rotation')
    quaternion = probe.collect(QuaternionStamped, '/robot/arm/tcp_rotation/quaternion')
    probe.wait_connected([publisher], [quaternion])
    msg = Vector3Stamped()
    msg.vector.x, msg.vector.y, msg.vector.z = 0.0, 0.0, 1.0
    publisher.publish(msg)
    q = quaternion.wait_count(probe, 1)[0].quaternion
    assert [q.x, q.y, q.z, q.w] == pytest.approx(list(core.rotvec_to_quat((0.0, 0.0, 1.0))))


def test_service_and_parameters_live_in_the_namespace(setup):
    from rotation_converter_interfaces.srv import Convert

    probe = setup
    client = probe.node.create_client(Convert, '/robot/rotation_converter/convert')
    request = Convert.Request(representation='rotation_vector')
    request.rotation_vector.z = 0.5
    response = probe.call(client, request)
    assert response.success and response.angle == pytest.approx(0.5)
    values = probe.get_parameters('inputs', node_name='/robot/rotation_converter')
    assert values['inputs'][1] == ['imu']
    graph = dict(probe.node.get_topic_names_and_types())
    assert '/pose/euler' not in graph and '/robot/pose/euler' not in graph
