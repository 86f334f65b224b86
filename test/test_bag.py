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
Test the bag tool on real bags written with rosbags (sqlite3, mcap, ROS 1).

Covered: CSV, output bag, plot, errors.

Every expected value comes from the core on the quaternions the test wrote;
the command runs as a subprocess, as a user runs it.
"""

import math
import os
from pathlib import Path
import signal
import subprocess
import time

from bag_helpers import (
    child_frame_of,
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
    vector_of,
    write_bag,
)
from conftest import installed_command, REPO_ROOT
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore, Stores
from rotation_converter import core, messages
from rotation_converter.bag import BagError, convert_bag, read_orientations
from rotation_converter.bag.definitions import AXIS_ANGLE_STAMPED_MSG, AXIS_ANGLE_STAMPED_TYPE
from rotation_converter.messages import batch
from rotation_converter.messages.cdr import CdrError

REPO = Path(REPO_ROOT)
NAN4 = (math.nan,) * 4
S2 = math.sqrt(0.5)
# Known orientations (x, y, z, w): identity, yaw 90, a generic one, pitch +-90 (gimbal lock),
# 180 degrees about x and z, a negative-w copy, then invalid ones: NaN, zero, norm 2.
QUATS = [
    (0.0, 0.0, 0.0, 1.0),
    (0.0, 0.0, S2, S2),
    tuple(core.euler_to_quat([0.3, -0.2, 2.5]).tolist()),
    (0.0, S2, 0.0, S2),
    (0.0, -S2, 0.0, S2),
    (1.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 0.0),
    (-0.1, -0.2, -0.3, -math.sqrt(1 - 0.14)),
    NAN4,
    (0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 2.0),
]
BAD = [False] * 8 + [True] * 3
LOCKED = [False, False, False, True, True, False, False, False, False, False, False]
ROTVECS = [
    (0.0, 0.0, 0.0),
    (math.pi, 0.0, 0.0),
    (0.0, 0.0, -1.0),
    (0.1, 0.2, 0.3),
    (math.nan, 0.0, 0.0),
]
BASE_SEC = 1_700_000_000
ROUNDS = 3  # every orientation list is written this many times


def _transform(header, child, q):
    return T['geometry_msgs/msg/TransformStamped'](
        header=header,
        child_frame_id=child,
        transform=T['geometry_msgs/msg/Transform'](translation=vec((1, 2, 3)), rotation=quat(q)),
    )


def expected_messages():
    """(topic, type, receive ns, message) of the test bag, in receive order."""
    out = []
    t = 0
    for round_ in range(ROUNDS):
        for i, q in enumerate(QUATS):
            t += 1
            sec, nanosec = BASE_SEC + t, 5 + i  # nanoseconds that a float would lose
            receive = (BASE_SEC + t) * 10**9 + 123_456_789
            # Frame ids of varying length on /pose exercise the per-message CDR path.
            pose_frame = 'map' if (i + round_) % 2 else 'odom_long_frame'
            out.append(
                ('/imu', 'sensor_msgs/msg/Imu', receive, imu(header(sec, nanosec, 'imu_link'), q))
            )
            out.append(
                (
                    '/odom',
                    'nav_msgs/msg/Odometry',
                    receive + 1,
                    odometry(header(sec, nanosec, 'odom'), q),
                )
            )
            out.append(
                (
                    '/pose',
                    'geometry_msgs/msg/PoseStamped',
                    receive + 2,
                    T['geometry_msgs/msg/PoseStamped'](
                        header=header(sec, nanosec, pose_frame), pose=pose(q)
                    ),
                )
            )
            other = QUATS[(i + 1) % len(QUATS)]
            out.append(
                (
                    '/tf',
                    'tf2_msgs/msg/TFMessage',
                    receive + 3,
                    T['tf2_msgs/msg/TFMessage'](
                        transforms=[
                            _transform(header(sec, nanosec, 'odom'), 'base_link', q),
                            _transform(header(sec, nanosec, 'base_link'), 'camera', other),
                        ]
                    ),
                )
            )
            if i < len(ROTVECS):
                out.append(
                    (
                        '/rotvec',
                        'geometry_msgs/msg/Vector3Stamped',
                        receive + 4,
                        T['geometry_msgs/msg/Vector3Stamped'](
                            header=header(sec, nanosec, 'imu_link'), vector=vec(ROTVECS[i])
                        ),
                    )
                )
            out.append(
                (
                    '/chatter',
                    'std_msgs/msg/String',
                    receive + 5,
                    T['std_msgs/msg/String'](data='hello'),
                )
            )
    return out


def write_test_bag(path, storage):
    """Write a ROS 2 bag with every test topic, in the given storage ('sqlite3' or 'mcap')."""
    return write_bag(path, storage, expected_messages())


@pytest.fixture(scope='module', params=['sqlite3', 'mcap'])
def bag(request, tmp_path_factory):
    return write_test_bag(tmp_path_factory.mktemp('bags') / f'test_{request.param}', request.param)


@pytest.fixture(scope='module')
def sqlite_bag(tmp_path_factory):
    return write_test_bag(tmp_path_factory.mktemp('bags') / 'test_sqlite3', 'sqlite3')


def stamp_text(sec, nanosec):
    return f'{sec}.{nanosec:09d}'


def series_quats(topic, child=None):
    """Return the quaternions written on a series, in order."""
    rows = []
    for t, _type, _receive, msg in expected_messages():
        if t != topic:
            continue
        if topic == '/tf':
            rows += [tr.transform.rotation for tr in msg.transforms if tr.child_frame_id == child]
        elif topic == '/imu':
            rows.append(msg.orientation)
        elif topic == '/pose':
            rows.append(msg.pose.orientation)
        else:
            rows.append(msg.pose.pose.orientation)
    return np.array([(q.x, q.y, q.z, q.w) for q in rows])


# ---- CSV ----------------------------------------------------------------------------------------


def test_csv_euler_values_stamps_and_bad_rows(bag, tmp_path):
    out = tmp_path / 'out.csv'
    result = run_bag(bag, '--csv', out, '--degrees')
    assert result.returncode == 0, result.stderr
    assert 'rejected' in result.stdout and result.stderr == ''
    rows = read_csv(out)
    assert list(rows[0]) == [
        'topic',
        'header_stamp',
        'receive_time',
        'frame_id',
        'roll',
        'pitch',
        'yaw',
        'gimbal_lock',
    ]
    assert {r['topic'] for r in rows} == {
        '/imu',
        '/odom',
        '/pose',
        '/tf',
    }  # no Vector3 without --vector-input
    for topic, child in (
        ('/imu', None),
        ('/odom', None),
        ('/pose', None),
        ('/tf', 'base_link'),
        ('/tf', 'camera'),
    ):
        mine = [
            r for r in rows if r['topic'] == topic and (child is None or r['frame_id'] == child)
        ]
        q = series_quats(topic, child)
        want, locked = core.quat_to_euler_with_gimbal_lock(q, 'sxyz', True, invalid='nan')
        got = np.array([[float(r['roll']), float(r['pitch']), float(r['yaw'])] for r in mine])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9, equal_nan=True)
        assert [r['gimbal_lock'] == '1' for r in mine] == locked.tolist()
    imu = [r for r in rows if r['topic'] == '/imu']
    assert np.isnan([float(r['roll']) for r in imu]).tolist() == BAD * ROUNDS
    assert [r['gimbal_lock'] for r in imu[: len(QUATS)]] == ['1' if x else '0' for x in LOCKED]
    assert imu[0]['header_stamp'] == stamp_text(BASE_SEC + 1, 5)
    assert imu[0]['receive_time'] == stamp_text(BASE_SEC + 1, 123_456_789)
    assert imu[0]['frame_id'] == 'imu_link'
    receive = [r['receive_time'] for r in rows]
    assert receive == sorted(receive)  # receive-time order across topics
    assert f'{5 * sum(BAD) * ROUNDS} rejected' in result.stdout  # five series


def test_csv_axis_angle_rotation_vector_vector_input(sqlite_bag, tmp_path):
    out = tmp_path / 'aa.csv'
    result = run_bag(
        sqlite_bag,
        '--to',
        'axis_angle',
        '--topics',
        '/imu',
        '/rotvec',
        '--vector-input',
        'rotation_vector',
        '--csv',
        out,
    )
    assert result.returncode == 0, result.stderr
    rows = read_csv(out)
    assert list(rows[0])[4:] == ['axis_x', 'axis_y', 'axis_z', 'angle']
    imu = np.array(
        [
            [float(r[c]) for c in ('axis_x', 'axis_y', 'axis_z', 'angle')]
            for r in rows
            if r['topic'] == '/imu'
        ]
    )
    axis, angle = core.quat_to_axis_angle(series_quats('/imu'), invalid='nan')
    np.testing.assert_allclose(imu, np.column_stack((axis, angle)), atol=1e-12, equal_nan=True)
    assert imu[5, 3] == pytest.approx(math.pi) and imu[6, 3] == pytest.approx(
        math.pi
    )  # the 180-degree samples
    rotvec = np.array(
        [
            [float(r[c]) for c in ('axis_x', 'axis_y', 'axis_z', 'angle')]
            for r in rows
            if r['topic'] == '/rotvec'
        ]
    )
    axis, angle = core.quat_to_axis_angle(
        core.rotation_vector_to_quat(np.array(ROTVECS * ROUNDS), invalid='nan'), invalid='nan'
    )
    np.testing.assert_allclose(rotvec, np.column_stack((axis, angle)), atol=1e-12, equal_nan=True)


def test_csv_quaternion_unwrap_is_sign_continuous(sqlite_bag, tmp_path):
    out = tmp_path / 'q.csv'
    assert (
        run_bag(
            sqlite_bag, '--to', 'quaternion', '--unwrap', '--topics', '/pose', '--csv', out
        ).returncode
        == 0
    )
    q = np.array([[float(r[c]) for c in ('qx', 'qy', 'qz', 'qw')] for r in read_csv(out)])
    good = q[np.isfinite(q).all(axis=1)]
    assert np.all(np.einsum('ij,ij->i', good[1:], good[:-1]) >= 0)
    np.testing.assert_allclose(
        np.abs(q), np.abs(core.quat_canonical(series_quats('/pose'), invalid='nan')), atol=1e-15
    )


def test_python_api_unwrap_and_frames(sqlite_bag):
    series = read_orientations(sqlite_bag, to='euler', unwrap=True)
    assert set(series) == {'/imu', '/odom', '/pose', ('/tf', 'base_link'), ('/tf', 'camera')}
    imu = series['/imu']
    assert imu.columns == ('roll', 'pitch', 'yaw') and imu.values.shape == (len(QUATS) * ROUNDS, 3)
    assert imu.stamp_ns[0] == (BASE_SEC + 1) * 10**9 + 5 and imu.stamped
    assert imu.bad.tolist() == BAD * ROUNDS
    good = imu.values[~imu.bad]
    assert np.all(np.abs(np.diff(good, axis=0)) <= math.pi + 1e-12)
    tf = series[('/tf', 'camera')]
    assert tf.child_frame == 'camera' and set(tf.frame_ids.tolist()) == {'base_link'}
    with pytest.raises(BagError, match="no topic '/missing'"):
        read_orientations(sqlite_bag, topics=['/missing'])


def test_ros1_bag_is_read(tmp_path):
    store = get_typestore(Stores.ROS1_NOETIC)
    path = tmp_path / 'in.bag'
    with Writer1(path) as writer:
        conn = writer.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=store)
        for i, q in enumerate(QUATS):
            T1 = store.types
            msg = T1['sensor_msgs/msg/Imu'](
                header=T1['std_msgs/msg/Header'](
                    seq=i,
                    stamp=T1['builtin_interfaces/msg/Time'](sec=BASE_SEC, nanosec=i),
                    frame_id='imu',
                ),
                orientation=T1['geometry_msgs/msg/Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3]),
                orientation_covariance=np.zeros(9),
                angular_velocity=T1['geometry_msgs/msg/Vector3'](x=0, y=0, z=0),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=T1['geometry_msgs/msg/Vector3'](x=0, y=0, z=0),
                linear_acceleration_covariance=np.zeros(9),
            )
            writer.write(
                conn,
                (BASE_SEC + i) * 10**9,
                bytes(store.serialize_ros1(msg, 'sensor_msgs/msg/Imu')),
            )
    series = read_orientations(path)['/imu']
    np.testing.assert_allclose(
        series.values,
        core.quat_to_euler(np.array(QUATS), invalid='nan'),
        atol=1e-12,
        equal_nan=True,
    )
    assert series.stamp_ns[3] == BASE_SEC * 10**9 + 3
    # --out-bag: a ROS 1 bag file, named .bag, in no other storage
    one_line_error(run_bag(path, '--out-bag', tmp_path / 'copy'), 'copy', '.bag name')
    one_line_error(
        run_bag(path, '--out-bag', tmp_path / 'copy.bag', '--storage', 'mcap'), '--storage'
    )
    assert run_bag(path, '--out-bag', tmp_path / 'copy.bag').returncode == 0
    with AnyReader([tmp_path / 'copy.bag']) as reader:
        got = {c.topic: c.msgcount for c in reader.connections}
    assert got == {'/imu': len(QUATS), '/imu/euler': len(QUATS), '/imu/axis_angle': len(QUATS)}


# ---- output bag ---------------------------------------------------------------------------------


def test_out_bag_copies_input_and_adds_converted_topics(bag, tmp_path):
    out = tmp_path / 'converted'
    result = run_bag(bag, '--out-bag', out, '--degrees')
    assert result.returncode == 0, result.stderr
    storage = 'mcap' if 'mcap' in bag.name else 'sqlite3'
    assert any(p.suffix == ('.mcap' if storage == 'mcap' else '.db3') for p in out.iterdir())
    assert not any(p.name.startswith('.') for p in out.parent.iterdir())
    written = expected_messages()
    with AnyReader([out]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert topics['/imu/euler'] == 'geometry_msgs/msg/Vector3Stamped'
        assert topics['/imu/axis_angle'] == AXIS_ANGLE_STAMPED_TYPE
        assert '/tf/camera/euler' in topics and '/tf/base_link/axis_angle' in topics
        assert '/rotvec/euler' not in topics
        got = {}
        for conn, timestamp, data in reader.messages():
            got.setdefault(conn.topic, []).append(
                (timestamp, reader.deserialize(data, conn.msgtype))
            )
    for topic in {t for t, *_ in written}:
        assert [ts for ts, _ in got[topic]] == [r for t, _ty, r, _m in written if t == topic]
    euler = got['/odom/euler']
    want = core.quat_to_euler(series_quats('/odom'), 'sxyz', True, invalid='nan')
    np.testing.assert_allclose(
        [(m.vector.x, m.vector.y, m.vector.z) for _, m in euler], want, atol=1e-9, equal_nan=True
    )
    odom = [m for t, _ty, _r, m in written if t == '/odom']
    assert [(m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) for _, m in euler] == [
        (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) for m in odom
    ]
    # --degrees covers every angle: the axis-angle angle too.
    axis, angle = core.quat_to_axis_angle(series_quats('/tf', 'camera'), True, invalid='nan')
    aa = got['/tf/camera/axis_angle']
    np.testing.assert_allclose(
        [(m.axis.x, m.axis.y, m.axis.z, m.angle) for _, m in aa],
        np.column_stack((axis, angle)),
        atol=1e-12,
        equal_nan=True,
    )
    assert aa[0][1].header.frame_id == 'base_link'


def test_out_bag_storage_option_and_definition_text(sqlite_bag, tmp_path):
    out = tmp_path / 'as_mcap'
    assert (
        run_bag(sqlite_bag, '--topics', '/imu', '--out-bag', out, '--storage', 'mcap').returncode
        == 0
    )
    assert any(p.suffix == '.mcap' for p in out.iterdir())
    with AnyReader([out]) as reader:
        conn = next(c for c in reader.connections if c.topic == '/imu/axis_angle')
        assert 'float64 angle' in conn.msgdef.data
    assert (
        AXIS_ANGLE_STAMPED_MSG
        == (REPO / 'rotation_converter_interfaces/msg/AxisAngleStamped.msg').read_text()
    )


# ---- plot ---------------------------------------------------------------------------------------


def png_size(path):
    data = Path(path).read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n'
    return int.from_bytes(data[16:20], 'big'), int.from_bytes(data[20:24], 'big')


def test_plot_is_a_png_of_sensible_size(sqlite_bag, tmp_path):
    out = tmp_path / 'plot.png'
    result = run_bag(sqlite_bag, '--plot', out, '--degrees')
    assert result.returncode == 0, result.stderr
    width, height = png_size(out)
    assert width >= 600 and height >= 3 * 200  # a row per topic: /imu, /odom, /pose, /tf
    assert 10_000 < out.stat().st_size < 5_000_000


def test_plot_of_many_topics_and_frames_is_bounded_and_says_what_it_leaves_out(tmp_path):
    """
    Plot 12 pose topics and a TF topic with 14 child frames.

    Expect 8 rows, 10 lines a row, and a note on the rest.
    """
    from rotation_converter.bag.plot import PLOT_MAX_SERIES, PLOT_MAX_TOPICS, PlotOutput

    written = []
    for i in range(40):
        q = tuple(core.euler_to_quat([0.01 * i, 0.0, 0.05 * i]).tolist())
        receive = BASE_SEC * 10**9 + i * 10**8
        for n in range(12):
            written.append(
                (
                    f'/pose_{n:02d}',
                    'geometry_msgs/msg/PoseStamped',
                    receive + n,
                    T['geometry_msgs/msg/PoseStamped'](
                        header=header(BASE_SEC, i, 'map'), pose=pose(q)
                    ),
                )
            )
        frames = [_transform(header(BASE_SEC, i, 'odom'), f'frame_{k:02d}', q) for k in range(14)]
        written.append(
            (
                '/a_tf',
                'tf2_msgs/msg/TFMessage',
                receive + 20,
                T['tf2_msgs/msg/TFMessage'](transforms=frames),
            )
        )
    path = write_bag(tmp_path / 'many', 'sqlite3', written)
    out = tmp_path / 'many.png'
    result = run_bag(path, '--plot', out)
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if 'not drawn' in line]
    assert len(notes) == 2, result.stderr
    assert 'not drawn: 5 of 13 topics' in notes[0] and '/pose_11' in notes[0]
    assert 'not drawn: /a_tf: 4 of 14 series' in notes[1] and 'frame_13' in notes[1]
    width, height = png_size(out)
    assert width == 1500 and height <= 2100
    plot = PlotOutput(tmp_path / 'unused.png', ('roll', 'pitch', 'yaw'), False, 'sxyz')
    convert_bag([path], sink=plot.add)
    figure = plot.figure()
    assert len(figure.axes) == PLOT_MAX_TOPICS * 3
    tf_lines = [line for line in figure.axes[0].get_lines() if len(line.get_xdata())]
    assert len(tf_lines) == PLOT_MAX_SERIES  # /a_tf sorts first
    assert 'Not drawn' in figure.get_supxlabel()


# ---- CDR decoding against rosbags' deserializer -------------------------------------------------


@pytest.mark.parametrize('little_endian', [True, False])
def test_cdr_decoder_matches_rosbags(little_endian):
    by_type = {}
    for _topic, type_name, _r, msg in expected_messages():
        by_type.setdefault(type_name, []).append(msg)
    extra = {
        'geometry_msgs/msg/Pose': [pose(q) for q in QUATS],
        'geometry_msgs/msg/Quaternion': [quat(q) for q in QUATS],
        'geometry_msgs/msg/QuaternionStamped': [
            T['geometry_msgs/msg/QuaternionStamped'](
                header=header(1, i, 'f' * i), quaternion=quat(q)
            )
            for i, q in enumerate(QUATS)
        ],
        'geometry_msgs/msg/Transform': [
            T['geometry_msgs/msg/Transform'](translation=vec((1, 2, 3)), rotation=quat(q))
            for q in QUATS
        ],
        'geometry_msgs/msg/TransformStamped': [
            _transform(header(2, i, 'p'), 'c' * i, q) for i, q in enumerate(QUATS)
        ],
        'geometry_msgs/msg/PoseWithCovariance': [
            T['geometry_msgs/msg/PoseWithCovariance'](pose=pose(q), covariance=np.arange(36.0))
            for q in QUATS
        ],
        'geometry_msgs/msg/PoseWithCovarianceStamped': [
            T['geometry_msgs/msg/PoseWithCovarianceStamped'](
                header=header(-3, 7, 'x' * (i % 3)),
                pose=T['geometry_msgs/msg/PoseWithCovariance'](
                    pose=pose(q), covariance=np.zeros(36)
                ),
            )
            for i, q in enumerate(QUATS)
        ],
        'geometry_msgs/msg/Vector3': [vec(v) for v in ROTVECS],
    }
    by_type.update(extra)
    by_type.pop('std_msgs/msg/String')
    assert set(by_type) == set(messages.STANDARD_TYPES) | {batch.TF_MESSAGE_TYPE}

    for type_name, msgs in by_type.items():
        raws = [
            bytes(STORE.serialize_cdr(m, type_name, little_endian=little_endian)) for m in msgs
        ]
        for subset in (
            raws,
            raws[:1],
            [raws[0]] * 3,
        ):  # mixed sizes, one message, all alike (the vectorized path)
            decoded = batch.decode(subset, type_name)
            back = [STORE.deserialize_cdr(raw, type_name) for raw in subset]
            if type_name == batch.TF_MESSAGE_TYPE:
                items = [
                    (t, messages.layout_for(messages.TRANSFORM_STAMPED_TYPE))
                    for m in back
                    for t in m.transforms
                ]
            else:
                items = [(m, messages.layout_for(type_name)) for m in back]
            layout = items[0][1]
            getter = (
                quat_of
                if layout.type_name not in messages.VECTOR_LAYOUTS
                else vector_of
            )
            np.testing.assert_array_equal(
                decoded.values, np.array([getter(m, lay) for m, lay in items])
            )
            if layout.header is not None:
                headers = [messages.header_of(m, lay) for m, lay in items]
                assert decoded.sec.tolist() == [h.stamp.sec for h in headers]
                assert decoded.nanosec.tolist() == [h.stamp.nanosec for h in headers]
                assert decoded.frame_ids.tolist() == [h.frame_id for h in headers]
            if layout.child_frame is not None:
                assert decoded.child_frames.tolist() == [
                    child_frame_of(m, lay) for m, lay in items
                ]


def test_cdr_decoder_rejects_truncated_bytes():
    raw = bytes(STORE.serialize_cdr(imu(header(1, 2, 'imu'), QUATS[0]), 'sensor_msgs/msg/Imu'))
    with pytest.raises(CdrError):
        batch.decode([raw[:30]], 'sensor_msgs/msg/Imu')


# ---- bad input: one line, exit 2, no traceback --------------------------------------------------


def test_bad_inputs(sqlite_bag, tmp_path):
    one_line_error(
        run_bag(tmp_path / 'missing', '--csv', tmp_path / 'x.csv'), 'missing', 'no such file'
    )
    text = tmp_path / 'notes.txt'
    text.write_text('not a bag\n')
    one_line_error(run_bag(text, '--csv', tmp_path / 'x.csv'), 'notes.txt', 'not a readable bag')
    fake = tmp_path / 'fake.db3'
    fake.write_bytes(os.urandom(4096))
    one_line_error(run_bag(fake), 'fake.db3')
    one_line_error(
        run_bag(tmp_path), str(tmp_path), 'not a readable bag'
    )  # a folder without metadata.yaml
    one_line_error(run_bag(sqlite_bag, '--topics', '/nope'), '/nope', 'no topic')
    one_line_error(
        run_bag(sqlite_bag, '--topics', '/chatter'), '/chatter', 'carries no orientation'
    )
    one_line_error(run_bag(sqlite_bag, '--topics', '/rotvec'), '/rotvec', '--vector-input')
    one_line_error(
        run_bag(sqlite_bag, '--csv', tmp_path / 'no_dir' / 'x.csv'), 'no_dir', 'cannot write'
    )
    one_line_error(run_bag(sqlite_bag, '--plot', text / 'x.png'), 'x.png', 'cannot write')
    one_line_error(run_bag(sqlite_bag, '--out-bag', sqlite_bag), str(sqlite_bag), 'is the input')
    existing = tmp_path / 'existing'
    existing.mkdir()
    one_line_error(run_bag(sqlite_bag, '--out-bag', existing), str(existing), 'exists already')
    one_line_error(run_bag(sqlite_bag, '--axes', 'abc'), '--axes')
    one_line_error(run_bag(sqlite_bag, '--out-bag', tmp_path / 'x.bag'), 'x.bag', 'ROS 1 bag file')
    assert not (tmp_path / 'x.bag').exists()
    assert not (tmp_path / 'x.csv').exists()


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_truncated_bag(storage, tmp_path):
    path = write_test_bag(tmp_path / 'bag', storage)
    data_file = next(p for p in path.iterdir() if p.suffix in ('.db3', '.mcap'))
    data = data_file.read_bytes()
    data_file.write_bytes(data[: len(data) // 2])
    line = one_line_error(run_bag(path, '--csv', tmp_path / 'x.csv'), str(path))
    assert 'bag' in line
    assert not (tmp_path / 'x.csv').exists()


# ---- interrupted runs leave no final file -------------------------------------------------------

LARGE_MESSAGES = 300_000


@pytest.fixture(scope='module')
def large_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('large') / 'large'
    rng = np.random.default_rng(3)
    q = rng.normal(size=(1000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    raws = [
        bytes(
            STORE.serialize_cdr(imu(header(BASE_SEC, i, 'imu_link'), row), 'sensor_msgs/msg/Imu')
        )
        for i, row in enumerate(q)
    ]
    with Writer(path, version=9) as writer:
        conn = writer.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=STORE)
        for i in range(LARGE_MESSAGES):
            writer.write(conn, BASE_SEC * 10**9 + i * 1000, raws[i % 1000])
    return path


def _start_and_kill(args, temporary_glob, folder, sig):
    proc = subprocess.Popen(
        [*installed_command('rotation_converter_bag'), *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 30
    while not list(folder.glob(temporary_glob)):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.02)
    time.sleep(0.3)  # well into the conversion
    assert proc.poll() is None, (
        'the run finished before it could be interrupted: make the bag larger'
    )
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=30)
    return proc.returncode, err


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_interrupted_run_leaves_no_final_file(large_bag, tmp_path, sig):
    csv_path, bag_path, png_path = tmp_path / 'out.csv', tmp_path / 'out_bag', tmp_path / 'out.png'
    code, err = _start_and_kill(
        [large_bag, '--csv', csv_path, '--out-bag', bag_path, '--plot', png_path],
        '.out*.tmp',
        tmp_path,
        sig,
    )
    assert not csv_path.exists() and not bag_path.exists() and not png_path.exists()
    if sig == signal.SIGKILL:
        assert code == -signal.SIGKILL
    else:
        assert code == (130 if sig == signal.SIGINT else 143), err
        assert 'Traceback' not in err
        assert list(tmp_path.iterdir()) == []  # temporaries removed too
