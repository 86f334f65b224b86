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
The bag tool on real recordings that other projects made (../shared/realbags, see its README).

Every output of the command (CSV, --out-bag, --plot) is compared with a
reference computed here with rosbags' own deserializer and scipy's
rotations (not the package's core): every readable bag rewrites into a bag
that rosbags reads back whole, every message of every connection
byte-identical with the same type, definition, hash and QoS, plus the
converted topics.  The bags' bytes are checked against the README's sha256
before and after every run.  Skipped when the folder is absent (a plain
clone).
"""

from dataclasses import dataclass
from pathlib import Path
import shutil

from bag_helpers import (
    listing,
    one_line_error,
    read_csv,
    readme_hashes,
    require_realbags,
    run_bag,
    tree_hashes,
)
import numpy as np
import pytest
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import MessageDefinition, MessageDefinitionFormat
from rosbags.typesys import get_typestore, Stores
from rotation_converter import core
from rotation_converter.bag import convert_bag, read_orientations, UnreadMessagesWarning
from rotation_converter.bag.plot import PLOT_MAX_SERIES, PlotOutput
from scipy.spatial.transform import Rotation

REALBAGS = require_realbags()

# id -> path in REALBAGS.  gazebo_tutorials' metadata.yaml names a storage file that is not there:
# its .db3 is given.  The talker folders' metadata.yaml QoS differ from their storage files', so
# rosbags yields none of their messages; the package's storage reader reads them whole.
BAGS = {
    'husky': 'robot_localization/test1.bag',
    'jackal': 'robot_localization/test2.bag',
    'walker_bot': 'walker_bot/bag_list',
    'roomba': 'roomba/rosbag_recording',
    'gazebo_tutorials': 'gazebo_tutorials/my_bag.db3',
    'talker_mcap': 'rosbag2/talker_mcap',
    'talker_sqlite3': 'rosbag2/talker_sqlite3',
    'talker_mcap_file': 'rosbag2/talker_mcap/talker.mcap',
    'talker_sqlite3_file': 'rosbag2/talker_sqlite3/talker.db3',
}
HUMBLE = ('walker_bot', 'roomba', 'gazebo_tutorials')
TALKER_FOLDERS = ('talker_mcap', 'talker_sqlite3')
# Where the orientation is, per type (independent of the package's introspection).
ORIENTATION = {
    'sensor_msgs/msg/Imu': lambda m: [(None, m.header, m.orientation)],
    'nav_msgs/msg/Odometry': lambda m: [(None, m.header, m.pose.pose.orientation)],
    'tf2_msgs/msg/TFMessage': lambda m: [
        (t.child_frame_id, t.header, t.transform.rotation) for t in m.transforms
    ],
}
WITHOUT_ORIENTATION = {
    'gazebo_msgs/msg/PerformanceMetrics',
    'geometry_msgs/msg/Twist',
    'rcl_interfaces/msg/Log',
    'rcl_interfaces/msg/ParameterEvent',
    'rosbag2_interfaces/msg/WriteSplitEvent',
    'rosgraph_msgs/msg/Clock',
    'sensor_msgs/msg/JointState',
    'sensor_msgs/msg/LaserScan',
    'sensor_msgs/msg/NavSatFix',
    'std_msgs/msg/String',
    # the converted topics of an output bag
    'geometry_msgs/msg/Vector3Stamped',
    'rotation_converter_interfaces/msg/AxisAngleStamped',
}
ANGLE_ATOL_DEGREES = 1e-9
AXIS_ANGLE_ATOL = 1e-9
TINY_ANGLE = 1e-6  # below it, the axis of a rotation is not defined by its quaternion
PLOT_WIDTH_PIXELS = 1500
PLOT_MAX_HEIGHT_PIXELS = 2100


def _store():
    return get_typestore(Stores.ROS2_JAZZY)


def _bag_files(path):
    return [path] if path.is_file() else sorted(p for p in path.iterdir() if p.is_file())


def assert_untouched():
    """Every file of the real bags that the README lists still has the README's sha256."""
    expected = readme_hashes(REALBAGS)
    assert len(expected) == 12
    got = tree_hashes(*(REALBAGS / name for name in expected))
    assert {str(Path(k).relative_to(REALBAGS)): v for k, v in got.items()} == expected


@dataclass
class Reference:
    """What rosbags reads from a bag: connections, raw messages per topic, orientation series."""

    connections: dict  # topic -> [(msgtype, msgdef, digest, ext)]
    raw: dict  # topic -> [(receive ns, bytes)]
    series: dict  # (topic, child or None) -> [(receive ns, sec, nanosec, frame_id, (x, y, z, w))]
    is2: bool
    unreadable: (
        set  # topics of which rosbags cannot deserialize a message (no or a wrong definition)
    )


def reference(path):
    connections, raw, series, unreadable = {}, {}, {}, set()
    with AnyReader([path], default_typestore=_store()) as reader:
        for conn in reader.connections:
            connections.setdefault(conn.topic, []).append(
                (conn.msgtype, conn.msgdef, conn.digest, conn.ext)
            )
            assert conn.msgtype in ORIENTATION or conn.msgtype in WITHOUT_ORIENTATION, conn.msgtype
        for conn, timestamp, data in reader.messages():
            raw.setdefault(conn.topic, []).append((timestamp, bytes(data)))
            try:
                message = reader.deserialize(data, conn.msgtype)
            except (AnyReaderError, KeyError):
                unreadable.add(conn.topic)
                continue
            extract = ORIENTATION.get(conn.msgtype)
            if extract is None:
                continue
            for child, head, q in extract(message):
                series.setdefault((conn.topic, child), []).append(
                    (
                        timestamp,
                        head.stamp.sec,
                        head.stamp.nanosec,
                        head.frame_id,
                        (q.x, q.y, q.z, q.w),
                    )
                )
        is2 = reader.is2
    return Reference(connections, raw, series, is2, unreadable)


def euler_degrees(quats):
    """Return roll, pitch, yaw (sxyz) in degrees, by scipy; NaN for rejected quaternions."""
    quats = np.asarray(quats, dtype=np.float64)
    good = np.abs(np.linalg.norm(quats, axis=1) - 1) <= core.QUAT_NORM_TOLERANCE
    out = np.full((len(quats), 3), np.nan)
    if good.any():
        out[good] = Rotation.from_quat(quats[good]).as_euler('xyz', degrees=True)
    return out


def assert_angles_equal(got, want):
    """Equal angles, where +-180 degrees are one angle (both spellings are right at the wrap)."""
    got, want = np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64)
    assert got.shape == want.shape
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    difference = np.remainder(got - want + 180.0, 360.0) - 180.0
    assert np.nanmax(np.abs(difference), initial=0.0) <= ANGLE_ATOL_DEGREES


def stamp(sec, nanosec):
    return f'{sec}.{nanosec:09d}'


@dataclass
class Run:
    path: Path
    out: Path
    result: object
    ref: Reference


@pytest.fixture(scope='module', params=list(BAGS))
def run(request, tmp_path_factory):
    """Run the command on one real bag, every output at once (degrees); read it with rosbags."""
    path = REALBAGS / BAGS[request.param]
    out = tmp_path_factory.mktemp(request.param)
    ref = reference(path)
    if request.param in TALKER_FOLDERS:  # the messages as the storage file holds them
        whole = reference(next(p for p in path.iterdir() if p.suffix != '.yaml'))
        ref = Reference(ref.connections, whole.raw, whole.series, ref.is2, whole.unreadable)
    before = tree_hashes(*_bag_files(path))
    out_bag = out / ('converted' + ('' if ref.is2 else '.bag'))
    result = run_bag(
        path,
        '--degrees',
        '--csv',
        out / 'rpy.csv',
        '--plot',
        out / 'rpy.png',
        '--out-bag',
        out_bag,
    )
    assert tree_hashes(*_bag_files(path)) == before
    assert result.returncode == 0, result.stderr
    return Run(path, out_bag, result, ref)


def test_the_bags_are_the_readme_ones():
    assert_untouched()


def test_csv_equals_rosbags_and_scipy(run):
    rows = read_csv(run.out.parent / 'rpy.csv')
    got = {}
    for row in rows:
        child = row['frame_id'] if row['topic'] in _tf_topics(run.ref) else None
        got.setdefault((row['topic'], child), []).append(row)
    assert set(got) == set(run.ref.series)
    for key, samples in run.ref.series.items():
        mine = got[key]
        assert len(mine) == len(samples), key
        assert [r['receive_time'] for r in mine] == [stamp(*divmod(s[0], 10**9)) for s in samples]
        assert [r['header_stamp'] for r in mine] == [stamp(s[1], s[2]) for s in samples]
        if key[1] is None:
            assert [r['frame_id'] for r in mine] == [s[3] for s in samples]
        assert_angles_equal(
            [[float(r[c]) for c in ('roll', 'pitch', 'yaw')] for r in mine],
            euler_degrees([s[4] for s in samples]),
        )
    receive = [int(r['receive_time'].replace('.', '')) for r in rows]
    assert receive == sorted(receive)
    assert sum(map(len, run.ref.series.values())) == len(rows)


def _tf_topics(ref):
    return {
        topic
        for topic, conns in ref.connections.items()
        if conns[0][0] == 'tf2_msgs/msg/TFMessage'
    }


def _series_topic(key):
    topic, child = key
    return topic if child is None else f'{topic}/{child}'


def test_out_bag_is_the_input_whole_plus_the_converted_topics(run):
    copy = reference(run.out)
    converted = {
        f'{_series_topic(key)}/{suffix}'
        for key in run.ref.series
        for suffix in ('euler', 'axis_angle')
    }
    assert set(copy.connections) == set(run.ref.connections) | converted
    assert copy.unreadable == run.ref.unreadable
    for topic, conns in run.ref.connections.items():
        # type, definition, hash, QoS / callerid as the input has them (with none: Jazzy's)
        assert copy.connections[topic] == [_as_copied(*conn) for conn in conns], topic
        assert copy.raw.get(topic, []) == run.ref.raw.get(topic, []), topic  # bytes and times
    with AnyReader([run.out], default_typestore=_store()) as reader:
        by_topic = {}
        for conn, timestamp, data in reader.messages():
            if conn.topic in run.ref.unreadable:
                continue  # not in the input either (gazebo_msgs, talker): bytes compared above
            message = reader.deserialize(data, conn.msgtype)  # every other message reads back
            if conn.topic in converted:
                by_topic.setdefault(conn.topic, []).append((timestamp, message))
    for key, samples in run.ref.series.items():
        prefix = _series_topic(key)
        euler = by_topic[f'{prefix}/euler']
        axis_angle = by_topic[f'{prefix}/axis_angle']
        assert [t for t, _m in euler] == [s[0] for s in samples]
        assert [
            (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) for _t, m in euler
        ] == [(s[1], s[2], s[3]) for s in samples]
        assert_angles_equal(
            [(m.vector.x, m.vector.y, m.vector.z) for _t, m in euler],
            euler_degrees([s[4] for s in samples]),
        )
        rotvec = Rotation.from_quat([s[4] for s in samples]).as_rotvec()
        angle = np.linalg.norm(rotvec, axis=1)
        # The run asked for --degrees, which covers every angle, the axis-angle angle too.
        np.testing.assert_allclose(
            [m.angle for _t, m in axis_angle], np.degrees(angle), atol=np.degrees(AXIS_ANGLE_ATOL)
        )
        turned = angle > TINY_ANGLE
        axes = np.array([(m.axis.x, m.axis.y, m.axis.z) for _t, m in axis_angle])
        np.testing.assert_allclose(
            axes[turned], rotvec[turned] / angle[turned, None], atol=AXIS_ANGLE_ATOL
        )


def _as_copied(msgtype, msgdef, digest, ext):
    """Return what the output holds for an input connection: the same, or Jazzy's definition."""
    store = _store()
    if msgdef.format != MessageDefinitionFormat.NONE or msgtype not in store.fielddefs:
        return (msgtype, msgdef, digest, ext)
    text, _ = store.generate_msgdef(msgtype, ros_version=2)
    return (
        msgtype,
        MessageDefinition(MessageDefinitionFormat.MSG, text),
        store.hash_rihs01(msgtype),
        ext,
    )


def test_plot_is_bounded_and_drawn(run):
    data = (run.out.parent / 'rpy.png').read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n'
    width, height = int.from_bytes(data[16:20], 'big'), int.from_bytes(data[20:24], 'big')
    assert width == PLOT_WIDTH_PIXELS and height <= PLOT_MAX_HEIGHT_PIXELS
    topics = {topic for topic, _child in run.ref.series}
    assert len(data) > (50_000 if topics else 1_000)


def test_summary_says_what_was_not_converted(run):
    text = run.result.stdout
    names = sorted({topic for topic, _child in run.ref.series})
    if names:
        assert f'({", ".join(names)})' in text
    others = sorted(set(run.ref.connections) - set(names))
    if others:
        assert 'Not converted:' in text
        for topic in others:
            assert topic in text.split('Not converted:')[1], topic
    if run.path.name in ('bag_list', 'rosbag_recording', 'my_bag.db3'):
        assert (
            'no message definition (neither in the bag nor in ROS 2 Jazzy): '
            '/performance_metrics (gazebo_msgs/msg/PerformanceMetrics)' in text
        )
    messages = sum(map(len, run.ref.raw.values()))
    assert f'Read {messages} messages' in text
    unread = {
        topic
        for topic, conns in run.ref.connections.items()
        if len(run.ref.raw.get(topic, [])) < _count(run.path, topic)
    }
    for topic in unread:  # rosbags' index counts messages that it does not yield (talker folders)
        assert f'note: {topic}: ' in run.result.stderr and 'could not be read' in run.result.stderr


def _count(path, topic):
    with AnyReader([path], default_typestore=_store()) as reader:
        return sum(c.msgcount for c in reader.connections if c.topic == topic)


def test_talker_folders_are_read_whole_where_rosbags_yields_nothing(tmp_path):
    """Check that rosbags yields no message of the talker folders (metadata QoS differ); we do."""
    for name in TALKER_FOLDERS:
        path = REALBAGS / BAGS[name]
        assert _count(path, '/topic') == 10 and not reference(path).raw
        result = run_bag(path, '--out-bag', tmp_path / name)
        assert result.returncode == 0 and 'could not be read' not in result.stderr, result.stderr
        assert 'Read 20 messages' in result.stdout
        assert sum(map(len, reference(tmp_path / name).raw.values())) == 20
        result = run_bag(path, '--topics', '/topic', '--vector-input', 'euler')
        one_line_error(result, '/topic', 'carries no orientation')


# ---- misuse on the real bags: refused before anything is written ---------------------------


def test_writing_over_or_into_a_real_bag_is_refused(tmp_path):
    walker = REALBAGS / BAGS['walker_bot']
    husky = REALBAGS / BAGS['husky']
    db3 = next(p for p in walker.iterdir() if p.suffix == '.db3')
    for args, needle in (
        ([walker, '--csv', db3], 'input bag folder'),
        ([walker, '--plot', walker / 'metadata.yaml'], 'input bag folder'),
        ([walker, '--out-bag', walker], 'is the input'),
        ([husky, '--csv', husky], 'is the input'),
        ([walker, walker, '--csv', tmp_path / 'x.csv'], 'again'),
        ([walker, db3, '--csv', tmp_path / 'x.csv'], 'part of'),
        ([walker, '--csv', tmp_path / 'x', '--plot', tmp_path / 'x'], 'same file'),
    ):
        one_line_error(run_bag(*args), needle)
        assert listing(tmp_path) == []
    assert_untouched()


# ---- a metadata.yaml that lies about a topic's type ---------------------------------------


@pytest.mark.parametrize(
    'wrong_type', ['geometry_msgs/msg/PoseStamped', 'made_up_msgs/msg/Nothing']
)
def test_a_lying_metadata_yaml_is_reported_not_a_silent_partial_csv(
    tmp_path, monkeypatch, wrong_type
):
    bag = tmp_path / 'walker'
    shutil.copytree(REALBAGS / BAGS['walker_bot'], bag)
    for path in bag.iterdir():
        path.chmod(0o644)
    metadata = bag / 'metadata.yaml'
    text = metadata.read_text()
    imu = '        name: /imu\n        type: sensor_msgs/msg/Imu\n'
    assert text.count(imu) == 1
    metadata.write_text(text.replace(imu, f'        name: /imu\n        type: {wrong_type}\n'))
    # The storage reader reads /imu as its storage file has it, and says where metadata.yaml
    # differs.
    result = run_bag(bag, '--csv', tmp_path / 'x.csv', '--out-bag', tmp_path / 'copy')
    assert result.returncode == 0, result.stderr
    notes = result.stderr.splitlines()
    assert notes == [
        'rotation_converter bag: note: metadata.yaml counts 4016 messages of /imu, '
        'the storage holds 0'
    ]
    rows = read_csv(tmp_path / 'x.csv')
    assert sum(r['topic'] == '/imu' for r in rows) == 4016
    assert '/odom' in {r['topic'] for r in rows}
    assert len(read_orientations(bag)['/imu'].values) == 4016
    # rosbags yields no /imu message: reported, never a silently partial CSV.
    monkeypatch.setenv('ROTATION_CONVERTER_READER', 'rosbags')
    result = run_bag(bag, '--csv', tmp_path / 'y.csv', '--out-bag', tmp_path / 'copy2')
    assert result.returncode == 0, result.stderr
    notes = [
        line
        for line in result.stderr.splitlines()
        if line.startswith('rotation_converter bag: note: /imu:')
    ]
    assert len(notes) == 1 and '4016 of 4016' in notes[0] and 'could not be read' in notes[0]
    assert 'give the storage file' in notes[0]
    assert 'messages that could not be read: /imu (4016 of 4016' in result.stdout
    topics = {r['topic'] for r in read_csv(tmp_path / 'y.csv')}
    assert '/imu' not in topics and '/odom' in topics
    if wrong_type in _store().fielddefs:  # a known type: selected, read, and none of it came
        with pytest.warns(UnreadMessagesWarning, match='/imu: 4016 of 4016'):
            series = read_orientations(bag)
    else:  # no definition: not selected, and said so
        assert f'/imu ({wrong_type})' in result.stdout.split('no message definition')[1]
        series = read_orientations(bag)
    assert '/imu' not in series and '/odom' in series
    # Given as its storage file, the bag is read as the storage file has it: /imu whole.
    db3 = next(p for p in bag.iterdir() if p.suffix == '.db3')
    whole = run_bag(db3, '--topics', '/imu', '--csv', tmp_path / 'imu.csv')
    assert whole.returncode == 0 and 'could not be read' not in whole.stderr + whole.stdout
    assert len(read_csv(tmp_path / 'imu.csv')) == 4016


# ---- the plot's layout, looked at from the figure -----------------------------------------


def test_plot_rows_per_topic_lines_per_frame_and_markers_for_lone_samples(tmp_path):
    plot = PlotOutput(tmp_path / 'p.png', ('roll', 'pitch', 'yaw'), False, 'sxyz')
    convert_bag([REALBAGS / BAGS['roomba']], sink=plot.add)
    figure = plot.figure()
    panels = figure.axes
    titles = [axes.get_title() for axes in panels if axes.get_title()]
    assert [t.split()[0] for t in titles] == ['/imu', '/odom', '/tf', '/tf_static']
    assert len(panels) == 4 * 3 and plot.notes == []
    static = panels[9:12]  # the /tf_static row: roll, pitch, yaw
    lines = [line for line in static[0].get_lines() if len(line.get_xdata())]
    ref = reference(REALBAGS / BAGS['roomba'])
    children = [child for topic, child in ref.series if topic == '/tf_static']
    assert len(lines) == min(len(children), PLOT_MAX_SERIES)
    assert all(line.get_marker() == 'o' for line in lines)  # one or a few samples each: markers
    legend = panels[11].get_legend()
    assert [text.get_text() for text in legend.get_texts()] == children[:PLOT_MAX_SERIES]
    imu = [line for line in panels[0].get_lines() if len(line.get_xdata())]
    assert len(imu) == 1 and imu[0].get_marker() in ('None', None, '')  # a long series: a line
    width, height = figure.get_size_inches() * figure.dpi
    assert width == PLOT_WIDTH_PIXELS and height <= PLOT_MAX_HEIGHT_PIXELS
