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
Bag tool: orientation covariance to Euler std/covariance; orientations in any message type.

Real bags written with rosbags' Writer (custom types registered in the bag),
the command run as a subprocess; expected values come from the core.
"""

import math
from pathlib import Path
import subprocess
import sys

from bag_helpers import (
    header,
    imu,
    odometry,
    one_line_error,
    pose,
    quat,
    quat_of,
    read_csv,
    run_bag,
    STORE,
    T,
    vec,
    write_bag,
)
from conftest import REPO_ROOT
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rotation_converter import core, messages
from rotation_converter.bag import BagError, read_orientations, reading, selection
from rotation_converter.bag.definitions import (
    EULER_WITH_COVARIANCE_STAMPED_MSG,
    EULER_WITH_COVARIANCE_STAMPED_TYPE,
)
from rotation_converter.messages import batch
from rotation_converter.messages.fieldpaths import parse_field_path
from rotation_converter.messages.vocabulary import QUATERNION

REPO = Path(REPO_ROOT)
BASE_SEC = 1_700_000_000
S2 = math.sqrt(0.5)
# Covariance test samples (quaternion, 3x3 rotational covariance in rad^2).
SPD = np.array([[0.010, 0.002, -0.001], [0.002, 0.020, 0.003], [-0.001, 0.003, 0.040]])
MARKER = np.array([[-1.0, 0, 0], [0, 0, 0], [0, 0, 0]])
ZERO = np.zeros((3, 3))
GENERIC = tuple(core.euler_to_quat([0.3, -0.2, 2.5]).tolist())
LOCK = (0.0, S2, 0.0, S2)  # pitch +90: gimbal lock
COV_SAMPLES = [
    ((0.0, 0.0, 0.0, 1.0), SPD),
    (GENERIC, SPD * 3),
    (GENERIC, MARKER),  # Imu: "no orientation estimate"
    ((0.0, 0.0, S2, S2), ZERO),  # "unknown"
    (LOCK, SPD),
    ((math.nan,) * 4, SPD),  # a bad sample
]


def _pose_covariance(cov3):
    """
    Return a 6x6 pose covariance whose rotational block is ``cov3``.

    The other (translation, cross) entries hold values that must be ignored.
    """
    full = np.arange(36.0).reshape(6, 6) * 1e-3
    full[3:, 3:] = cov3
    return full.reshape(36)


def _imu(header, q, cov3):
    # The rates' covariances are not the orientation's: they must not be read.
    return imu(header, q, cov3, other_covariance=np.full(9, 0.5))


def _odometry(header, q, cov3):
    return odometry(header, q, _pose_covariance(cov3), twist_covariance=np.ones(36))


def _tool(name, q):
    return T['test_msgs/msg/Tool'](name=name, pose=pose(q))


TOOL_QUATS = [(0.0, 0.0, S2, S2), GENERIC, (1.0, 0.0, 0.0, 0.0)]
MODEL_QUATS = [(0.0, 0.0, 0.0, 1.0), (0.0, 0.0, S2, S2)]


def messages_of_test_bag():
    """(topic, type, receive ns, message) in receive order."""
    out = []
    for i, (q, cov) in enumerate(COV_SAMPLES):
        receive = (BASE_SEC + i) * 10**9 + 7
        imu_header = header(BASE_SEC + i, 11 + i, 'imu_link')
        out.append(('/imu', 'sensor_msgs/msg/Imu', receive, _imu(imu_header, q, cov)))
        odom_cov = (
            SPD if np.array_equal(cov, MARKER) else cov
        )  # the -1 marker is Imu's, not Odometry's
        out.append(
            (
                '/odom',
                'nav_msgs/msg/Odometry',
                receive + 1,
                _odometry(header(BASE_SEC + i, 11 + i, 'odom'), q, odom_cov),
            )
        )
        out.append(
            (
                '/pose',
                'geometry_msgs/msg/PoseStamped',
                receive + 2,
                T['geometry_msgs/msg/PoseStamped'](
                    header=header(BASE_SEC + i, 0, 'map'), pose=pose(q)
                ),
            )
        )
        tools = [_tool(f't{k}', TOOL_QUATS[(k + i) % len(TOOL_QUATS)]) for k in range(2)]
        out.append(
            (
                '/robot_state',
                'test_msgs/msg/RobotState',
                receive + 3,
                T['test_msgs/msg/RobotState'](
                    header=header(BASE_SEC + i, 3, 'base'), base=pose(q), tools=tools, battery=0.5
                ),
            )
        )
        out.append(
            (
                '/gripper',
                'test_msgs/msg/Gripper',
                receive + 4,
                T['test_msgs/msg/Gripper'](
                    header=header(BASE_SEC + i, 4, 'gripper'), tool=_tool('g', q), opening=0.1
                ),
            )
        )
        out.append(
            (
                '/model_states',
                'test_msgs/msg/ModelStates',
                receive + 5,
                T['test_msgs/msg/ModelStates'](
                    name=['a', 'b'], pose=[pose(MODEL_QUATS[0]), pose(q)]
                ),
            )
        )
        count = 3 if i % 2 == 0 else 2  # every other message is too short for poses[2]
        out.append(
            (
                '/poses',
                'geometry_msgs/msg/PoseArray',
                receive + 6,
                T['geometry_msgs/msg/PoseArray'](
                    header=header(BASE_SEC + i, 6, 'map'),
                    poses=[pose(TOOL_QUATS[k % 3]) for k in range(count)],
                ),
            )
        )
        # TF with a different stamp per transform: each row must take its transform's header.
        out.append(
            (
                '/tf',
                'tf2_msgs/msg/TFMessage',
                receive + 8,
                T['tf2_msgs/msg/TFMessage'](
                    transforms=[
                        T['geometry_msgs/msg/TransformStamped'](
                            header=header(
                                BASE_SEC + i, 100 + k, 'odom' if k == 0 else 'base_link'
                            ),
                            child_frame_id=child,
                            transform=T['geometry_msgs/msg/Transform'](
                                translation=vec((1, 2, 3)), rotation=quat(rot)
                            ),
                        )
                        for k, (child, rot) in enumerate((('base_link', q), ('camera', GENERIC)))
                    ]
                ),
            )
        )
    return out


@pytest.fixture(scope='module', params=['sqlite3', 'mcap'])
def bag(request, tmp_path_factory):
    return write_bag(
        tmp_path_factory.mktemp('bags') / f'covariance_{request.param}',
        request.param,
        messages_of_test_bag(),
    )


def expected_covariance(topic, axes='sxyz', degrees=True, interpretation='fixed_axes'):
    """Return the quaternions and 3x3 covariances written on a topic and their Euler covariance."""
    msgs = [m for t, _ty, _r, m in messages_of_test_bag() if t == topic]
    layout = messages.ORIENTATION_LAYOUTS[
        'sensor_msgs/msg/Imu' if topic == '/imu' else 'nav_msgs/msg/Odometry'
    ]
    quats = np.array([quat_of(m, layout) for m in msgs])
    covs = np.array([messages.rotation_covariance_of(m, layout) for m in msgs])
    canonical = core.quat_canonical(quats, invalid='nan')
    _angles, cov = core.euler_covariance(
        canonical, covs, axes, degrees, interpretation=interpretation, invalid='nan'
    )
    return quats, covs, cov


# ---- covariance ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    'axes, interpretation', [('sxyz', 'fixed_axes'), ('rzyx', 'body_axes'), ('szxz', 'rpy')]
)
def test_csv_std_columns_match_the_core(bag, tmp_path, axes, interpretation):
    out = tmp_path / 'cov.csv'
    result = run_bag(
        bag,
        '--topics',
        '/imu',
        '/odom',
        '/pose',
        '--covariance',
        '--covariance-interpretation',
        interpretation,
        '--axes',
        axes,
        '--degrees',
        '--csv',
        out,
    )
    assert result.returncode == 0, result.stderr
    rows = read_csv(out)
    names = core.euler_angle_names(axes)
    std_names = [f'{name}_std' for name in names]
    assert list(rows[0]) == [
        'topic',
        'header_stamp',
        'receive_time',
        'frame_id',
        *names,
        *std_names,
        'gimbal_lock',
    ]
    if axes == 'sxyz':
        assert std_names == ['roll_std', 'pitch_std', 'yaw_std']
    for topic in ('/imu', '/odom'):
        mine = [r for r in rows if r['topic'] == topic]
        _q, _covs, cov = expected_covariance(topic, axes, True, interpretation)
        want = np.sqrt(np.diagonal(cov, axis1=1, axis2=2))
        got = np.array([[float(r[name]) for name in std_names] for r in mine])
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0, equal_nan=True)
    imu = [r for r in rows if r['topic'] == '/imu']
    assert [imu[2][n] for n in std_names] == ['nan'] * 3  # -1 marker: not available, not zero
    assert [imu[3][n] for n in std_names] == ['nan'] * 3  # all zeros: unknown
    assert [imu[5][n] for n in std_names] == ['nan'] * 3  # NaN quaternion
    assert float(imu[0][std_names[0]]) > 0
    if (
        interpretation == 'fixed_axes'
    ):  # pitch +90 locks sxyz and rzyx (their middle angle is pitch)
        assert imu[4]['gimbal_lock'] == '1'
        assert imu[4][std_names[0]] == 'inf' and imu[4][std_names[2]] == 'inf'
        assert math.isfinite(float(imu[4][std_names[1]]))
    odom = [r for r in rows if r['topic'] == '/odom']
    assert math.isfinite(float(odom[2][std_names[1]]))  # Odometry has no -1 marker case here: SPD
    pose = [r for r in rows if r['topic'] == '/pose']
    assert all(r[n] == 'nan' for r in pose for n in std_names)  # PoseStamped carries no covariance


def test_fixed_axes_std_in_radians_by_hand(bag):
    """Identity attitude, fixed axes: the Euler covariance is the covariance (sxyz, radians)."""
    series = read_orientations(bag, topics=['/imu'], covariance=True)['/imu']
    np.testing.assert_allclose(series.covariance[0], SPD, atol=1e-15)
    np.testing.assert_allclose(series.std[0], np.sqrt(np.diag(SPD)), atol=1e-15)
    assert series.std_columns == ('roll_std', 'pitch_std', 'yaw_std')
    assert np.isinf(series.std[4, 0]) and np.isinf(series.std[4, 2])


def test_out_bag_euler_covariance_messages(bag, tmp_path):
    out = tmp_path / 'with_cov'
    result = run_bag(
        bag, '--topics', '/imu', '/odom', '/pose', '--covariance', '--degrees', '--out-bag', out
    )
    assert result.returncode == 0, result.stderr
    with AnyReader([out]) as reader:
        topics = {c.topic: c for c in reader.connections}
        assert topics['/imu/euler_covariance'].msgtype == EULER_WITH_COVARIANCE_STAMPED_TYPE
        assert 'float64[9] covariance' in topics['/imu/euler_covariance'].msgdef.data
        assert '/odom/euler_covariance' in topics and '/pose/euler_covariance' not in topics
        got = {}
        for conn, timestamp, data in reader.messages():
            if conn.topic.endswith('/euler_covariance'):
                got.setdefault(conn.topic, []).append(
                    (timestamp, reader.deserialize(data, conn.msgtype))
                )
    for topic in ('/imu', '/odom'):
        written = [(r, m) for t, _ty, r, m in messages_of_test_bag() if t == topic]
        msgs = got[f'{topic}/euler_covariance']
        assert [ts for ts, _ in msgs] == [r for r, _ in written]
        assert [
            (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) for _, m in msgs
        ] == [(w.header.stamp.sec, w.header.stamp.nanosec, w.header.frame_id) for _, w in written]
        assert {(m.axes, m.degrees) for _, m in msgs} == {('sxyz', True)}
        quats, _covs, cov = expected_covariance(topic)
        np.testing.assert_allclose(
            np.array([m.covariance for _, m in msgs]),
            cov.reshape(-1, 9),
            rtol=1e-12,
            equal_nan=True,
        )
        angles = core.quat_to_euler(quats, 'sxyz', True, invalid='nan')
        np.testing.assert_allclose(
            [(m.angles.x, m.angles.y, m.angles.z) for _, m in msgs],
            angles,
            atol=1e-9,
            equal_nan=True,
        )
    assert (
        EULER_WITH_COVARIANCE_STAMPED_MSG
        == (REPO / 'rotation_converter_interfaces/msg/EulerWithCovarianceStamped.msg').read_text()
    )


@pytest.mark.parametrize('little_endian', [True, False])
def test_cdr_covariance_matches_rosbags(little_endian):
    cov3 = [SPD, MARKER, ZERO, SPD * 2]
    quats = [q for q, _c in COV_SAMPLES[:4]]
    by_type = {
        'sensor_msgs/msg/Imu': [
            _imu(header(1, i, 'i' * i), q, c) for i, (q, c) in enumerate(zip(quats, cov3))
        ],
        'nav_msgs/msg/Odometry': [
            _odometry(header(1, i, 'o'), q, c) for i, (q, c) in enumerate(zip(quats, cov3))
        ],
        'geometry_msgs/msg/PoseWithCovariance': [
            T['geometry_msgs/msg/PoseWithCovariance'](pose=pose(q), covariance=_pose_covariance(c))
            for q, c in zip(quats, cov3)
        ],
        'geometry_msgs/msg/PoseWithCovarianceStamped': [
            T['geometry_msgs/msg/PoseWithCovarianceStamped'](
                header=header(2, i, 'p' * (i % 2)),
                pose=T['geometry_msgs/msg/PoseWithCovariance'](
                    pose=pose(q), covariance=_pose_covariance(c)
                ),
            )
            for i, (q, c) in enumerate(zip(quats, cov3))
        ],
    }
    for type_name, msgs in by_type.items():
        layout = messages.ORIENTATION_LAYOUTS[type_name]
        raws = [
            bytes(STORE.serialize_cdr(m, type_name, little_endian=little_endian)) for m in msgs
        ]
        for subset in (
            raws,
            raws[:1],
            [raws[1]] * 3,
        ):  # mixed sizes, one, all alike (the vectorized path)
            decoded = batch.decode(subset, type_name, covariance=True)
            back = [STORE.deserialize_cdr(raw, type_name) for raw in subset]
            np.testing.assert_array_equal(
                decoded.covariance, [messages.rotation_covariance_of(m, layout) for m in back]
            )
            np.testing.assert_array_equal(
                decoded.values, [quat_of(m, layout) for m in back]
            )
            assert batch.decode(subset, type_name).covariance is None  # only when asked for


# ---- orientations anywhere: introspection, --field, element-wise series -------------------------


def test_introspection_alone_converts_custom_nested_types_and_tf(bag, tmp_path):
    out = tmp_path / 'all.csv'
    result = run_bag(bag, '--csv', out)
    assert result.returncode == 0, result.stderr
    # /robot_state has two quaternion fields: left out of the default selection, with a note
    # naming the paths.
    (note,) = result.stderr.strip().splitlines()
    assert (
        'note' in note
        and '/robot_state' in note
        and 'base.orientation, tools[*].pose.orientation' in note
    )
    rows = read_csv(out)
    labels = {r['topic'] for r in rows}
    assert labels == {
        '/imu',
        '/odom',
        '/pose',
        '/gripper',
        '/model_states[0]',
        '/model_states[1]',
        '/poses[0]',
        '/poses[1]',
        '/poses[2]',
        '/tf',
    }
    written = messages_of_test_bag()
    gripper = [r for r in rows if r['topic'] == '/gripper']
    quats = np.array(
        [
            quat_of(m.tool.pose, messages.layout_for('geometry_msgs/msg/Pose'))
            for t, _ty, _r, m in written
            if t == '/gripper'
        ]
    )
    np.testing.assert_allclose(
        [[float(r[c]) for c in ('roll', 'pitch', 'yaw')] for r in gripper],
        core.quat_to_euler(quats, invalid='nan'),
        atol=1e-12,
        equal_nan=True,
    )
    assert (
        gripper[0]['header_stamp'] == f'{BASE_SEC}.000000004'
        and gripper[0]['frame_id'] == 'gripper'
    )
    # ModelStates has no header: unstamped rows, one series per index.
    model = [r for r in rows if r['topic'] == '/model_states[1]']
    assert all(r['header_stamp'] == '' for r in model) and len(model) == len(COV_SAMPLES)
    np.testing.assert_allclose(
        [float(r['yaw']) for r in model],
        core.quat_to_euler(np.array([q for q, _c in COV_SAMPLES]), invalid='nan')[:, 2],
        atol=1e-12,
        equal_nan=True,
    )
    # TF: one series per child frame, each row with its own transform's header.
    camera = [r for r in rows if r['topic'] == '/tf' and r['frame_id'] == 'camera']
    assert len(camera) == len(COV_SAMPLES) and camera[0]['header_stamp'] == f'{BASE_SEC}.000000101'
    base = [r for r in rows if r['topic'] == '/tf' and r['frame_id'] == 'base_link']
    assert base[0]['header_stamp'] == f'{BASE_SEC}.000000100'


def test_python_api_element_keys_and_tf(bag):
    series = read_orientations(bag, topics=['/tf', '/model_states'])
    assert set(series) == {
        ('/tf', 'base_link'),
        ('/tf', 'camera'),
        '/model_states[0]',
        '/model_states[1]',
    }
    assert series['/model_states[1]'].element == (1,) and not series['/model_states[1]'].stamped
    assert series['/model_states[0]'].field_path == 'pose[*].orientation'
    tf = series[('/tf', 'camera')]
    assert tf.field_path == 'transforms[*].transform.rotation' and set(tf.frame_ids.tolist()) == {
        'base_link'
    }
    assert tf.stamp_ns.tolist() == [(BASE_SEC + i) * 10**9 + 101 for i in range(len(COV_SAMPLES))]


def test_field_with_an_index_and_with_every_element(bag, tmp_path):
    out = tmp_path / 'fields.csv'
    result = run_bag(
        bag,
        '--field',
        '/robot_state:base.orientation',
        '--field',
        '/poses:poses[2].orientation',
        '--topics',
        '/gripper',
        '--csv',
        out,
    )
    assert result.returncode == 0, result.stderr
    rows = read_csv(out)
    assert {r['topic'] for r in rows} == {'/robot_state', '/poses', '/gripper'}
    written = messages_of_test_bag()
    base = [r for r in rows if r['topic'] == '/robot_state']
    np.testing.assert_allclose(
        [[float(r[c]) for c in ('roll', 'pitch', 'yaw')] for r in base],
        core.quat_to_euler(np.array([q for q, _c in COV_SAMPLES]), invalid='nan'),
        atol=1e-12,
        equal_nan=True,
    )
    assert base[0]['header_stamp'] == f'{BASE_SEC}.000000003' and base[0]['frame_id'] == 'base'
    poses = [r for r in rows if r['topic'] == '/poses']
    assert len(poses) == len(
        COV_SAMPLES
    )  # one row per message; messages without poses[2] give NaN rows
    yaw = np.array([float(r['yaw']) for r in poses])
    want = core.quat_to_euler(np.array(TOOL_QUATS[2]), invalid='nan')[2]
    assert np.isnan(yaw[1::2]).all() and np.allclose(yaw[0::2], want)
    assert (
        f'{len(COV_SAMPLES) // 2 + 2} rejected' in result.stdout
    )  # + the NaN sample on /robot_state and /gripper

    series = read_orientations(bag, fields={'/robot_state': 'tools[*].pose.orientation'})
    assert {'/robot_state[0]', '/robot_state[1]'} <= set(series)
    tools = [m.tools for t, _ty, _r, m in written if t == '/robot_state']
    for k in range(2):
        got = series[f'/robot_state[{k}]']
        quats = np.array(
            [
                quat_of(ts[k].pose, messages.layout_for('geometry_msgs/msg/Pose'))
                for ts in tools
            ]
        )
        np.testing.assert_allclose(
            got.values, core.quat_to_euler(quats, invalid='nan'), atol=1e-12
        )
        assert got.stamped and set(got.frame_ids.tolist()) == {
            'base'
        }  # Tool has no header: the message's


def test_out_bag_names_element_series(bag, tmp_path):
    out = tmp_path / 'elements'
    assert run_bag(bag, '--topics', '/model_states', '/tf', '--out-bag', out).returncode == 0
    with AnyReader([out]) as reader:
        topics = {c.topic for c in reader.connections}
    assert {
        '/model_states/element_0/euler',
        '/model_states/element_1/axis_angle',
        '/tf/camera/euler',
    } <= topics


def test_several_quaternions_and_bad_fields_are_one_line_errors(bag, tmp_path):
    line = one_line_error(
        run_bag(bag, '--topics', '/robot_state'),
        '/robot_state',
        'test_msgs/msg/RobotState',
        '2 geometry_msgs/Quaternion fields',
        '--field /robot_state:PATH',
        'base.orientation, tools[*].pose.orientation',
    )
    assert str(bag) in line
    one_line_error(
        run_bag(bag, '--field', '/robot_state:tools.pose.orientation'),
        'tools is an array',
        'tools[*]',
    )
    one_line_error(
        run_bag(bag, '--field', '/robot_state:base.position'), 'geometry_msgs/msg/Point', 'not a'
    )
    one_line_error(
        run_bag(bag, '--field', '/robot_state:bse.orientation'), "no message field 'bse'"
    )
    one_line_error(run_bag(bag, '--field', '/robot_state'), '--field', 'TOPIC:PATH')
    one_line_error(run_bag(bag, '--field', '/nope:a.b'), "no topic '/nope'")
    one_line_error(run_bag(bag, '--field', '/poses:poses[x]'), '--field', 'field path')
    one_line_error(
        run_bag(bag, '--covariance', '--to', 'quaternion'), '--covariance', '--to euler'
    )
    with pytest.raises(BagError, match='one field path per topic'):
        read_orientations(
            bag, fields=['/poses:poses[0].orientation', '/poses:poses[1].orientation']
        )


def test_tf_fast_decoder_equals_the_generic_path(bag):
    msgs = [m for t, _ty, _r, m in messages_of_test_bag() if t == '/tf']
    path = parse_field_path(batch.TF_ROTATION_PATH)
    source = selection.TopicSource('/tf', batch.TF_MESSAGE_TYPE, QUATERNION, path, True)
    for little_endian in (True, False):
        raws = [
            bytes(STORE.serialize_cdr(m, batch.TF_MESSAGE_TYPE, little_endian=little_endian))
            for m in msgs
        ]
        fast = batch.decode(raws, batch.TF_MESSAGE_TYPE, batch.TF_ROTATION_PATH)
        generic = reading.decode_messages(
            [STORE.deserialize_cdr(r, batch.TF_MESSAGE_TYPE) for r in raws], source
        )
        for name in (
            'message_index',
            'sec',
            'nanosec',
            'frame_ids',
            'child_frames',
            'values',
            'element_index',
        ):
            np.testing.assert_array_equal(
                getattr(fast, name), getattr(generic, name), err_msg=name
            )
        assert (
            fast.stamped
            and generic.stamped
            and fast.covariance is None
            and generic.covariance is None
        )
        receive = np.arange(len(raws), dtype=np.int64)
        split_fast, split_generic = (
            reading.split_series(source, receive, fast),
            reading.split_series(source, receive, generic),
        )
        assert (
            [r.key for r in split_fast]
            == [r.key for r in split_generic]
            == [('/tf', 'base_link'), ('/tf', 'camera')]
        )
    # The generic path is what a bag with another TFMessage definition (or ROS 1) takes; decode()
    # refuses other paths.
    with pytest.raises(KeyError):
        batch.decode(raws, batch.TF_MESSAGE_TYPE, 'transforms[0].transform.rotation')


def test_plot_with_sigma_band_is_a_png(bag, tmp_path):
    with_band, without = tmp_path / 'band.png', tmp_path / 'plain.png'
    assert (
        run_bag(
            bag, '--topics', '/imu', '/odom', '--covariance', '--degrees', '--plot', with_band
        ).returncode
        == 0
    )
    assert (
        run_bag(bag, '--topics', '/imu', '/odom', '--degrees', '--plot', without).returncode == 0
    )
    data = with_band.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n'
    width, height = int.from_bytes(data[16:20], 'big'), int.from_bytes(data[20:24], 'big')
    assert width >= 600 and height >= 2 * 200
    assert 10_000 < len(data) < 5_000_000 and data != without.read_bytes()


def test_synthetic_imu_bag_script(tmp_path):
    """Run tools/synthetic_imu_bag.py: the yaw std grows from 1 deg, resets, and has a gap."""
    path = tmp_path / 'imu'
    script = REPO / 'tools' / 'synthetic_imu_bag.py'
    done = subprocess.run(
        [sys.executable, str(script), str(path), '--seconds', '50'], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    imu = read_orientations(path, covariance=True, degrees=True)['/imu']
    t = (imu.stamp_ns - imu.stamp_ns[0]) / 1e9
    yaw_std = imu.std[:, 2]
    assert yaw_std[0] == pytest.approx(1.0, rel=1e-6)
    assert yaw_std[np.searchsorted(t, 19.98)] > 5 * yaw_std[0] and yaw_std[
        np.searchsorted(t, 20.0)
    ] == pytest.approx(1.0, rel=1e-3)
    assert (
        np.isnan(yaw_std[(t >= 44) & (t < 47)]).all()
        and np.isfinite(yaw_std[(t < 44) | (t >= 47)]).all()
    )
