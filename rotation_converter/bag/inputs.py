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
Opening the bag tool's inputs, once, as one recording; every error names the file.

A ROS 2 recording (sqlite3, mcap) is read by the package's storage reader
(rotation_converter/storage); a ROS 1 bag, an input that reader does not
handle (storage.Unsupported), or any input when the environment variable
ROTATION_CONVERTER_READER is 'rosbags', is read by rosbags.  Both give the
same Recording: rosbags Connections (what --out-bag copies), the types to
deserialize with (bag_typestore: a definition that does not parse costs its
topic only), and the messages as storage Batches.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Sequence
import os
from pathlib import Path
from typing import Any, Optional

import numpy as np
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag2,
    MessageDefinition,
    MessageDefinitionFormat,
)
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys.store import Typestore

from .definitions import bag_typestore, reference_typestore
from .. import storage
from ..files.errors import BagError

__all__ = [
    'READER_VARIABLE',
    'Recording',
    'describe_inputs',
    'open_inputs',
    'topic_types',
]

# ROTATION_CONVERTER_READER=rosbags: read every input with rosbags (the fallback, and what the
# tests compare the storage reader with).
READER_VARIABLE = 'ROTATION_CONVERTER_READER'
ROSBAGS = 'rosbags'
RIHS01_PREFIX = 'RIHS01_'
ROS1_SUFFIX = '.bag'
SCHEMA_FORMATS = {'ros2msg': MessageDefinitionFormat.MSG, 'ros2idl': MessageDefinitionFormat.IDL}
STORAGE_READER = 'storage'


def describe_inputs(paths: Sequence[Path]) -> str:
    """Return the inputs as they appear in error messages."""
    return ', '.join(str(path) for path in paths)


def _bag_problem(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return f'not a readable bag ({text})'


class Recording:
    """
    The inputs, open as one recording: connections, types, messages in receive-time order.

    ``reader``: 'storage' or 'rosbags' (who reads the files);
    ``rosbags_reason``: why rosbags reads a ROS 2 input ('' otherwise);
    ``unreadable``: topic -> why its messages cannot be deserialized here
    (definitions.SERVICE_EVENTS, UNPARSED, HASH_MISMATCH); ``notes``: one-line
    facts about the storage (a write-ahead log read, counts that disagree).
    """

    def __init__(
        self,
        paths: Sequence[Path],
        connections: Sequence[Connection],
        is2: bool,
        *,
        bag: Optional[storage.StorageBag] = None,
        reader: Any = None,
        rosbags_reason: str = '',
    ) -> None:
        self.paths = list(paths)
        self.connections = list(connections)
        self.is2 = is2
        self.typestore: Typestore
        self.typestore, self.unreadable = bag_typestore(self.connections, is2)
        self.reader = STORAGE_READER if bag is not None else ROSBAGS
        self.rosbags_reason = rosbags_reason
        self._bag = bag
        self._rosbags = reader
        # The Batch channel id of each connection: the storage's, else the connection's position.
        self._ids = {id(c): (c.id if bag is not None else n) for n, c in enumerate(connections)}
        self.by_id = {self._ids[id(c)]: c for c in self.connections}

    @property
    def notes(self) -> tuple[str, ...]:
        """Return what the storage reader noticed about the files."""
        return self._bag.notes if self._bag is not None else ()

    @property
    def truncations(self) -> list[storage.Truncation]:
        """Return the damaged files read so far, and what they gave (final after reading)."""
        return list(self._bag.truncations) if self._bag is not None else []

    def channel_id(self, connection: Connection) -> int:
        """Return the id that a connection's messages carry in a Batch."""
        return self._ids[id(connection)]

    def batches(
        self, connections: Collection[Connection], max_messages: int
    ) -> Iterator[storage.Batch]:
        """Every message of the connections, receive-time order, ``max_messages`` per Batch."""
        if self._bag is not None:
            yield from self._bag.batches(
                [self.channel_id(c) for c in connections], max_messages=max_messages
            )
            return
        yield from _rosbags_batches(self._rosbags, self._ids, connections, max_messages)

    def deserialize(self, data: bytes, msgtype: str) -> Any:
        """Return one message, deserialized with this recording's types (rosbags)."""
        store = self.typestore
        return store.deserialize_cdr(data, msgtype) if self.is2 else store.deserialize_ros1(
            data, msgtype
        )

    def close(self) -> None:
        """Close the files (and remove any temporary copy)."""
        if self._bag is not None:
            self._bag.close()
        if self._rosbags is not None:
            self._rosbags.close()

    def __enter__(self) -> Recording:
        """Return the open recording."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close it."""
        self.close()


def _rosbags_batches(
    reader: Any,
    ids: dict[int, int],
    connections: Collection[Connection],
    max_messages: int,
) -> Iterator[storage.Batch]:
    """Pack rosbags' message stream into Batches (the one reading path downstream)."""
    # One reader: its own message stream (AnyReader's merge of several readers costs per message).
    stream = reader.readers[0] if len(reader.readers) == 1 else reader
    channel, times, datas = [], [], []
    for connection, timestamp, data in stream.messages(connections=list(connections)):
        channel.append(ids[id(connection)])
        times.append(timestamp)
        datas.append(data)
        if len(datas) == max_messages:
            batch = _packed(channel, times, datas)
            channel, times, datas = [], [], []  # not held while the batch is read
            yield batch
    if datas:
        yield _packed(channel, times, datas)


def _packed(channel: list[int], times: list[int], datas: list[bytes]) -> storage.Batch:
    lengths = np.fromiter(map(len, datas), dtype=np.int64, count=len(datas))
    offsets = np.zeros(len(datas), dtype=np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    buffer = np.frombuffer(b''.join(datas), dtype=np.uint8)
    return storage.Batch(
        np.array(channel, dtype=np.int64),
        np.array(times, dtype=np.int64),
        buffer,
        offsets,
        lengths,
    )


def _connection(channel: storage.Channel, bag: storage.StorageBag) -> Connection:
    """Return a storage channel as rosbags describes a connection (what --out-bag copies)."""
    fmt = SCHEMA_FORMATS.get(channel.schema_encoding, MessageDefinitionFormat.NONE)
    digest = channel.type_description_hash
    return Connection(
        id=channel.id,
        topic=channel.topic,
        msgtype=channel.msgtype,
        msgdef=MessageDefinition(
            fmt, channel.schema if fmt != MessageDefinitionFormat.NONE else ''
        ),
        # only a RIHS01 hash is one (rosbag2's test bags store placeholders such as 'hash1')
        digest=digest if digest.startswith(RIHS01_PREFIX) else '',
        msgcount=channel.message_count or 0,
        ext=ConnectionExtRosbag2(
            channel.serialization_format, parse_qos(channel.offered_qos_profiles or [])
        ),
        owner=bag,
    )


def _rosbags_reader(paths: Sequence[Path]) -> Any:
    """Return rosbags' AnyReader of the paths, open, leaving the types to bag_typestore."""
    from rosbags.highlevel import AnyReader  # only here: ROS 1 bags and the fallback

    class TolerantReader(AnyReader):
        """One bad definition costs one topic (bag_typestore), not the whole recording."""

        def _open(self) -> None:
            for reader in self.readers:
                self.stack.enter_context(reader)
            self.connections = [c for reader in self.readers for c in reader.connections]

    reader = TolerantReader(list(paths), default_typestore=reference_typestore())
    reader.open()
    return reader


def _open_rosbags(paths: Sequence[Path], reason: str) -> Recording:
    try:
        reader = _rosbags_reader(paths)
    except Exception as exc:  # rosbags raises many types (AnyReaderError, sqlite3, OSError, ...)
        problem = _bag_problem(exc)
        for path in paths if len(paths) > 1 else ():  # name the one that fails alone, if any
            try:
                _rosbags_reader([path]).close()
            except Exception as alone:
                raise BagError(str(path), _bag_problem(alone)) from None
        raise BagError(describe_inputs(paths), problem) from None
    try:
        return Recording(
            paths, reader.connections, reader.is2, reader=reader, rosbags_reason=reason
        )
    except BaseException:
        reader.close()
        raise


def open_inputs(paths: Sequence[Path]) -> Recording:
    """
    Open the inputs, read as one recording, once.

    BagError names the bad input.
    """
    for path in paths:
        if not path.exists():
            raise BagError(str(path), 'no such file or directory')
    if any(path.suffix == ROS1_SUFFIX for path in paths):
        return _open_rosbags(paths, '')
    if os.environ.get(READER_VARIABLE, '') == ROSBAGS:
        return _open_rosbags(paths, f'{READER_VARIABLE}={ROSBAGS}')
    try:
        bag = storage.open_bag(list(paths))
    except storage.Unsupported as exc:
        return _open_rosbags(paths, exc.problem)
    except storage.StorageError as exc:
        raise BagError(exc.path, f'not a readable bag ({exc.problem})') from None
    try:
        return Recording(paths, [_connection(c, bag) for c in bag.channels], True, bag=bag)
    except BaseException:
        bag.close()
        raise


def topic_types(recording: Recording) -> dict[str, str]:
    """Topic -> message type name of every topic in the bag."""
    return {conn.topic: conn.msgtype for conn in recording.connections}
