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
One rosbag2 sqlite3 storage file (.db3) read into packed batches, through SQLite itself.

Opened read-only and never written: ``immutable=1`` when no write-ahead log (or an empty one)
is beside it (an immutable database ignores one); with a ``-wal`` beside it, the database and
its log are copied into a temporary folder and the copy opened, so that SQLite reads what the
log holds.
Messages come as rosbags' reader gives them: ``ORDER BY timestamp``, messages of equal time in
their row order.

SQLite is reached through ``apsw`` where it is installed (rosbags depends on it; it hands rows to
Python faster than the standard library's ``sqlite3``), else through ``sqlite3``: both run the
same queries. ``BACKEND`` names the one in use.
"""

from collections.abc import Iterator
from itertools import islice
from operator import itemgetter
from pathlib import Path
import shutil
import sqlite3
import tempfile
from typing import Optional
from urllib.parse import quote

import numpy as np

from rotation_converter.storage.batching import make_batch
from rotation_converter.storage.model import Batch, Channel, StorageError

try:
    import apsw
except ImportError:  # pragma: no cover (rosbags brings it; the standard library does the same)
    apsw = None

BACKEND = 'apsw' if apsw is not None else 'sqlite3'
ERRORS = (sqlite3.Error,) + ((apsw.Error,) if apsw is not None else ())


def _connect(target: str, uri: bool):
    """Connect to ``target`` (a read-only ``file:`` URI when ``uri``) through BACKEND."""
    if BACKEND == 'apsw':
        flags = (apsw.SQLITE_OPEN_READONLY | apsw.SQLITE_OPEN_URI) if uri else (
            apsw.SQLITE_OPEN_READWRITE)
        return apsw.Connection(target, flags=flags)
    return sqlite3.connect(target, uri=uri, check_same_thread=False)


def _uri(path: Path, query: str) -> str:
    return f'file:{quote(str(path.resolve()))}?{query}'


class SqliteFile:
    """
    One .db3 file: its channels (ids the file's topic ids) and its messages.

    ``note`` says when a write-ahead log was read through a temporary copy.
    """

    storage = 'sqlite3'

    def __init__(self, path: Path):
        self.path = Path(path)
        self.note: Optional[str] = None
        self._copy: Optional[tempfile.TemporaryDirectory] = None
        wal = Path(f'{self.path}-wal')
        try:
            if wal.exists() and wal.stat().st_size > 0:  # an empty log holds nothing
                self.connection = self._open_copy(wal)
            else:
                self.connection = _connect(_uri(self.path, 'mode=ro&immutable=1'), uri=True)
            self.channels = self._read_channels()
        except ERRORS as exc:
            self.close()
            raise StorageError(self.path, f'not a readable sqlite3 bag ({exc})') from None
        except BaseException:
            self.close()
            raise

    def _open_copy(self, wal: Path):
        self._copy = tempfile.TemporaryDirectory(prefix='rotation_converter_db3_')
        copy = Path(self._copy.name) / self.path.name
        try:
            shutil.copyfile(self.path, copy)
            for suffix in ('-wal', '-shm'):
                if Path(f'{self.path}{suffix}').exists():
                    shutil.copyfile(f'{self.path}{suffix}', f'{copy}{suffix}')
        except OSError as exc:
            raise StorageError(self.path, f'cannot copy it with its write-ahead log {wal.name} '
                               f'({exc.strerror or exc})') from None
        self.note = (f'read {self.path} with its write-ahead log ({wal.name}) through a '
                     'temporary copy')
        return _connect(str(copy), uri=False)

    def close(self) -> None:
        connection = getattr(self, 'connection', None)
        if connection is not None:
            connection.close()
            self.connection = None
        if self._copy is not None:
            self._copy.cleanup()
            self._copy = None

    def _read_channels(self) -> list[Channel]:
        cur = self.connection.cursor()
        tables = {row[0] for row in cur.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not {'messages', 'topics'} <= tables:
            raise StorageError(self.path, 'not a rosbag2 sqlite3 bag (no messages and topics '
                               'tables)')
        columns = {row[1] for row in cur.execute('PRAGMA table_info(topics)')}
        definitions = {}
        if 'message_definitions' in tables:
            for name, encoding, text, digest in cur.execute(
                    'SELECT topic_type, encoding, encoded_message_definition, '
                    'type_description_hash FROM message_definitions ORDER BY id'):
                definitions.setdefault(name, (encoding or '', text or '', digest or ''))
        qos = 'offered_qos_profiles' if 'offered_qos_profiles' in columns else "''"
        digest = 'type_description_hash' if 'type_description_hash' in columns else "''"
        channels = []
        for cid, topic, msgtype, fmt, profiles, hashed in cur.execute(
                f'SELECT id, name, type, serialization_format, {qos}, {digest} '
                'FROM topics ORDER BY id'):
            encoding, text, defined_hash = definitions.get(msgtype, ('', '', ''))
            channels.append(Channel(int(cid), topic, msgtype, fmt or '', encoding, text,
                                    profiles or '', hashed or defined_hash, None))
        return channels

    def read(self, wanted: set, truncations: list, size: int = 65536) -> Iterator[Batch]:
        """Yield the messages of the ``wanted`` topic ids, ``ORDER BY timestamp, id``."""
        del truncations  # SQLite reads what is committed; damage is an SQLite error
        ids = sorted(int(i) for i in wanted)
        if not ids:
            return
        one = ids[0] if len(ids) == 1 else None  # one topic: its id is not fetched per row
        columns = 'timestamp, data' if one is not None else 'topic_id, timestamp, data'
        cur = self.connection.cursor()
        try:
            rows = cur.execute(
                f'SELECT {columns} FROM messages '
                f'WHERE topic_id IN ({",".join("?" * len(ids))}) ORDER BY timestamp, id', ids)
            while True:
                page = list(islice(rows, size))
                if not page:
                    return
                batch = _pack(page, one)
                del page  # its row objects are not held while the batch is read, nor the next
                yield batch
        except ERRORS as exc:
            raise StorageError(self.path, f'sqlite3 bag cannot be read ({exc})') from None
        finally:
            cur.close()


def _pack(rows: list, topic_id: Optional[int]) -> Batch:
    """
    Rows of (topic id, timestamp, data), or (timestamp, data) of ``topic_id``, as one batch.

    itemgetter beats zip here (measured).
    """
    count = len(rows)
    first = 0 if topic_id is not None else 1
    datas = list(map(itemgetter(first + 1), rows))
    lengths = np.fromiter(map(len, datas), dtype=np.int64, count=count)
    offsets = np.zeros(count, dtype=np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    if topic_id is not None:
        channel_ids = np.full(count, topic_id, dtype=np.int64)
    else:
        channel_ids = np.fromiter(map(itemgetter(0), rows), dtype=np.int64, count=count)
    return make_batch(channel_ids,
                      np.fromiter(map(itemgetter(first), rows), dtype=np.int64, count=count),
                      np.frombuffer(b''.join(datas), dtype=np.uint8), offsets, lengths)
