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
The storage reader on sqlite3 storage files (.db3): rosbags' order, a write-ahead log, damage.

SQLite is the reference: what rosbags' raw Reader gives, and where a write-ahead log holds
messages that rosbags (which opens the file immutable) does not see, what SQLite itself sees.
Every test runs through both ways to SQLite: apsw and the standard library's sqlite3.
"""

from pathlib import Path
import shutil
import sqlite3
import tempfile

from bag_helpers import (
    header, imu, listing, REALBAGS_JAZZY, require_realbags, STORE, tree_hashes, write_bag
)
import pytest
from rotation_converter.storage import sqlite as storage_sqlite
from rotation_converter.storage import StorageError
from storage_helpers import read_all, rosbags_messages

IMU = 'sensor_msgs/msg/Imu'


@pytest.fixture(autouse=True, params=['apsw', 'sqlite3'])
def backend(request, monkeypatch):
    """Run the test through apsw, then through the standard library's sqlite3."""
    monkeypatch.setattr(storage_sqlite, 'BACKEND', request.param)
    return request.param


def test_every_real_db3_reads_as_rosbags_reads_it(backend):
    files = sorted(require_realbags().rglob('*.db3')) + sorted(REALBAGS_JAZZY.rglob('*.db3'))
    assert len(files) >= 4
    for db in files:
        _, got, _ = read_all([db], max_messages=500)
        assert got == rosbags_messages(db) and got, db


def _imu_messages(count, topics=('/imu',), start=1_000_000_000):
    """(topic, type, receive ns, Imu): several topics share each receive time."""
    out = []
    for i in range(count):
        for topic in topics:
            msg = imu(header(i, 7, f'frame_{i % 3}' * (1 + i % 2)), (0.0, 0.0, 0.0, 1.0))
            out.append((topic, IMU, start + 1000 * (i // 2), msg))
    return out


def test_messages_come_as_rosbags_gives_them_ties_included(tmp_path):
    bag = write_bag(tmp_path / 'bag', 'sqlite3', _imu_messages(500, ('/b', '/a', '/c')))
    db = bag / 'bag.db3'
    storage, got, _ = read_all([db], max_messages=97)
    assert got == rosbags_messages(db) and len(got) == 1500
    assert storage.storage == 'sqlite3' and storage.files == (db,)
    assert [(c.topic, c.msgtype, c.serialization_format, c.schema_encoding, c.message_count)
            for c in storage.channels] == [
        (topic, IMU, 'cdr', 'ros2msg', None) for topic in ('/b', '/a', '/c')]
    assert all(c.schema.startswith('std_msgs/Header header') for c in storage.channels)
    for channel in storage.channels:  # one topic alone (its id is not read from the rows)
        _, alone, _ = read_all([db], max_messages=97, channel_ids=[channel.id])
        assert alone == [m for m in got if m[0] == channel.topic] and len(alone) == 500


def _wal_bag(tmp_path, committed=3000, in_wal=500):
    """
    Make a bag copied while its recorder ran: the last ``in_wal`` messages only in its -wal.

    Returns the copied folder (metadata.yaml, bag.db3, bag.db3-wal).
    """
    source = write_bag(tmp_path / 'bag', 'sqlite3', _imu_messages(committed))
    db = source / 'bag.db3'
    later = _imu_messages(committed + in_wal)[committed:]
    connection = sqlite3.connect(db)
    try:
        assert connection.execute('PRAGMA journal_mode=WAL').fetchone() == ('wal',)
        connection.execute('PRAGMA wal_autocheckpoint=0')
        (topic_id,) = connection.execute("SELECT id FROM topics WHERE name = '/imu'").fetchone()
        connection.executemany(
            'INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)',
            [(topic_id, t, bytes(STORE.serialize_cdr(m, IMU))) for _, _, t, m in later])
        connection.commit()
        copied = tmp_path / 'copied'
        copied.mkdir()
        for name in ('metadata.yaml', 'bag.db3', 'bag.db3-wal'):
            shutil.copyfile(source / name, copied / name)
    finally:
        connection.close()
    assert (copied / 'bag.db3-wal').stat().st_size > 0
    return copied


def _sqlite_sees(db):
    """Every message as SQLite itself reads the database (its log recovered), in our order."""
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / db.name
        for suffix in ('', '-wal'):
            shutil.copyfile(f'{db}{suffix}', f'{copy}{suffix}')
        connection = sqlite3.connect(copy)
        try:
            return [(name, t, bytes(data)) for name, t, data in connection.execute(
                'SELECT topics.name, timestamp, data FROM messages JOIN topics '
                'ON topics.id = topic_id ORDER BY timestamp, messages.id')]
        finally:
            connection.close()


def test_a_write_ahead_log_is_read_through_a_copy_never_beside_the_input(tmp_path):
    copied = _wal_bag(tmp_path)
    db = copied / 'bag.db3'
    before, names = tree_hashes(copied), listing(copied)
    assert len(rosbags_messages(db)) == 3000  # rosbags opens it immutable: the log unseen
    temporary = set(Path(tempfile.gettempdir()).glob('rotation_converter_db3_*'))
    bag, got, _ = read_all([db])
    assert got == _sqlite_sees(db) and len(got) == 3500
    assert bag.notes == (f'read {db} with its write-ahead log (bag.db3-wal) through a '
                         'temporary copy',)
    assert tree_hashes(copied) == before and listing(copied) == names
    assert set(Path(tempfile.gettempdir()).glob('rotation_converter_db3_*')) == temporary


def test_a_bag_folder_with_a_write_ahead_log_says_the_metadata_counts_fewer(tmp_path):
    copied = _wal_bag(tmp_path)
    bag, got, _ = read_all([copied])
    assert len(got) == 3500
    assert bag.notes == (
        f'read {copied / "bag.db3"} with its write-ahead log (bag.db3-wal) through a '
        'temporary copy',
        'metadata.yaml counts 3000 messages of /imu, the storage holds 3500',
    )
    assert [c.message_count for c in bag.channels] == [3000]


def test_an_empty_log_beside_it_is_nothing_to_read(tmp_path):
    """What a reader that opened the bag without ``immutable`` leaves: an empty -wal and -shm."""
    bag = write_bag(tmp_path / 'bag', 'sqlite3', _imu_messages(40))
    db = bag / 'bag.db3'
    connection = sqlite3.connect(db)
    connection.execute('PRAGMA journal_mode=WAL')
    connection.close()
    reader = sqlite3.connect(f'file:{db}?mode=ro', uri=True)
    reader.execute('SELECT count(*) FROM messages').fetchone()
    (bag / 'bag.db3-wal').touch()
    assert (bag / 'bag.db3-wal').stat().st_size == 0
    before, names = tree_hashes(bag), listing(bag)
    try:
        storage, got, _ = read_all([db])
        assert got == rosbags_messages(db) and len(got) == 40 and not storage.notes
        assert tree_hashes(bag) == before and listing(bag) == names
    finally:
        reader.close()


def test_without_a_log_nothing_is_written_beside_the_input(tmp_path):
    bag = write_bag(tmp_path / 'bag', 'sqlite3', _imu_messages(50))
    before, names = tree_hashes(bag), listing(bag)
    _, got, _ = read_all([bag / 'bag.db3'])
    assert len(got) == 50
    assert tree_hashes(bag) == before and listing(bag) == names


@pytest.mark.parametrize('content', [b'', b'SQLite format 3\x00' + b'\x00' * 84,
                                     b'not a database, just text\n' * 100])
def test_what_is_not_a_db3_is_a_one_line_error_naming_it(tmp_path, content):
    path = tmp_path / 'broken.db3'
    path.write_bytes(content)
    with pytest.raises(StorageError) as caught:
        read_all([path])
    assert str(path) in str(caught.value) and '\n' not in str(caught.value)


def test_a_database_without_bag_tables_is_an_error(tmp_path):
    path = tmp_path / 'other.db3'
    connection = sqlite3.connect(path)
    connection.execute('CREATE TABLE things (x)')
    connection.commit()
    connection.close()
    with pytest.raises(StorageError, match='no messages and topics tables'):
        read_all([path])
