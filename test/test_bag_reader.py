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
The bag tool on the package's own storage reader, from the outside (the installed command).

Each recording that rosbags refused or read short (service events, a -wal,
a killed recorder's mcap, a split folder without metadata.yaml) is a
regression test here; every real ROS 2 bag and every generated case gives,
CSV and Parquet, the same bytes as the rosbags reader
(ROTATION_CONVERTER_READER=rosbags).
"""

from datetime import datetime, timezone
import io
from pathlib import Path
import shutil
import sqlite3

from bag_helpers import (
    has_bags,
    header,
    imu,
    listing,
    quat,
    read_csv,
    REALBAGS,
    REALBAGS_JAZZY,
    run_bag,
    STORE,
    tree_hashes,
    write_bag,
)
from fleet_helpers import quaternions, run_cli
import pyarrow.parquet as pq
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from rotation_converter.fleet.dataset import records

READER_VARIABLE = 'ROTATION_CONVERTER_READER'
IMU = 'sensor_msgs/msg/Imu'
BASE_NS = 1_700_000_000 * 10**9
PROG = 'rotation_converter bag: '

need_realbags = pytest.mark.skipif(
    not has_bags(REALBAGS) or not has_bags(REALBAGS_JAZZY),
    reason=f'no real bags at {REALBAGS} and {REALBAGS_JAZZY} (shared/ beside the repository, '
    'as in CI)',
)


def imu_raws(count, seed=0):
    """Return ``count`` serialized Imu messages (stamps and quaternions all different)."""
    return [
        bytes(STORE.serialize_cdr(imu(header(1000 + i, 7 * i % 10**9, 'imu_link'), q), IMU))
        for i, q in enumerate(quaternions(count, seed))
    ]


def write_imu_bag(path, storage, raws, *, first=0, compression=None, topic='/imu'):
    """Write a ROS 2 bag of the Imu messages ``raws`` (receive times from ``first``)."""
    writer = Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()])
    if compression is not None:
        writer.set_compression(compression, CompressionFormat.ZSTD)
    writer.open()
    conn = writer.add_connection(topic, IMU, typestore=STORE)
    for i, raw in enumerate(raws):
        writer.write(conn, BASE_NS + (first + i) * 1_000_000, raw)
    writer.close()
    return path


def converted(tmp_path, monkeypatch, inputs, name, *args, rosbags=False):
    """Run the command with --csv and --parquet; return (result, CSV bytes, Parquet bytes)."""
    csv, parquet = tmp_path / f'{name}.csv', tmp_path / f'{name}.parquet'
    if rosbags:
        monkeypatch.setenv(READER_VARIABLE, 'rosbags')
    else:
        monkeypatch.delenv(READER_VARIABLE, raising=False)
    result = run_bag(*inputs, '--csv', csv, '--parquet', parquet, *args)
    monkeypatch.delenv(READER_VARIABLE, raising=False)
    assert result.returncode == 0, result.stderr
    return result, csv.read_bytes(), parquet.read_bytes()


def assert_same_as_rosbags(tmp_path, monkeypatch, bag, *args, rosbags_inputs=None):
    """
    CSV bytes and Parquet table of the storage reader equal those of the rosbags reader.

    ``rosbags_inputs``: what rosbags is given instead of ``bag`` (the files of a folder
    without metadata.yaml, which rosbags does not open).
    """
    mine, csv, table = converted(tmp_path, monkeypatch, [bag], 'mine', *args)
    theirs, csv_r, table_r = converted(
        tmp_path, monkeypatch, rosbags_inputs or [bag], 'rosbags', *args, rosbags=True
    )
    assert 'Read by rosbags' not in mine.stdout
    assert f'Read by rosbags: {READER_VARIABLE}=rosbags' in theirs.stdout
    assert csv == csv_r
    assert table == table_r  # the Parquet files, byte for byte
    assert pq.read_metadata(io.BytesIO(table)).num_rows > 0
    return mine, csv


def paragraph_counts(stdout):
    """Return (fast, rosbags): the messages each path decoded, as the summary says."""
    words = stdout.split('Decoded ')[1].split()
    return int(words[0]), int(words[6])


# ---- service events: not converted, copied, everything else read ------------------------------


@need_realbags
@pytest.mark.parametrize('name', ['service_events_mcap', 'service_events_sqlite3'])
def test_service_event_topics_are_not_converted_and_copied_whole(tmp_path, name):
    bag = REALBAGS_JAZZY / name
    before = tree_hashes(bag)
    out = tmp_path / 'copy'
    result = run_bag(bag, '--out-bag', out)
    assert result.returncode == 0, result.stderr
    assert tree_hashes(bag) == before
    text = result.stdout
    assert text.count('\n') == 1 and 'MSG:' not in text + result.stderr  # no schema dump
    said = text.split('service events (a srv type; --out-bag copies them): ')[1]
    assert said.startswith('/test_service1/_service_event, /test_service2/_service_event')
    with Reader(bag) as reader:
        want = {c.topic: (c.msgtype, c.msgdef, c.digest) for c in reader.connections}
        messages = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    with Reader(out) as reader:
        got = {c.topic: (c.msgtype, c.msgdef, c.digest) for c in reader.connections}
        copied = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert got == want  # the srv types' stored definitions too
    assert sorted(copied) == sorted(messages)
    assert sum(topic.endswith('/_service_event') for topic, _t, _d in copied) == 8
    assert f'Read {len(messages)} messages' in text


@need_realbags
def test_asking_for_a_service_event_topic_is_one_line(tmp_path):
    result = run_bag(
        REALBAGS_JAZZY / 'service_events_mcap', '--topics', '/test_service1/_service_event'
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'service events' in lines[0] and 'BasicTypes_Event' in lines[0]


# ---- a -wal beside the .db3: everything SQLite sees ------------------------------------------


def wal_bag(tmp_path, total=3500, in_wal=500):
    """Return a bag folder copied while its recorder ran: the last ``in_wal`` messages in -wal."""
    raws = imu_raws(total)
    live = write_imu_bag(tmp_path / 'live', 'sqlite3', raws[: total - in_wal])
    db3 = next(live.glob('*.db3'))
    connection = sqlite3.connect(db3)
    assert connection.execute('PRAGMA journal_mode=WAL').fetchone() == ('wal',)
    connection.execute('PRAGMA wal_autocheckpoint=0')
    connection.executemany(
        'INSERT INTO messages (topic_id, timestamp, data) VALUES (1, ?, ?)',
        [(BASE_NS + i * 1_000_000, raws[i]) for i in range(total - in_wal, total)],
    )
    connection.commit()
    copy = tmp_path / 'copied'
    copy.mkdir()
    for path in live.iterdir():  # while the writer still has the database open
        if not path.name.endswith('-shm'):
            shutil.copyfile(path, copy / path.name)
    connection.close()
    wal = copy / f'{db3.name}-wal'
    assert wal.stat().st_size > in_wal * len(raws[0])
    return copy


def test_a_wal_is_read_through_a_copy_and_said(tmp_path):
    bag = wal_bag(tmp_path)
    before = tree_hashes(bag)
    names = listing(bag)
    result = run_bag(bag, '--csv', tmp_path / 'x.csv')
    assert result.returncode == 0, result.stderr
    assert len(read_csv(tmp_path / 'x.csv')) == 3500
    assert 'Read 3500 messages' in result.stdout
    notes = [line for line in result.stderr.splitlines() if 'write-ahead log' in line]
    assert len(notes) == 1 and 'temporary copy' in notes[0], result.stderr
    assert tree_hashes(bag) == before and listing(bag) == names  # nothing written beside it


# ---- a killed recorder's mcap: every complete chunk, one line ---------------------------------


def cut_mcap(tmp_path, total=20_000, fraction=0.7):
    """Return an mcap bag folder whose storage file ends at ``fraction`` (no summary, footer)."""
    bag = write_imu_bag(tmp_path / 'killed', 'mcap', imu_raws(total))
    data = next(bag.glob('*.mcap'))
    whole = data.read_bytes()
    data.write_bytes(whole[: int(len(whole) * fraction)])
    return bag


def iso(ns):
    seconds, fraction = divmod(ns, 10**9)
    moment = datetime.fromtimestamp(seconds, tz=timezone.utc)
    return f'{moment:%Y-%m-%dT%H:%M:%S}.{fraction:09d}Z'


def test_a_truncated_mcap_gives_its_complete_chunks_and_one_line(tmp_path):
    bag = cut_mcap(tmp_path)
    for given in (bag, next(bag.glob('*.mcap'))):
        csv = tmp_path / 'x.csv'
        result = run_bag(given, '--csv', csv)
        assert result.returncode == 0, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, result.stderr
        rows = read_csv(csv)
        assert 10_000 < len(rows) < 14_000  # most of the 70 %: every complete 1 MiB chunk
        last = int(rows[-1]['receive_time'].replace('.', ''))
        assert lines[0].startswith(
            f'{PROG}truncated: {len(rows)} messages recovered, up to {iso(last)} ('
        )
        assert [int(r['receive_time'].replace('.', '')) for r in rows] == [
            BASE_NS + i * 1_000_000 for i in range(len(rows))
        ]
        assert f'Read {len(rows)} messages' in result.stdout
        csv.unlink()


def test_a_truncated_mcap_is_recorded_in_the_fleet_manifest(tmp_path):
    fleet = tmp_path / 'fleet'
    fleet.mkdir()
    bag = cut_mcap(fleet)
    whole = write_imu_bag(fleet / 'whole', 'sqlite3', imu_raws(50))
    out = tmp_path / 'ds'
    result = run_cli('fleet', fleet, '--out', out, '--jobs', '1')
    assert result.returncode == 0, result.stderr
    by_input = {Path(record['input']).name: record for record in records(out)}
    truncated = by_input[bag.name]
    rows = truncated['partitions'][0]['rows']
    record = truncated['truncated']
    assert record['messages_recovered'] == rows == truncated['messages'] > 10_000
    assert record['up_to'] == iso(record['last_receive_ns'])
    assert record['last_receive_ns'] == BASE_NS + (rows - 1) * 1_000_000
    assert record['files'] == [str(next(bag.glob('*.mcap')))]
    assert by_input[whole.name]['truncated'] is None
    line = f'truncated: {rows} messages recovered, up to {record["up_to"]} ('
    assert any(note.startswith(line) for note in truncated['notes'])
    # on stderr too, one line naming the bag, as the bag command says it
    said = [text for text in result.stderr.splitlines() if 'truncated:' in text]
    assert len(said) == 1, result.stderr
    assert said[0].startswith(f'rotation_converter fleet: {truncated["bag"]}: {line}'), said


# ---- a split folder without metadata.yaml -----------------------------------------------------


def split_folder(tmp_path, storage):
    """Two storage files of one recording (the second later), in a folder without metadata."""
    raws = imu_raws(3000)
    first = write_imu_bag(tmp_path / 'part0', storage, raws[:1700])
    second = write_imu_bag(tmp_path / 'part1', storage, raws[1700:], first=1700)
    folder = tmp_path / 'split'
    folder.mkdir()
    suffix = '.db3' if storage == 'sqlite3' else '.mcap'
    for number, part in enumerate((first, second)):
        shutil.copyfile(next(part.glob(f'*{suffix}')), folder / f'split_{number}{suffix}')
    return folder


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_split_folder_without_metadata_is_read_in_receive_order(tmp_path, storage):
    folder = split_folder(tmp_path, storage)
    result = run_bag(folder, '--csv', tmp_path / 'x.csv')
    assert result.returncode == 0, result.stderr
    assert 'no metadata.yaml' in result.stderr
    receive = [int(r['receive_time'].replace('.', '')) for r in read_csv(tmp_path / 'x.csv')]
    assert receive == [BASE_NS + i * 1_000_000 for i in range(3000)]


# ---- the storage reader equals the rosbags reader, bit for bit --------------------------------

REAL_ROS2 = ['walker_bot/bag_list', 'roomba/rosbag_recording', 'gazebo_tutorials/my_bag.db3']


@need_realbags
@pytest.mark.parametrize('name', REAL_ROS2)
def test_real_bags_read_the_same_as_with_rosbags(tmp_path, monkeypatch, name):
    mine, _csv = assert_same_as_rosbags(tmp_path, monkeypatch, REALBAGS / name, '--degrees')
    fast, deserialized = paragraph_counts(mine.stdout)
    assert fast > 0  # Humble bags without definitions: Jazzy's layouts, read from the bytes
    mine, _csv = assert_same_as_rosbags(tmp_path, monkeypatch, REALBAGS / name, '--covariance')


@need_realbags
@pytest.mark.parametrize(
    'name',
    [
        'rosbag2/talker_mcap',
        'rosbag2/talker_sqlite3',
        'rosbag2/talker_mcap/talker.mcap',
        'rosbag2/talker_sqlite3/talker.db3',
    ],
)
def test_bags_without_orientation_copy_the_same_as_with_rosbags(tmp_path, monkeypatch, name):
    """--out-bag of the storage reader holds what rosbags' raw reader reads from the input."""
    bag = REALBAGS / name
    monkeypatch.delenv(READER_VARIABLE, raising=False)
    result = run_bag(bag, '--out-bag', tmp_path / 'copy')
    assert result.returncode == 0, result.stderr
    storage_file = bag if bag.is_file() else next(p for p in bag.iterdir() if p.suffix != '.yaml')
    with AnyReader([storage_file]) as reader:
        want = sorted((c.topic, t, bytes(d)) for c, t, d in reader.messages())
    with Reader(tmp_path / 'copy') as reader:
        got = sorted((c.topic, t, bytes(d)) for c, t, d in reader.messages())
    assert got == want and len(want) > 10


def generated_cases(tmp_path):
    """Bags of every case the storage reader handles, each with Imu, PoseStamped and TF."""
    from fleet_helpers import ros2_messages

    cases = {}
    for storage in ('sqlite3', 'mcap'):
        cases[storage] = write_bag(tmp_path / f'plain_{storage}', storage, ros2_messages(300, 1))
        for mode in (CompressionMode.FILE, CompressionMode.MESSAGE):
            path = tmp_path / f'{mode.name.lower()}_{storage}'
            cases[f'{storage} {mode.name.lower()} compression'] = write_imu_bag(
                path, storage, imu_raws(400, 2), compression=mode
            )
        cases[f'{storage} split, no metadata.yaml'] = split_folder(tmp_path / storage, storage)
    cases['mcap zstd chunks'] = write_imu_bag(
        tmp_path / 'zstd_chunks', 'mcap', imu_raws(9000, 3), compression=CompressionMode.STORAGE
    )
    cases['sqlite3 with a -wal'] = wal_bag(tmp_path)
    return cases


@pytest.fixture(scope='module')
def cases(tmp_path_factory):
    return generated_cases(tmp_path_factory.mktemp('cases'))


CASE_NAMES = [
    'sqlite3',
    'mcap',
    'sqlite3 file compression',
    'mcap file compression',
    'sqlite3 message compression',
    'mcap message compression',
    'sqlite3 split, no metadata.yaml',
    'mcap split, no metadata.yaml',
    'mcap zstd chunks',
]


@pytest.mark.parametrize('case', CASE_NAMES)
def test_generated_bags_read_the_same_as_with_rosbags(tmp_path, monkeypatch, cases, case):
    bag = cases[case]
    # rosbags opens no folder without metadata.yaml: it is given the storage files
    files = sorted(bag.iterdir()) if 'no metadata' in case else None
    mine, csv = assert_same_as_rosbags(
        tmp_path, monkeypatch, bag, '--to', 'quaternion', rosbags_inputs=files
    )
    fast, deserialized = paragraph_counts(mine.stdout)
    assert fast == int(mine.stdout.split('Read ')[1].split()[0]) and deserialized == 0


ODD_IMU_MSG = """\
std_msgs/Header header
float32 temperature
geometry_msgs/Quaternion orientation
"""


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_standard_type_defined_otherwise_is_deserialized_by_rosbags(
    tmp_path, monkeypatch, storage
):
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    odd = get_typestore(Stores.EMPTY)
    odd.register({name: fields for name, fields in STORE.fielddefs.items() if name != IMU})
    odd.register(get_types_from_msg(ODD_IMU_MSG, IMU))  # Jazzy's name, another layout
    assert odd.hash_rihs01(IMU) != STORE.hash_rihs01(IMU)
    make = odd.types[IMU]
    bag = tmp_path / 'odd_imu'
    with Writer(bag, version=9, storage_plugin=StoragePlugin[storage.upper()]) as writer:
        conn = writer.add_connection('/imu', IMU, typestore=odd)
        for i, q in enumerate(quaternions(30, 3)):
            msg = make(header(10 + i, i, 'imu_link'), 0.5 * i, quat(q))
            writer.write(conn, BASE_NS + i, bytes(odd.serialize_cdr(msg, IMU)))
    mine, _csv = assert_same_as_rosbags(tmp_path, monkeypatch, bag)
    assert paragraph_counts(mine.stdout) == (0, 30)


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_definition_that_does_not_parse_costs_its_topic_only(tmp_path, storage):
    bag = tmp_path / 'odd'
    raws = imu_raws(40)
    with Writer(bag, version=9, storage_plugin=StoragePlugin[storage.upper()]) as writer:
        good = writer.add_connection('/imu', IMU, typestore=STORE)
        broken = writer.add_connection(
            '/broken', 'odd_msgs/msg/Broken', msgdef='float64[[ nonsense\n', rihs01='RIHS01_00'
        )
        text, _ = STORE.generate_msgdef(IMU, ros_version=2)
        lying = writer.add_connection(  # a real definition with another type's hash
            '/lying', 'odd_msgs/msg/Lying', msgdef=text.replace(IMU, 'odd_msgs/msg/Lying'),
            rihs01=STORE.hash_rihs01('geometry_msgs/msg/Pose'),
        )
        for i, raw in enumerate(raws):
            for conn in (good, broken, lying):
                writer.write(conn, BASE_NS + i, raw)
    out = tmp_path / 'copy'
    result = run_bag(bag, '--csv', tmp_path / 'x.csv', '--out-bag', out)
    assert result.returncode == 0, result.stderr
    assert len(read_csv(tmp_path / 'x.csv')) == 40 and result.stderr == ''
    assert (
        'a message definition that does not parse (--out-bag copies it): /broken' in result.stdout
    )
    assert (
        'a message definition that does not match its hash (--out-bag copies it): /lying'
        in result.stdout
    )
    with Reader(out) as reader:
        copied = {}
        for conn, _t, data in reader.messages():
            copied.setdefault(conn.topic, []).append(bytes(data))
    assert copied['/broken'] == copied['/lying'] == raws


# Run the bag command's main in a child; print the heavy modules it loaded that it does not need.
LOADED = """
import runpy, sys
sys.argv = ['rotation_converter', 'bag', *sys.argv[1:]]
try:
    runpy.run_module('rotation_converter', run_name='__main__')
except SystemExit as end:
    assert end.code in (0, None), end.code
unneeded = ('pandas', 'pyarrow.compute', 'numpy.ma', 'rosbags.highlevel', 'rosbags.rosbag1')
print(sorted(m for m in sys.modules if m.startswith('rosbags.typesys.stores.ros2_') or any(
    m == name or m.startswith(name + '.') for name in unneeded)))
"""


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_the_bag_command_loads_no_module_it_does_not_need(tmp_path, storage):
    """Neither pandas (0.8 s), pyarrow.compute (80 ms), numpy.ma (30 ms) nor rosbags' readers."""
    import subprocess
    import sys

    bag = write_imu_bag(tmp_path / 'bag', storage, imu_raws(100))
    result = subprocess.run(
        [sys.executable, '-c', LOADED, str(bag), '--csv', str(tmp_path / 'x.csv'),
         '--parquet', str(tmp_path / 'x.parquet'), '--quiet'],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == '[]', result.stdout
