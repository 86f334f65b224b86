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

"""Test field paths and quaternion discovery on real rclpy message classes and rosbags types."""

from geometry_msgs.msg import Pose, PoseArray
import pytest
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from rotation_converter.messages.fieldpaths import (
    FieldPathError,
    FieldStep,
    find_quaternion_paths,
    format_field_path,
    parse_field_path,
    resolve_field_path,
    typestore_field_lister,
)
from rotation_converter.messages.vocabulary import (
    NoQuaternionField,
    QUATERNION,
    rotation_source,
    SeveralQuaternionFields,
    VECTOR,
)
from rotation_converter.ros.message_classes import rclpy_field_lister

ROBOT_STATE = """
std_msgs/Header header
geometry_msgs/Pose base
geometry_msgs/Pose[] tools
float64 battery
"""


@pytest.fixture(scope='module')
def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(ROBOT_STATE, 'test_msgs/msg/RobotState'))
    return store


def test_parse_and_format_round_trip():
    assert parse_field_path('poses[2].orientation') == (
        FieldStep('poses', 2),
        FieldStep('orientation'),
    )
    assert parse_field_path('pose[*].orientation')[0].index == '*'
    for text in (
        'base.orientation',
        'poses[2].orientation',
        'pose[*].orientation',
        'a.b[0].c[*].d',
    ):
        assert format_field_path(parse_field_path(text)) == text
    for bad in ('', 'poses[x].orientation', 'a..b', '1abc', 'a[-1]'):
        with pytest.raises(FieldPathError, match='field path'):
            parse_field_path(bad)


@pytest.mark.parametrize(
    'type_name, expected',
    [
        ('geometry_msgs/msg/PoseStamped', ['pose.orientation']),
        ('nav_msgs/msg/Odometry', ['pose.pose.orientation']),
        ('sensor_msgs/msg/Imu', ['orientation']),
        ('geometry_msgs/msg/PoseArray', ['poses[*].orientation']),
        ('geometry_msgs/Quaternion', ['']),
        ('geometry_msgs/msg/Vector3Stamped', []),
    ],
)
def test_rclpy_introspection_finds_every_quaternion(type_name, expected):
    assert find_quaternion_paths(type_name, rclpy_field_lister) == expected


def test_typestore_introspection_handles_tf_and_unknown_types(typestore):
    lister = typestore_field_lister(typestore)
    assert find_quaternion_paths('tf2_msgs/msg/TFMessage', lister) == [
        'transforms[*].transform.rotation'
    ]
    assert find_quaternion_paths('test_msgs/msg/RobotState', lister) == [
        'base.orientation',
        'tools[*].orientation',
    ]
    assert find_quaternion_paths('sensor_msgs/msg/Imu', lister) == find_quaternion_paths(
        'sensor_msgs/msg/Imu', rclpy_field_lister
    )


def test_rotation_source_names_the_choices_when_there_are_several(typestore):
    lister = typestore_field_lister(typestore)
    with pytest.raises(
        SeveralQuaternionFields,
        match=r'2 geometry_msgs/msg/Quaternion fields: base.orientation, tools\[\*\].orientation',
    ) as several:
        rotation_source('test_msgs/msg/RobotState', lister)
    assert several.value.paths == ['base.orientation', 'tools[*].orientation']
    chosen = rotation_source(
        'test_msgs/msg/RobotState', lister, parse_field_path('tools[1].orientation')
    )
    assert chosen.path[0].index == 1 and chosen.kind == QUATERNION and chosen.layout is None
    imu = rotation_source('sensor_msgs/msg/Imu', lister)
    assert imu.path == (FieldStep('orientation'),) and imu.covariance is not None
    assert rotation_source('geometry_msgs/msg/Vector3', lister).kind == VECTOR
    with pytest.raises(NoQuaternionField, match='no geometry_msgs/msg/Quaternion'):
        rotation_source('std_msgs/msg/Header', lister)


def test_resolve_on_real_messages():
    msg = PoseArray(poses=[Pose(), Pose(), Pose()])
    for index, pose in enumerate(msg.poses):
        pose.orientation.z = float(index)
    every = list(resolve_field_path(msg, parse_field_path('poses[*].orientation')))
    assert [(indices, value.z) for indices, value, _owner in every] == [
        ((0,), 0.0),
        ((1,), 1.0),
        ((2,), 2.0),
    ]
    assert every[1][2] is msg.poses[1]
    ((_, value, owner),) = resolve_field_path(msg, parse_field_path('poses[2].orientation'))
    assert value.z == 2.0 and owner is msg.poses[2]
    ((_, value, owner),) = resolve_field_path(msg, parse_field_path('header'))
    assert owner is msg
    with pytest.raises(FieldPathError, match='no element 7'):
        list(resolve_field_path(msg, parse_field_path('poses[7].orientation')))
    with pytest.raises(FieldPathError, match="no field 'orientatoin'"):
        list(resolve_field_path(msg, parse_field_path('poses[0].orientatoin')))


def test_check_quaternion_path_against_definitions(typestore):
    from rotation_converter.messages.fieldpaths import check_quaternion_path

    lister = typestore_field_lister(typestore)
    for good in ('base.orientation', 'tools[*].orientation', 'tools[3].orientation'):
        check_quaternion_path('test_msgs/msg/RobotState', parse_field_path(good), lister)
    check_quaternion_path(
        'tf2_msgs/msg/TFMessage', parse_field_path('transforms[*].transform.rotation'), lister
    )
    for bad, message in (
        ('tools.orientation', r'tools is an array: say tools\[N\] or tools\[\*\]'),
        ('base[0].orientation', r'base is not an array'),
        ('base.position', 'leads to a geometry_msgs/msg/Point'),
        ('bse.orientation', "has no message field 'bse'"),
        ('battery', "has no message field 'battery'"),  # a number, not a message
    ):
        with pytest.raises(FieldPathError, match=message):
            check_quaternion_path('test_msgs/msg/RobotState', parse_field_path(bad), lister)


def test_element_header_and_child_frame(typestore):
    from rotation_converter.messages.fieldpaths import (
        element_child_frame,
        element_header,
        element_series_name,
    )

    t = typestore.types
    own = t['std_msgs/msg/Header'](
        stamp=t['builtin_interfaces/msg/Time'](sec=3, nanosec=4), frame_id='base'
    )
    transform = t['geometry_msgs/msg/TransformStamped'](
        header=own,
        child_frame_id='camera',
        transform=t['geometry_msgs/msg/Transform'](
            translation=t['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0),
            rotation=t['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )
    tf = t['tf2_msgs/msg/TFMessage'](transforms=[transform])
    assert element_header(tf, transform) is own and element_child_frame(tf, transform) == 'camera'
    pose = PoseArray(poses=[Pose()])
    assert (
        element_header(pose, pose.poses[0]) is pose.header
    )  # a Pose has no header: the message's
    assert element_header(pose, pose) is pose.header and element_child_frame(pose, pose) is None
    assert (
        element_series_name('/poses', (2,)) == '/poses[2]'
        and element_series_name('/a', (1, 0)) == '/a[1][0]'
    )


def test_element_topic_names_an_element_by_child_frame_else_by_index():
    from rotation_converter.messages.fieldpaths import element_topic

    assert element_topic('/poses', (2,)) == '/poses/element_2'
    assert element_topic('/grid/', (1, 3)) == '/grid/element_1_3'
    assert element_topic('/tf', (0,), 'base_link') == '/tf/base_link'
    assert element_topic('/tf', (0,), '/robot1/2nd-wheel') == '/tf/robot1/_2nd_wheel'
    assert element_topic('/tf', (0,), '') == '/tf/_'
