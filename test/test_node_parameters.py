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
Parameters: descriptors, the shipped params file, live changes (valid, refused), their effect.

Live changes go through /rotation_converter/set_parameters (rcl_interfaces
SetParameters), which is what `ros2 param set` calls.  One node subprocess
for the module; each test puts back what it changed.
"""

from node_helpers import installed_params_file, node_and_probe, param, Probe, set_ok, start_node
import pytest
from rotation_converter import core
import yaml

PARAMS_FILE = installed_params_file()
# Parameters every rclpy node has; not the node's own.
RCLPY_PARAMETERS = {'use_sim_time', 'start_type_description_service'}
TOLERANCE = 1e-9
QUAT = (0.1, -0.3, 0.5, 0.8062257748298549)


def shipped_defaults():
    with open(PARAMS_FILE) as f:
        return yaml.safe_load(f)['/**']['ros__parameters']


@pytest.fixture(scope='module')
def pose_node(rclpy):
    from geometry_msgs.msg import PoseStamped, Vector3Stamped

    with node_and_probe(rclpy, name='node_parameters') as (node, probe):
        pose = probe.publisher(PoseStamped, 'pose')
        euler = probe.collect(Vector3Stamped, '/pose/euler')
        probe.wait_connected([pose], [euler])
        yield probe, node, pose, euler


def publish_pose(pose_publisher, q=QUAT):
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = q
    pose_publisher.publish(msg)


def euler_now(pose_node):
    """Publish QUAT on pose and return the next /pose/euler values."""
    probe, _, pose, euler = pose_node
    euler.clear()
    publish_pose(pose)
    euler.wait_count(probe, 1)
    v = euler[0].vector
    return [v.x, v.y, v.z]


def test_shipped_params_file_lists_every_parameter_with_its_default(pose_node):
    probe = pose_node[0]
    from rcl_interfaces.srv import ListParameters

    client = probe.node.create_client(ListParameters, '/rotation_converter/list_parameters')
    declared = set(probe.call(client, ListParameters.Request()).result.names) - RCLPY_PARAMETERS
    defaults = shipped_defaults()
    assert set(defaults) == declared
    values = probe.get_parameters(*sorted(declared))
    assert set(values) == declared
    for name, (_type, value) in values.items():
        assert value == defaults[name], name


def test_descriptors_describe_and_constrain(pose_node):
    probe = pose_node[0]
    from rcl_interfaces.srv import DescribeParameters

    client = probe.node.create_client(
        DescribeParameters, '/rotation_converter/describe_parameters'
    )
    names = sorted(shipped_defaults())
    descriptors = {
        d.name: d for d in probe.call(client, DescribeParameters.Request(names=names)).descriptors
    }
    for name in names:
        assert descriptors[name].description, name
    for name in ('euler_axes', 'vector_input', 'outputs', 'qos', 'inputs'):
        assert descriptors[name].additional_constraints, name
    assert 'rzyx' in descriptors['euler_axes'].additional_constraints
    (depth_range,) = descriptors['queue_depth'].integer_range
    assert (depth_range.from_value, depth_range.to_value) == (1, 10000)


def test_params_file_is_loaded(rclpy, tmp_path):
    """--params-file: the shipped file, then one with other values, on nodes in own namespaces."""
    custom = tmp_path / 'custom.yaml'
    custom.write_text(
        yaml.safe_dump(
            {
                '/**': {
                    'ros__parameters': {
                        'euler_axes': 'rzyx',
                        'degrees': True,
                        'vector_input': 'euler',
                        'inputs': ['imu/data'],
                        'outputs': ['euler', 'quaternion'],
                        'qos': 'reliable',
                        'output_qos': 'best_effort',
                        'queue_depth': 42,
                    }
                }
            }
        )
    )
    probe = Probe(rclpy, 'test_params_file')
    nodes = []
    try:
        for namespace, path in (('/shipped', PARAMS_FILE), ('/custom', str(custom))):
            node = start_node(
                '-r',
                f'__ns:={namespace}',
                '--params-file',
                path,
                name=f'params{namespace.replace("/", "_")}',
            )
            nodes.append(node)
            probe.node_process = node
            with open(path) as f:
                expected = yaml.safe_load(f)['/**']['ros__parameters']
            values = probe.get_parameters(
                *sorted(expected), node_name=f'{namespace}/rotation_converter'
            )
            assert set(values) == set(expected), namespace
            for name, value in expected.items():
                assert values[name][1] == value, (namespace, name)
    finally:
        probe.close()
        for node in nodes:
            node.close()


def test_euler_axes_and_degrees_change_live(pose_node):
    probe = pose_node[0]
    assert euler_now(pose_node) == pytest.approx(list(core.quat_to_euler(QUAT)), abs=TOLERANCE)
    set_ok(probe, 'euler_axes', 'rzyx')
    expected = core.quat_to_euler(QUAT, 'rzyx')
    assert euler_now(pose_node) == pytest.approx(list(expected), abs=TOLERANCE)
    set_ok(probe, 'degrees', True)
    assert euler_now(pose_node) == pytest.approx(
        list(core.quat_to_euler(QUAT, 'rzyx', True)), abs=1e-7
    )
    set_ok(probe, 'euler_axes', 'XYZ')  # scipy's spelling of rxyz
    assert euler_now(pose_node) == pytest.approx(
        list(core.quat_to_euler(QUAT, 'rxyz', True)), abs=1e-7
    )
    set_ok(probe, 'euler_axes', 'sxyz')
    set_ok(probe, 'degrees', False)
    assert euler_now(pose_node) == pytest.approx(list(core.quat_to_euler(QUAT)), abs=TOLERANCE)


INVALID = [
    ('euler_axes', 'xyzzy', 'unknown Euler axes'),
    ('euler_axes', 5, 'type'),
    ('degrees', 'yes', 'type'),
    ('vector_input', 'matrix', 'vector_input'),
    ('outputs', ['euler', 'bogus'], 'bogus'),
    ('inputs', ['bad name!'], 'bad name!'),
    ('qos', 'fast', 'qos'),
    ('queue_depth', 0, ''),
    ('queue_depth', 100001, ''),
]


@pytest.mark.parametrize('name,value,needle', INVALID, ids=[f'{n}={v!r}' for n, v, _ in INVALID])
def test_invalid_values_are_refused_and_the_old_value_stays(pose_node, name, value, needle):
    probe = pose_node[0]
    before = probe.get_parameters(name)[name]
    (result,) = probe.set_parameters(param(name, value))
    assert not result.successful
    assert result.reason and needle in result.reason, result.reason
    assert probe.get_parameters(name)[name] == before
    assert euler_now(pose_node) == pytest.approx(list(core.quat_to_euler(QUAT)), abs=TOLERANCE)


def test_outputs_change_live(pose_node):
    from geometry_msgs.msg import Vector3Stamped

    probe, _, pose, _ = pose_node
    rotvec = probe.collect(Vector3Stamped, '/pose/rotation_vector')
    set_ok(probe, 'outputs', ['euler', 'rotation_vector'])
    probe.wait_connected([], [rotvec])
    probe.spin_until(
        lambda: '/pose/axis_angle' not in dict(probe.node.get_topic_names_and_types()),
        what='/pose/axis_angle to go away',
    )
    publish_pose(pose)
    rotvec.wait_count(probe, 1)
    v = rotvec[0].vector
    expected = core.quat_to_rotation_vector(QUAT)
    assert [v.x, v.y, v.z] == pytest.approx(list(expected), abs=TOLERANCE)
    set_ok(probe, 'outputs', ['euler', 'axis_angle'])
    probe.spin_until(
        lambda: '/pose/axis_angle' in dict(probe.node.get_topic_names_and_types()),
        what='/pose/axis_angle to come back',
    )


def test_vector_input_change_live(pose_node):
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped

    probe = pose_node[0]
    vector = probe.publisher(Vector3Stamped, 'vector')
    quaternion = probe.collect(QuaternionStamped, '/vector/quaternion')
    probe.wait_connected([vector], [quaternion])
    angles = (0.2, -0.4, 1.1)
    msg = Vector3Stamped()
    msg.vector.x, msg.vector.y, msg.vector.z = angles
    vector.publish(msg)
    quaternion.wait_count(probe, 1)
    set_ok(probe, 'vector_input', 'euler')
    set_ok(probe, 'degrees', True)
    probe.spin_until(
        lambda: '/vector/euler' not in dict(probe.node.get_topic_names_and_types()),
        what='/vector/euler to go away (the vector holds Euler angles now)',
    )
    vector.publish(msg)
    quaternion.wait_count(probe, 2)
    for got, expected in (
        (quaternion[0], core.rotation_vector_to_quat(angles)),
        (quaternion[1], core.euler_to_quat(angles, 'sxyz', True)),
    ):
        q = got.quaternion
        assert [q.x, q.y, q.z, q.w] == pytest.approx(list(expected), abs=TOLERANCE)
    set_ok(probe, 'vector_input', 'rotation_vector')
    set_ok(probe, 'degrees', False)


def test_inputs_change_live(pose_node):
    from geometry_msgs.msg import Vector3Stamped
    from sensor_msgs.msg import Imu

    probe = pose_node[0]
    imu = probe.publisher(Imu, 'extra/imu')
    euler = probe.collect(Vector3Stamped, '/extra/imu/euler')
    set_ok(probe, 'inputs', ['extra/imu'])
    probe.wait_connected([imu], [euler])
    msg = Imu()
    msg.header.frame_id = 'imu_link'
    o = msg.orientation
    o.x, o.y, o.z, o.w = QUAT
    imu.publish(msg)
    euler.wait_count(probe, 1)
    assert euler[0].header.frame_id == 'imu_link'
    set_ok(probe, 'inputs', [])  # rclpy makes [] a BYTE_ARRAY: the node takes any empty array
    probe.spin_until(
        lambda: imu.get_subscription_count() == 0, what='the imu subscription to go away'
    )


def test_qos_and_queue_depth_change_live(pose_node):
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.qos import ReliabilityPolicy

    probe, _, pose, _ = pose_node

    def node_subscription_reliability():
        infos = [
            i
            for i in probe.node.get_subscriptions_info_by_topic('/pose')
            if i.node_name == 'rotation_converter'
        ]
        return infos[0].qos_profile.reliability if len(infos) == 1 else None

    assert (
        node_subscription_reliability() == ReliabilityPolicy.RELIABLE
    )  # auto, matching our publisher
    set_ok(probe, 'qos', 'best_effort')
    set_ok(probe, 'queue_depth', 50)
    probe.spin_until(
        lambda: node_subscription_reliability() == ReliabilityPolicy.BEST_EFFORT,
        what='a best-effort subscription',
    )
    from rclpy.qos import qos_profile_sensor_data

    euler = probe.collect(Vector3Stamped, '/pose/euler', qos_profile_sensor_data)
    probe.wait_connected([pose], [euler])
    probe.spin_until(
        lambda: (publish_pose(pose), probe.spin_for(0.1), len(euler))[-1],
        what='an Euler output over best effort',
    )
    set_ok(probe, 'qos', 'auto')
    set_ok(probe, 'queue_depth', 10)
    probe.spin_until(
        lambda: node_subscription_reliability() == ReliabilityPolicy.RELIABLE,
        what='the reliable subscription back',
    )
    probe.wait_connected(
        [pose], [pose_node[3]]
    )  # the module's reliable /pose/euler subscription reconnects
    assert euler_now(pose_node) == pytest.approx(list(core.quat_to_euler(QUAT)), abs=TOLERANCE)


def test_degrees_covers_every_angle(pose_node):
    """Check degrees: Euler angles, axis-angle angles, rotation vectors, out and in (vectors)."""
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
    from rotation_converter_interfaces.msg import AxisAngleStamped

    probe, _, pose, _ = pose_node
    axis_angle = probe.collect(AxisAngleStamped, '/pose/axis_angle')
    rotvec = probe.collect(Vector3Stamped, '/pose/rotation_vector')
    vector = probe.publisher(Vector3Stamped, 'vector')
    quaternion = probe.collect(QuaternionStamped, '/vector/quaternion')
    set_ok(probe, 'outputs', ['euler', 'axis_angle', 'rotation_vector'])
    set_ok(probe, 'degrees', True)
    try:
        probe.wait_connected([pose, vector], [axis_angle, rotvec, quaternion])
        assert euler_now(pose_node) == pytest.approx(list(core.quat_to_euler(QUAT, 'sxyz', True)))
        axis_angle.wait_count(probe, 1)
        rotvec.wait_count(probe, 1)
        axis, angle = core.quat_to_axis_angle(QUAT, True)
        a = axis_angle[-1]
        assert [a.axis.x, a.axis.y, a.axis.z, a.angle] == pytest.approx(list(axis) + [angle])
        assert angle > 3.2  # degrees, not radians
        v = rotvec[-1].vector
        assert [v.x, v.y, v.z] == pytest.approx(list(core.quat_to_rotation_vector(QUAT, True)))
        msg = Vector3Stamped()
        msg.vector.x, msg.vector.y, msg.vector.z = (
            30.0,
            -45.0,
            60.0,
        )  # a rotation vector in degrees
        vector.publish(msg)
        q = quaternion.wait_count(probe, 1)[-1].quaternion
        assert [q.x, q.y, q.z, q.w] == pytest.approx(
            list(core.rotation_vector_to_quat((30.0, -45.0, 60.0), True)), abs=TOLERANCE
        )
    finally:
        set_ok(probe, 'degrees', False)
        set_ok(probe, 'outputs', ['euler', 'axis_angle'])
