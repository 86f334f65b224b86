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
The node's pure components, in-process: parameter table, output kinds, diagnostics, vocabulary.

The parameter table (rotation_converter.ros.settings) is the one place that
defines the parameters: config/rotation_converter.yaml and the table in
docs/node.md must say the same names, types and defaults.
"""

import os
import re

from conftest import REPO_ROOT
import pytest
from rotation_converter import messages
from rotation_converter.messages.fieldpaths import FieldPathError, parse_field_path
from rotation_converter.messages.vocabulary import (
    NoQuaternionField,
    parse_topic_path,
    QUATERNION,
    rotation_source,
    SeveralQuaternionFields,
    VECTOR,
)
from rotation_converter.ros import diagnostics, outputs, qos, settings
from rotation_converter.ros.message_classes import rclpy_field_lister
import yaml

PARAMS_FILE = os.path.join(REPO_ROOT, 'config', 'rotation_converter.yaml')
NODE_DOC = os.path.join(REPO_ROOT, 'docs', 'node.md')
DOC_ROW = re.compile(r'^\| `(\w+)` \| ([\w ]+) \| `([^`]*)` \|')


def doc_rows():
    with open(NODE_DOC, encoding='utf-8') as f:
        return {m.group(1): (m.group(2).strip(), m.group(3)) for m in map(DOC_ROW.match, f) if m}


def test_the_params_file_has_every_parameter_with_its_default():
    with open(PARAMS_FILE) as f:
        shipped = yaml.safe_load(f)['/**']['ros__parameters']
    assert list(shipped) == [spec.name for spec in settings.PARAMETERS]
    for spec in settings.PARAMETERS:
        assert shipped[spec.name] == spec.default, spec.name


def test_the_docs_table_has_every_parameter_with_its_type_and_default():
    rows = doc_rows()
    assert list(rows) == [spec.name for spec in settings.PARAMETERS]
    for spec in settings.PARAMETERS:
        type_name, default = rows[spec.name]
        assert type_name == spec.type_name, spec.name
        assert yaml.safe_load(default) == spec.default, spec.name


def test_defaults_read_into_settings():
    values = settings.from_values({})
    assert values == settings.Settings(
        euler_axes='sxyz',
        degrees=False,
        vector_input='rotation_vector',
        inputs=(),
        outputs=('euler', 'axis_angle'),
        covariance_interpretation='fixed_axes',
        qos='auto',
        output_qos='reliable',
        queue_depth=10,
    )
    spelled = settings.from_values({'euler_axes': 'ZYX', 'outputs': ['euler', 'euler']})
    assert spelled.euler_axes == 'rzyx' and spelled.outputs == ('euler',)


REFUSED = [
    ('euler_axes', 'xyzzy', 'unknown Euler axes'),
    ('vector_input', 'matrix', "vector_input 'matrix'"),
    ('outputs', ['euler', 'bogus'], "['bogus']"),
    ('inputs', ['x:'], 'TOPIC:FIELD.PATH'),
    ('inputs', ['x:poses[two].orientation'], 'is not a field name'),
    ('covariance_interpretation', 'world', 'fixed_axes'),
    ('qos', 'fast', 'auto'),
    ('output_qos', 'fast', 'reliable'),
    ('queue_depth', 0, '[1, 10000]'),
]


@pytest.mark.parametrize('name,value,needle', REFUSED, ids=[f'{n}={v!r}' for n, v, _ in REFUSED])
def test_check_refuses_with_a_reason(name, value, needle):
    reason = settings.check(name, value)
    assert reason and needle in reason, reason


def test_check_accepts_every_default():
    for spec in settings.PARAMETERS:
        assert settings.check(spec.name, spec.default) is None, spec.name


def test_inputs_entries_parse_topic_and_path():
    (plain, path) = settings.parse_inputs(['imu/data', '/model_states:pose[*].orientation'])
    assert (plain.topic, plain.path) == ('imu/data', None)
    assert path.topic == '/model_states'
    assert path.path == parse_field_path('pose[*].orientation')


def test_topic_path_parsing_is_one_rule_for_node_and_bag():
    assert parse_topic_path('/a:b.c') == ('/a', parse_field_path('b.c'))
    assert parse_topic_path('/a') == ('/a', None)
    for text in (':b', '/a:', '/a: '):
        with pytest.raises(FieldPathError, match='TOPIC or TOPIC:FIELD.PATH'):
            parse_topic_path(text)
    with pytest.raises(FieldPathError, match='is not TOPIC:PATH'):
        parse_topic_path('/a', require_path=True)


def test_rotation_source_rule():
    pose = rotation_source('geometry_msgs/PoseWithCovarianceStamped', rclpy_field_lister)
    assert pose.kind == QUATERNION and pose.path_text == 'pose.pose.orientation'
    assert pose.layout is not None and pose.covariance is pose.layout
    vector = rotation_source('geometry_msgs/msg/Vector3Stamped', rclpy_field_lister)
    assert vector.kind == VECTOR and vector.covariance is None
    introspected = rotation_source('geometry_msgs/msg/PoseArray', rclpy_field_lister)
    assert introspected.path_text == 'poses[*].orientation' and introspected.layout is None
    explicit = rotation_source(
        'nav_msgs/msg/Odometry', rclpy_field_lister, parse_field_path('pose.pose.orientation')
    )
    assert explicit.layout is not None and explicit.covariance is not None
    with pytest.raises(NoQuaternionField):
        rotation_source('std_msgs/msg/Header', rclpy_field_lister)
    with pytest.raises(SeveralQuaternionFields) as several:
        rotation_source('visualization_msgs/msg/InteractiveMarker', rclpy_field_lister)
    assert several.value.paths[0] == 'pose.orientation'


def kinds(source_type, has_interfaces=True, **values):
    source = rotation_source(source_type, rclpy_field_lister)
    found, note = outputs.output_kinds(settings.from_values(values), source, has_interfaces)
    return [kind.name for kind in found], note


def test_output_kinds_per_input():
    every = list(outputs.OUTPUT_KINDS)
    assert kinds('geometry_msgs/msg/PoseStamped') == (['euler', 'axis_angle'], None)
    names, note = kinds('geometry_msgs/msg/PoseStamped', outputs=every)
    assert names == ['euler', 'axis_angle', 'rotation_vector', 'quaternion']
    assert 'carries no rotational covariance' in note
    assert kinds('sensor_msgs/msg/Imu', outputs=every) == (every, None)
    assert kinds('geometry_msgs/msg/Vector3Stamped')[0] == ['euler', 'axis_angle', 'quaternion']
    assert kinds('geometry_msgs/msg/Vector3Stamped', vector_input='euler')[0] == [
        'axis_angle',
        'quaternion',
    ]
    assert kinds('sensor_msgs/msg/Imu', False, outputs=every)[0] == [
        'euler',
        'rotation_vector',
        'quaternion',
    ]


def report(**changes):
    values = {
        'topic': '/pose',
        'type_name': 'geometry_msgs/msg/PoseStamped',
        'field': '',
        'qos': 'reliable/volatile',
        'outputs': ('/pose/euler',),
        'status': 'converting geometry_msgs/msg/PoseStamped',
        'error': False,
        'problem': '',
        'received': 100,
        'converted': 90,
        'rejected': 10,
        'last_problem': 'NaN',
    }
    values.update(changes)
    return diagnostics.InputReport(**values)


def published(node, inputs, previous, period, stamp):
    """Return the report as a subscriber gets it: the bytes deserialized by rclpy."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message

    raw = diagnostics.diagnostic_array(node, inputs, previous, period, stamp)
    return deserialize_message(raw, DiagnosticArray)


def statuses(inputs, previous=None, period=2.0):
    node = diagnostics.NodeReport('rc', '/ns/rc', (('qos', 'auto'),), True, 'hint', 0)
    array = published(node, inputs, previous or {}, period, (3, 7))
    assert (array.header.stamp.sec, array.header.stamp.nanosec) == (3, 7)
    assert array.header.frame_id == ''
    return array.status


def test_diagnostics_levels_counts_and_rate():
    from diagnostic_msgs.msg import DiagnosticStatus

    node_status, ok = statuses([report()], {'/pose': (60, 10)})
    assert node_status.level == DiagnosticStatus.OK and node_status.hardware_id == '/ns/rc'
    assert ok.level == DiagnosticStatus.OK and ok.name == 'rc: /pose'
    values = {kv.key: kv.value for kv in ok.values}
    assert values['rate_hz'] == '20.0' and values['converted'] == '90'
    assert values['rejected'] == '10' and values['outputs'] == '/pose/euler'
    _, rejected = statuses([report()], {'/pose': (60, 9)})
    assert rejected.level == DiagnosticStatus.WARN
    _, problem = statuses([report(problem='incompatible QoS (RELIABILITY)')], {'/pose': (60, 10)})
    assert problem.level == DiagnosticStatus.WARN and 'RELIABILITY' in problem.message
    _, error = statuses([report(error=True, status='unsupported type x: skipped')])
    assert error.level == DiagnosticStatus.ERROR and error.message.startswith('unsupported')
    assert diagnostics.counts([report()]) == {'/pose': (100, 10)}


def test_diagnostics_bytes_are_what_rclpy_serializes():
    """
    Odd string lengths, non-ASCII text, many values: what rclpy makes of the same message.

    The same length and the same message back (rclpy leaves its padding bytes unset).
    """
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.serialization import deserialize_message, serialize_message

    values = (('euler_axes', 'rzyx'), ('é', 'ü1'))
    node = diagnostics.NodeReport('rc', '/ns/rc', values, True, '', 0)
    problems = {'/a': '', '/bc': 'x', '/def/ghij': 'quaternion (x, y, z, w) = (nan, 0, 0, 1)'}
    inputs = [report(topic=topic, last_problem=problem) for topic, problem in problems.items()]
    raw = diagnostics.diagnostic_array(node, inputs, {'/a': (1, 2)}, 0.5, (2**31 - 1, 999999999))
    expected = DiagnosticArray()
    expected.header.stamp.sec, expected.header.stamp.nanosec = 2**31 - 1, 999999999
    for status in diagnostics.statuses(node, inputs, {'/a': (1, 2)}, 0.5):
        expected.status.append(
            DiagnosticStatus(
                level=bytes((status.level,)),
                name=status.name,
                message=status.message,
                hardware_id=status.hardware_id,
                values=[KeyValue(key=k, value=v) for k, v in status.values],
            )
        )
    assert len(expected.status) == 4
    assert deserialize_message(raw, DiagnosticArray) == expected
    assert len(raw) == len(serialize_message(expected))


def test_node_status_warns_without_interfaces_or_after_an_internal_error():
    from diagnostic_msgs.msg import DiagnosticStatus

    for has_interfaces, errors in ((False, 0), (True, 1)):
        node = diagnostics.NodeReport('rc', '/rc', (), has_interfaces, 'build it', errors)
        (status,) = published(node, [], {}, 1.0, (0, 0)).status
        assert status.level == DiagnosticStatus.WARN
        assert status.message == ('running' if has_interfaces else 'build it')


def test_output_qos_policies():
    sensor = qos.policies_for('sensor_data')
    assert qos.output_policies('reliable', sensor) == qos.FIXED_POLICIES['reliable']
    assert qos.output_policies('best_effort', qos.FIXED_POLICIES['reliable']) == qos.MATCH_ANY
    assert qos.output_policies('input', sensor) is sensor
    assert set(messages.SUPPORTED_TYPES) >= {'sensor_msgs/msg/Imu'}
