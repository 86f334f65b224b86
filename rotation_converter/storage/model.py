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
What a storage reader gives: channels, packed batches of messages, truncations, errors.

Times are integer nanoseconds (the recorder's receive time). No ROS, no rosbags here.
"""

from collections.abc import Collection, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np


class StorageError(Exception):
    """
    A recording this reader cannot read: ``str()`` is ONE line naming the file and the problem.

    ``path`` is the file or folder named, ``problem`` what is wrong with it.
    """

    def __init__(self, path, problem: str):
        self.path = str(path)
        self.problem = ' '.join(str(problem).split())
        super().__init__(f'{self.path}: {self.problem}')


class Unsupported(StorageError):
    """
    Something this reader does not handle but rosbags might.

    A ROS 1 .bag, an unknown storage or compression, a storage-file feature not implemented.
    Never raised for a merely damaged file.
    """


@dataclass(frozen=True)
class Channel:
    """
    One topic of one type in a recording.

    ``id`` is unique within one StorageBag (across split files); ``msgtype`` as stored
    (``'sensor_msgs/msg/Imu'``; a service event ``'pkg/srv/X_Event'``); ``schema_encoding``
    ``'ros2msg'``, ``'ros2idl'`` or ``''`` (no definition stored); ``message_count`` what the
    metadata or the mcap summary says, None when unknown.
    """

    id: int  # noqa: A003 (the interface's name)
    topic: str
    msgtype: str
    serialization_format: str
    schema_encoding: str
    schema: str
    offered_qos_profiles: str
    type_description_hash: str
    message_count: Optional[int]


@dataclass(frozen=True)
class Batch:
    """
    Messages of the selected channels, in receive-time order within the batch.

    ``channel_ids``, ``receive_ns`` (ns), ``offsets`` and ``lengths`` are int64 arrays of shape
    (N,); ``buffer`` is a read-only uint8 array (M,) holding the serialized messages as rosbags'
    ``Reader.messages()`` yields them (CDR with its 4-byte encapsulation header), decompressed.
    Message ``i`` is ``buffer[offsets[i]:offsets[i] + lengths[i]]``.
    """

    channel_ids: np.ndarray
    receive_ns: np.ndarray
    buffer: np.ndarray
    offsets: np.ndarray
    lengths: np.ndarray

    def __len__(self) -> int:
        """Return the number of messages."""
        return len(self.channel_ids)

    def message(self, i: int) -> bytes:
        """Return message ``i``'s bytes."""
        start = int(self.offsets[i])
        return self.buffer[start:start + int(self.lengths[i])].tobytes()


@dataclass(frozen=True)
class Truncation:
    """
    What a damaged storage file gave: the complete, CRC-checked part was read.

    ``messages_recovered`` counts the messages of ALL channels recovered from ``file``;
    ``last_receive_ns`` the latest receive time among them (None if none); ``problem`` one line.
    """

    file: str
    messages_recovered: int
    last_receive_ns: Optional[int]
    problem: str


class StorageBag:
    """
    One recording: a bag folder (split files in metadata order) or storage files given as one.

    ``storage`` is ``'sqlite3'``, ``'mcap'`` or ``'mixed'``; ``files`` the storage files read, in
    read order; ``notes`` one-line facts for a summary; ``truncations`` is filled while
    ``batches()`` runs and final once it is exhausted. A context manager (exit closes it).
    """

    storage: str
    files: tuple[Path, ...]
    channels: tuple[Channel, ...]
    notes: tuple[str, ...]
    truncations: list[Truncation]

    def batches(self, channel_ids: Collection[int], max_messages: int = 65536) -> Iterator[Batch]:
        """
        Yield every message of those channels, in the order rosbags' Reader.messages() does.

        At most ``max_messages`` per batch; memory is bounded by a batch and one storage chunk.
        Each call re-reads from the start.
        """
        raise NotImplementedError

    def close(self) -> None:
        """Release the files and remove any temporary copy."""

    def __enter__(self) -> 'StorageBag':
        return self

    def __exit__(self, *exc) -> None:
        self.close()
