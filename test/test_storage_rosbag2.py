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
The storage reader on whole recordings: every real bag, split bags, compression, bad folders.

The reference is rosbags' raw Reader: over a bag folder, and over each of its storage files
(a real folder's metadata.yaml may describe a topic's QoS unlike its storage file, and then
rosbags' folder reader yields none of its messages, where this reader reads what is stored).
"""

import heapq
import os
from pathlib import Path
import shutil
import tempfile

from bag_helpers import (
    has_bags, header, imu, listing, REALBAGS_JAZZY, require_realbags, STORE, tree_hashes,
    write_bag,
)
from blocked_imports import run_blocked
import pytest
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from rotation_converter.storage import open_bag, StorageError, Unsupported
from rotation_converter.storage.rosbag2 import storage_files
from ruamel.yaml import YAML
from storage_helpers import (
    McapTopic, read_all, rosbags_connections, rosbags_messages, write_mcap
)

IMU = 'sensor_msgs/msg/Imu'
FOLDERS = ['walker_bot/bag_list', 'roomba/rosbag_recording', 'rosbag2/talker_mcap',
           'rosbag2/talker_sqlite3', 'jazzy/service_events_sqlite3', 'jazzy/service_events_mcap']
FILES = ['walker_bot/bag_list/bag_list_0.db3', 'roomba/rosbag_recording/rosbag_recording_0.db3',
         'gazebo_tutorials/my_bag.db3', 'rosbag2/talker_mcap/talker.mcap',
         'rosbag2/talker_sqlite3/talker.db3',
         'jazzy/service_events_sqlite3/bag_with_topics_and_service_events.db3',
         'jazzy/service_events_mcap/bag_with_topics_and_service_events.mcap']
ROS1 = ['robot_localization/test1.bag', 'robot_localization/test2.bag']


def _real(name):
    root = require_realbags()
    if name.startswith('jazzy/'):
        if not has_bags(REALBAGS_JAZZY):
            pytest.skip(f'no Jazzy bags at {REALBAGS_JAZZY}')
        return REALBAGS_JAZZY / name[len('jazzy/'):]
    return root / name


def test_the_lists_name_every_real_bag():
    root = require_realbags()
    found = set()
    for base, prefix in ((root, ''), (REALBAGS_JAZZY, 'jazzy/')):
        for folder, _, names in os.walk(base):
            relative = os.path.relpath(folder, base)
            if 'metadata.yaml' in names and relative != 'gazebo_tutorials':
                found.add(prefix + relative)
            found.update(prefix + os.path.join(relative, n) for n in names
                         if n.endswith(('.db3', '.mcap', '.bag')))
    listed = set(FOLDERS + FILES + ROS1)
    if not has_bags(REALBAGS_JAZZY):
        listed = {name for name in listed if not name.startswith('jazzy/')}
    assert found == listed


def _channels(bag):
    return sorted((c.topic, c.msgtype, c.serialization_format, c.schema) for c in bag.channels)


@pytest.mark.parametrize('name', FILES)
def test_a_real_storage_file_reads_as_rosbags_reads_it(name):
    path = _real(name)
    bag, got, _ = read_all([path], max_messages=1000)
    assert got == rosbags_messages(path) and got
    assert _channels(bag) == sorted(
        (c.topic, c.msgtype, c.ext.serialization_format, c.msgdef.data)
        for c in rosbags_connections(path))
    assert not bag.truncations and not bag.notes


@pytest.mark.parametrize('name', FOLDERS)
def test_a_real_bag_folder_reads_its_files_as_rosbags_does(name):
    folder = _real(name)
    bag, got, _ = read_all([folder], max_messages=1000)
    files = [folder / n for n in YAML(typ='safe').load(
        (folder / 'metadata.yaml').read_text())['rosbag2_bagfile_information'][
            'relative_file_paths']]
    assert bag.files == tuple(files)
    assert got == [m for f in files for m in rosbags_messages(f)] and got
    folder_read = rosbags_messages(folder)  # the topics rosbags' folder reader yields
    yielded = {m[0] for m in folder_read}
    assert [m for m in got if m[0] in yielded] == folder_read
    counts = {c.topic: c.msgcount for c in rosbags_connections(folder)}
    assert {c.topic: c.message_count for c in bag.channels} == counts
    assert not bag.truncations and not bag.notes


@pytest.mark.parametrize('name', ROS1)
def test_a_ros1_bag_is_unsupported(name):
    path = _real(name)
    with pytest.raises(Unsupported, match='ROS 1'):
        open_bag([path])


def test_a_folder_whose_metadata_names_a_missing_file_is_an_error():
    folder = _real('gazebo_tutorials')
    with pytest.raises(StorageError) as caught:
        open_bag([folder])
    assert 'rosbag2_2024_11_24-17_59_42_0.db3' in str(caught.value)
    assert str(folder) in str(caught.value)


def test_a_real_recording_cut_at_70_percent_keeps_its_complete_chunks(tmp_path):
    source = _real('jazzy/service_events_mcap/bag_with_topics_and_service_events.mcap')
    data = source.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:int(len(data) * 0.7)])
    bag, got, _ = read_all([cut])
    # Its one chunk ends before 70 %: every message is recovered.
    assert got == rosbags_messages(source) and len(got) == 10
    (truncation,) = bag.truncations
    assert truncation.messages_recovered == 10
    assert truncation.last_receive_ns == max(t for _, t, _ in got)
    # The channels defined in its chunk; /events/write_split (no message) was in the summary.
    topics = {c.topic for c in rosbags_connections(source)}
    assert {c.topic for c in bag.channels} == topics - {'/events/write_split'}


# ---- generated bags -------------------------------------------------------------------------

def _imu_messages(count, start, topics=('/imu', '/imu2')):
    out = []
    for i in range(count):
        for topic in topics:
            msg = imu(header(i, 0, 'base'), (0.0, 0.0, 0.0, 1.0))
            out.append((topic, IMU, start + 100 * i, msg))
    return out


def _split_bag(tmp_path, storage, names=('c', 'a', 'b'), count=200):
    """Write a split bag folder: its files' time ranges (and metadata order) as ``names``."""
    folder = tmp_path / 'split'
    folder.mkdir()
    suffix = '.db3' if storage == 'sqlite3' else '.mcap'
    infos = []
    for i, name in enumerate(names):
        part = write_bag(tmp_path / f'part{i}', storage, _imu_messages(count, 10**9 * (i + 1)))
        shutil.copyfile(part / f'part{i}{suffix}', folder / f'{name}{suffix}')
        infos.append(YAML(typ='safe').load((part / 'metadata.yaml').read_text()))
    info = infos[0]['rosbag2_bagfile_information']
    info['relative_file_paths'] = [f'{n}{suffix}' for n in names]
    info['message_count'] = sum(x['rosbag2_bagfile_information']['message_count'] for x in infos)
    for topic in info['topics_with_message_count']:
        topic['message_count'] *= len(names)
    info['files'] = []
    yaml = YAML()
    with open(folder / 'metadata.yaml', 'w') as out:
        yaml.dump(infos[0], out)
    return folder


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_split_bag_is_read_in_metadata_order(tmp_path, storage):
    folder = _split_bag(tmp_path, storage)
    before, names = tree_hashes(folder), listing(folder)
    bag, got, _ = read_all([folder], max_messages=150)
    assert [f.stem for f in bag.files] == ['c', 'a', 'b']
    assert got == rosbags_messages(folder) and len(got) == 1200
    times = [t for _, t, _ in got]
    assert times == sorted(times) and times[0] < 2 * 10**9 <= times[-1]
    assert [c.message_count for c in bag.channels] == [600, 600] and not bag.notes
    assert tree_hashes(folder) == before and listing(folder) == names


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_folder_without_metadata_reads_its_files_as_given(tmp_path, storage):
    folder = _split_bag(tmp_path, storage, names=('bag_0', 'bag_1', 'bag_2'))
    (folder / 'metadata.yaml').unlink()
    bag, got, _ = read_all([folder], max_messages=100)
    files = storage_files(folder)
    assert bag.files == tuple(files) and [f.stem for f in files] == ['bag_0', 'bag_1', 'bag_2']
    streams = [rosbags_messages(f) for f in files]
    assert got == list(heapq.merge(*streams, key=lambda m: m[1])) and len(got) == 1200
    (note,) = bag.notes
    assert note == (f'{folder} has no metadata.yaml: read its 3 storage files as given '
                    f'(`ros2 bag reindex {folder}` writes one)')


@pytest.mark.parametrize('offset', [50, 0])  # 0: every time in both files (the first file first)
def test_storage_files_given_together_are_merged_by_receive_time(tmp_path, offset):
    first = write_bag(tmp_path / 'one', 'sqlite3', _imu_messages(100, 0, ('/imu',)))
    second = write_bag(tmp_path / 'two', 'mcap', _imu_messages(100, offset, ('/imu', '/other')))
    paths = [first / 'one.db3', second / 'two.mcap']
    bag, got, _ = read_all(paths, max_messages=64)
    streams = [rosbags_messages(p) for p in paths]
    assert got == list(heapq.merge(*streams, key=lambda m: m[1]))
    assert bag.storage == 'mixed' and bag.files == tuple(paths)
    assert [(c.topic, c.message_count) for c in bag.channels] == [('/imu', None), ('/other', 100)]


def test_split_file_names_sort_numerically(tmp_path):
    for name in ('bag_10.db3', 'bag_2.mcap', 'bag_0.db3', 'bag_1.db3.zstd', 'notes.txt'):
        (tmp_path / name).write_bytes(b'')
    assert [p.name for p in storage_files(tmp_path)] == [
        'bag_0.db3', 'bag_1.db3.zstd', 'bag_2.mcap', 'bag_10.db3']


def _compressed_bag(path, storage, mode, count=300):
    writer = Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()])
    writer.set_compression(mode, CompressionFormat.ZSTD)
    with writer:
        connections = {}
        for topic, type_name, receive, msg in _imu_messages(count, 5 * 10**8):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, type_name, typestore=STORE)
            writer.write(connections[topic], receive, bytes(STORE.serialize_cdr(msg, type_name)))
    return path


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_file_compression_is_undone_in_a_temporary_folder(tmp_path, storage):
    folder = _compressed_bag(tmp_path / 'bag', storage, CompressionMode.FILE)
    (stored,) = [p for p in folder.iterdir() if p.name.endswith('.zstd')]
    before, names = tree_hashes(folder), listing(folder)
    temporary = set(Path(tempfile.gettempdir()).glob('rotation_converter_zstd_*'))
    bag, got, _ = read_all([folder])
    assert got == rosbags_messages(folder) and len(got) == 600
    assert bag.files == (stored,)
    _, direct, _ = read_all([stored])
    assert direct == got
    assert set(Path(tempfile.gettempdir()).glob('rotation_converter_zstd_*')) == temporary
    assert tree_hashes(folder) == before and listing(folder) == names


def test_a_damaged_compressed_file_is_named_as_the_user_gave_it(tmp_path):
    import zstandard

    path = tmp_path / 'bag.mcap.zstd'
    path.write_bytes(zstandard.ZstdCompressor().compress(b'not an mcap at all'))
    with pytest.raises(StorageError) as caught:
        open_bag([path])
    assert str(caught.value) == f'{path}: not an mcap file (no mcap magic at its start)'
    broken = tmp_path / 'broken.db3.zstd'
    broken.write_bytes(b'no zstd frame')
    with pytest.raises(StorageError, match='does not decompress') as caught:
        open_bag([broken])
    assert str(caught.value).startswith(f'{broken}: ')


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_message_compression_gives_the_decompressed_messages(tmp_path, storage):
    folder = _compressed_bag(tmp_path / 'bag', storage, CompressionMode.MESSAGE)
    bag, got, _ = read_all([folder], max_messages=77)
    with Reader(folder) as reader:
        assert reader.compression_mode == 'message'
    assert got == rosbags_messages(folder) and len(got) == 600
    assert all(data[:4] == b'\x00\x01\x00\x00' for _, _, data in got)


def test_mcap_chunk_compression_from_rosbags_writer(tmp_path):
    folder = _compressed_bag(tmp_path / 'bag', 'mcap', CompressionMode.STORAGE, count=5000)
    _, got, _ = read_all([folder], max_messages=1000)
    assert got == rosbags_messages(folder) and len(got) == 10_000


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_metadata_counts_that_disagree_with_the_storage_are_noted(tmp_path, storage):
    folder = write_bag(tmp_path / 'bag', storage, _imu_messages(100, 0))
    yaml = YAML()
    document = yaml.load((folder / 'metadata.yaml').read_text())
    document['rosbag2_bagfile_information']['topics_with_message_count'][0]['message_count'] = 70
    with open(folder / 'metadata.yaml', 'w') as out:
        yaml.dump(document, out)
    bag, got, _ = read_all([folder])
    assert len(got) == 200
    assert bag.notes == ('metadata.yaml counts 70 messages of /imu, the storage holds 100',)


@pytest.mark.parametrize('change, error, text', [
    (lambda info: info.update(version=10), Unsupported, 'version 10'),
    (lambda info: info.update(storage_identifier='lance'), Unsupported, "'lance'"),
    (lambda info: info.update(compression_mode='file', compression_format='bz2'), Unsupported,
     "'bz2'"),
    (lambda info: info.update(relative_file_paths=['gone.db3']), StorageError, 'gone.db3'),
    (lambda info: info.pop('relative_file_paths'), StorageError, 'relative_file_paths'),
])
def test_bad_metadata_is_one_line_naming_it(tmp_path, change, error, text):
    folder = write_bag(tmp_path / 'bag', 'sqlite3', _imu_messages(10, 0))
    yaml = YAML()
    document = yaml.load((folder / 'metadata.yaml').read_text())
    change(document['rosbag2_bagfile_information'])
    with open(folder / 'metadata.yaml', 'w') as out:
        yaml.dump(document, out)
    with pytest.raises(error) as caught:
        open_bag([folder])
    assert text in str(caught.value) and str(folder) in str(caught.value)
    assert '\n' not in str(caught.value)


def test_paths_that_are_no_bag(tmp_path):
    with pytest.raises(StorageError, match='does not exist'):
        open_bag([tmp_path / 'nothing'])
    (tmp_path / 'empty').mkdir()
    with pytest.raises(StorageError, match='no metadata.yaml and no storage file'):
        open_bag([tmp_path / 'empty'])
    (tmp_path / 'notes.txt').write_text('hello')
    with pytest.raises(Unsupported, match='not a rosbag2 storage file'):
        open_bag([tmp_path / 'notes.txt'])
    with pytest.raises(StorageError, match='no bag given'):
        open_bag([])


def test_batches_can_be_read_twice_and_the_bag_closes_its_copies(tmp_path):
    folder = _compressed_bag(tmp_path / 'bag', 'sqlite3', CompressionMode.FILE, count=50)
    with open_bag([folder]) as bag:
        ids = [c.id for c in bag.channels]
        first = [b.message(i) for b in bag.batches(ids) for i in range(len(b))]
        second = [b.message(i) for b in bag.batches(ids[:1]) for i in range(len(b))]
        copies = set(Path(tempfile.gettempdir()).glob('rotation_converter_zstd_*'))
        assert copies
    assert len(first) == 100 and second == first[::2]
    assert all(not p.exists() for p in copies)


# ---- ROS-free at run time --------------------------------------------------------------------

# What test_layers.py blocks for the ROS-free layers.
BLOCKED = ('rclpy', 'rosbags', 'pyarrow', 'geometry_msgs', 'sensor_msgs', 'std_msgs')

STORAGE_READ = """
    from pathlib import Path
    from rotation_converter.storage import open_bag

    counts = []
    for path in sys.argv[2:]:
        with open_bag([Path(path)]) as bag:
            counts.append(sum(len(b) for b in bag.batches([c.id for c in bag.channels])))
    print(*counts)
"""


def test_the_storage_reader_reads_bags_without_ros_rosbags_or_pyarrow(tmp_path):
    """Not only its imports: reading mcap (zstd, lz4) and sqlite3 bags loads none of them."""
    topics = [McapTopic('/imu', 'sensor_msgs/msg/Imu')]
    chunks = [[(0, t, b'\x00\x01\x00\x00' + bytes(8)) for t in range(s, s + 50)]
              for s in range(0, 200, 50)]
    paths = []
    for compression in ('zstd', 'lz4'):
        paths.append(tmp_path / f'{compression}.mcap')
        write_mcap(paths[-1], topics, chunks, compression)
    paths.append(write_bag(tmp_path / 'db3', 'sqlite3', [
        ('/imu', 'sensor_msgs/msg/Imu', t, imu(header(0, t, 'f'), (0.0, 0.0, 0.0, 1.0)))
        for t in range(30)]))
    result = run_blocked(STORAGE_READ, BLOCKED, *map(str, paths))
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.split() == ['200', '200', '30']
