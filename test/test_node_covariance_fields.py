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
Test the node's euler_covariance output and orientation fields anywhere in a message.

One node subprocess for the module with ``outputs: [euler, euler_covariance]``
and inputs of every kind: Odometry and Imu with covariances (checked against
the core, with the Imu "-1" marker and the interpretations set live),
geometry_msgs/PoseArray found by introspection ([*]: one output set per
element) and through an explicit ``:poses[1].orientation``, a type with
several quaternions (reported once, skipped) and refused field paths.
"""

import math

from node_helpers import node_and_probe, param, set_ok
import numpy as np
import pytest
from rotation_converter import core, messages

OUTPUTS = ['euler', 'euler_covariance']
ODOM = 'cov/odom'
IMU = 'cov/imu'
POSES = 'fields/poses'  # PoseArray, introspected: poses[*].orientation
POSE_ONE = 'fields/pose_one'  # PoseArray with an explicit path
POSE_ONE_PATH = 'poses[1].orientation'
MARKER = 'fields/marker'  # InteractiveMarker: three Quaternion paths
INPUTS = [ODOM, IMU, POSES, f'{POSE_ONE}:{POSE_ONE_PATH}', MARKER]
TOLERANCE = 1e-9
QUATS = [
    (0.1, -0.3, 0.5, 0.8062257748298549),
    (0.0, 0.0, 0.0, 1.0),
    (-0.6, 0.2, 0.1, 0.7681145747868608),
]
# A rotational covariance (rad^2) with correlations, and a position block that must not leak
# into it.
ROTATION_COVARIANCE = np.array(
    [[0.010, 0.002, 0.000], [0.002, 0.020, -0.001], [0.000, -0.001, 0.030]]
)


@pytest.fixture(scope='module')
def fields_node(rclpy):
    from geometry_msgs.msg import PoseArray, Vector3Stamped
    from nav_msgs.msg import Odometry
    from rotation_converter_interfaces.msg import EulerWithCovarianceStamped
    from sensor_msgs.msg import Imu
    from visualization_msgs.msg import InteractiveMarker

    # Quoted: [ and ] are YAML flow syntax, as in
    # `ros2 run ... -p 'inputs:=["/poses:poses[1].orientation"]'`.
    quoted = ','.join(f'"{entry}"' for entry in INPUTS)
    with node_and_probe(
        rclpy,
        '-p',
        f'outputs:=[{",".join(OUTPUTS)}]',
        '-p',
        f'inputs:=[{quoted}]',
        name='node_covariance_fields',
    ) as (node, probe):
        pubs = {
            ODOM: probe.publisher(Odometry, ODOM),
            IMU: probe.publisher(Imu, IMU),
            POSES: probe.publisher(PoseArray, POSES),
            POSE_ONE: probe.publisher(PoseArray, POSE_ONE),
            MARKER: probe.publisher(InteractiveMarker, MARKER),
        }
        got = {
            (ODOM, 'euler_covariance'): probe.collect(
                EulerWithCovarianceStamped, f'/{ODOM}/euler_covariance'
            ),
            (IMU, 'euler_covariance'): probe.collect(
                EulerWithCovarianceStamped, f'/{IMU}/euler_covariance'
            ),
            (IMU, 'euler'): probe.collect(Vector3Stamped, f'/{IMU}/euler'),
            (POSE_ONE, 'euler'): probe.collect(Vector3Stamped, f'/{POSE_ONE}/euler'),
        }
        for index in range(2):
            got[POSES, index] = probe.collect(Vector3Stamped, f'/{POSES}/element_{index}/euler')
        probe.wait_connected(
            [p for topic, p in pubs.items() if topic not in (POSES, MARKER)],
            [got[ODOM, 'euler_covariance'], got[IMU, 'euler_covariance'], got[POSE_ONE, 'euler']],
        )
        # Element topics appear with the first message that has the element.
        probe.spin_until(
            lambda: pubs[POSES].get_subscription_count() > 0,
            what='the node to subscribe to PoseArray',
        )
        yield probe, node, pubs, got


def odometry(q, index):
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.header.stamp.sec, msg.header.stamp.nanosec = 500 + index, 42
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = q
    full = np.diag([0.5, 0.6, 0.7, 0.0, 0.0, 0.0])
    full[3:, 3:] = ROTATION_COVARIANCE
    full[0, 3] = full[3, 0] = 0.05  # position-rotation correlation: outside the rotational block
    msg.pose.covariance = full.reshape(36).tolist()
    return msg


def imu(q, covariance):
    from sensor_msgs.msg import Imu

    msg = Imu()
    msg.header.frame_id = 'imu_link'
    o = msg.orientation
    o.x, o.y, o.z, o.w = q
    msg.orientation_covariance = [float(c) for c in covariance]
    return msg


def assert_matches_core(
    msg, q, covariance, axes='sxyz', degrees=False, interpretation='fixed_axes'
):
    angles, expected = core.euler_covariance(
        q, covariance, axes, degrees, interpretation=interpretation
    )
    assert [msg.angles.x, msg.angles.y, msg.angles.z] == pytest.approx(list(angles), abs=TOLERANCE)
    assert msg.axes == core.euler_convention(axes).name and msg.degrees is degrees
    assert list(msg.covariance) == pytest.approx(
        list(np.asarray(expected).reshape(9)), rel=1e-9, abs=1e-15, nan_ok=True
    )


def test_odometry_euler_covariance_is_the_core_propagation_of_the_rotational_block(fields_node):
    probe, _, pubs, got = fields_node
    received = got[ODOM, 'euler_covariance']
    for index, q in enumerate(QUATS):
        pubs[ODOM].publish(odometry(q, index))
    received.wait_count(probe, len(QUATS))
    for index, (q, msg) in enumerate(zip(QUATS, received)):
        assert_matches_core(msg, q, ROTATION_COVARIANCE)
        assert msg.header.frame_id == 'odom' and (
            msg.header.stamp.sec,
            msg.header.stamp.nanosec,
        ) == (500 + index, 42)
        assert np.all(np.isfinite(msg.covariance)) and msg.covariance[0] > 0


def test_imu_markers_are_not_available_and_interpretations_and_degrees_apply_live(fields_node):
    probe, _, pubs, got = fields_node
    received, euler = got[IMU, 'euler_covariance'], got[IMU, 'euler']
    q = QUATS[2]
    marker = [-1.0] + [0.0] * 8
    for covariance in (marker, [0.0] * 9, ROTATION_COVARIANCE.reshape(9)):
        pubs[IMU].publish(imu(q, covariance))
    received.wait_count(probe, 3)
    euler.wait_count(probe, 3)
    for msg in received[:2]:  # "-1": no estimate; all zeros: unknown; never zero uncertainty
        assert all(math.isnan(c) for c in msg.covariance), list(msg.covariance)
        assert [msg.angles.x, msg.angles.y, msg.angles.z] == pytest.approx(
            list(core.quat_to_euler(q)), abs=TOLERANCE
        )
    assert_matches_core(received[2], q, ROTATION_COVARIANCE)
    assert received[2].header.frame_id == 'imu_link'
    fixed = np.array(received[2].covariance)
    results = {}
    try:
        for interpretation, axes, degrees in (('body_axes', 'sxyz', False), ('rpy', 'rzyx', True)):
            set_ok(probe, 'covariance_interpretation', interpretation)
            set_ok(probe, 'euler_axes', axes)
            set_ok(probe, 'degrees', degrees)
            received.clear()
            pubs[IMU].publish(imu(q, ROTATION_COVARIANCE.reshape(9)))
            received.wait_count(probe, 1)
            assert_matches_core(received[0], q, ROTATION_COVARIANCE, axes, degrees, interpretation)
            results[interpretation] = np.array(received[0].covariance)
    finally:
        set_ok(probe, 'covariance_interpretation', 'fixed_axes')
        set_ok(probe, 'euler_axes', 'sxyz')
        set_ok(probe, 'degrees', False)
    assert not np.allclose(
        results['body_axes'], fixed
    )  # the interpretation matters away from identity
    (result,) = probe.set_parameters(param('covariance_interpretation', 'world'))
    assert not result.successful and 'fixed_axes' in result.reason, result.reason


def test_pose_array_by_introspection_publishes_one_output_set_per_element(fields_node):
    from geometry_msgs.msg import Pose, PoseArray

    probe, node, pubs, got = fields_node
    msg = PoseArray()
    msg.header.frame_id = 'map'
    msg.header.stamp.sec = 77
    for q in QUATS[:2]:
        pose = Pose()
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = q
        msg.poses.append(pose)

    def arrived():
        pubs[POSES].publish(msg)
        probe.spin_for(0.1)
        return all(got[POSES, index] for index in range(2))

    probe.spin_until(arrived, what='the element outputs of the PoseArray')
    for index, q in enumerate(QUATS[:2]):
        out = got[POSES, index][0]
        assert [out.vector.x, out.vector.y, out.vector.z] == pytest.approx(
            list(core.quat_to_euler(q)), abs=TOLERANCE
        )
        assert out.header.frame_id == 'map' and out.header.stamp.sec == 77  # the message's header
    graph = dict(probe.node.get_topic_names_and_types())
    assert f'/{POSES}/element_2/euler' not in graph
    assert not any(
        name.startswith(f'/{POSES}/') and name.endswith('/euler_covariance') for name in graph
    )
    needle = (
        f'/{POSES}: geometry_msgs/msg/PoseArray at poses[*].orientation '
        'carries no rotational covariance'
    )
    assert node.output().count(needle) == 1, node.output()


def test_explicit_field_path_converts_that_element(fields_node):
    from geometry_msgs.msg import Pose, PoseArray

    probe, _, pubs, got = fields_node
    received = got[POSE_ONE, 'euler']
    msg = PoseArray()
    for q in QUATS:
        pose = Pose()
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = q
        msg.poses.append(pose)
    short = PoseArray(poses=[msg.poses[0]])  # no poses[1]: dropped, counted, the node goes on
    pubs[POSE_ONE].publish(short)
    pubs[POSE_ONE].publish(msg)
    received.wait_count(probe, 1)
    probe.spin_for(0.2)
    assert len(received) == 1
    v = received[0].vector
    assert [v.x, v.y, v.z] == pytest.approx(list(core.quat_to_euler(QUATS[1])), abs=TOLERANCE)


def test_type_with_several_quaternions_is_reported_once_with_the_paths(fields_node):
    from visualization_msgs.msg import InteractiveMarker

    probe, node, pubs, _ = fields_node
    pubs[MARKER].publish(InteractiveMarker())
    needle = (
        f'/{MARKER}: visualization_msgs/msg/InteractiveMarker has 3 geometry_msgs/Quaternion '
        f'fields; choose one in inputs as /{MARKER}:PATH, PATH one of: pose.orientation, '
        'controls[*].orientation, controls[*].markers[*].pose.orientation'
    )
    probe.spin_until(lambda: needle in node.output(), what='the several-quaternions error')
    probe.spin_for(1.0)  # several discovery periods
    assert node.output().count(needle) == 1, node.output()
    assert not any(
        name.startswith(f'/{MARKER}/') for name in dict(probe.node.get_topic_names_and_types())
    )


BAD_INPUTS = [
    (['x:poses[two].orientation'], 'is not a field name'),
    (['x:'], 'TOPIC:FIELD.PATH'),
    ([f'{POSES}:poses.orientation'], 'poses is an array'),  # checked against the type in the graph
    ([f'{POSES}:poses[*].position'], 'geometry_msgs/msg/Point'),
    ([POSES, f'{POSES}:poses[0].orientation'], 'given twice'),
]


@pytest.mark.parametrize('value,needle', BAD_INPUTS, ids=[repr(v) for v, _ in BAD_INPUTS])
def test_bad_field_paths_are_refused_with_a_reason(fields_node, value, needle):
    probe = fields_node[0]
    (result,) = probe.set_parameters(param('inputs', value))
    assert not result.successful
    assert needle in result.reason, result.reason
    assert probe.get_parameters('inputs')['inputs'][1] == INPUTS


def test_inputs_of_types_without_covariance_publish_no_euler_covariance(fields_node):
    probe = fields_node[0]
    graph = dict(probe.node.get_topic_names_and_types())
    assert graph[f'/{ODOM}/euler_covariance'] == [
        'rotation_converter_interfaces/msg/EulerWithCovarianceStamped'
    ]
    assert f'/{POSE_ONE}/euler_covariance' not in graph
    assert f'/{POSE_ONE}/euler' in graph
    assert (
        messages.layout_for('geometry_msgs/msg/PoseArray') is None
    )  # really found by introspection


def test_node_log_names_the_introspected_paths(fields_node):
    node = fields_node[1]
    output = node.output()
    assert f'/{POSES} (geometry_msgs/msg/PoseArray at poses[*].orientation' in output, output
    assert f'/{POSE_ONE} (geometry_msgs/msg/PoseArray at {POSE_ONE_PATH}' in output, output
    assert f'/{POSES}: new element -> /{POSES}/element_0/' in output, output
