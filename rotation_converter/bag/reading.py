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
Reading bags in chunks: the selected topics' messages, decoded into series of raw rotations.

A chunk is one Batch of the recording (bag/inputs.py); its messages of a
topic are decoded from their bytes (messages/batch.py) when its selection
says so, else deserialized by rosbags and read through the field path.  A
path with [*] gives one series per element: keyed by the element's
child_frame_id when it has one (TFMessage), else by its index; each row takes
the element's own header when it has one, else the message's.
Nothing here converts rotations.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
from rosbags.interfaces import Connection
from rosbags.serde import SerdeError

from .inputs import describe_inputs, Recording
from .selection import Skipped, TopicSource
from .. import messages, storage
from ..files.errors import BagError
from ..messages import batch
from ..messages.cdr import CdrError
from ..messages.fieldpaths import (
    element_child_frame,
    element_header,
    element_series_name,
    FieldPathError,
    resolve_field_path,
)
from ..messages.vocabulary import QUATERNION

# Messages read before the chunk is converted and written: bounds memory whatever the bag's length.
CHUNK_MESSAGES = 65536
NANOSECONDS_PER_SECOND = 1_000_000_000
# A series' key: the topic (str), '<topic>[<i>]' (str) per element without a child frame, or
# (topic, child_frame).
SeriesKey = Any
UNREAD = 'messages that could not be read'


@dataclass(frozen=True)
class Rows:
    """
    One chunk of one series: receive times, header stamps (ns), frame ids, raw rotations.

    ``child_frame``/``element``: what names an element-wise series (child
    frame, or the [*] indices); ``stamped``: the values have a header (else
    stamp_ns is the receive time); ``covariance`` (N, 9) rad^2 as stored,
    when asked for and the source has one.
    """

    key: SeriesKey
    source: TopicSource
    child_frame: Optional[str]
    receive_ns: np.ndarray
    stamp_ns: np.ndarray
    frame_ids: np.ndarray
    values: np.ndarray
    element: Optional[tuple[int, ...]] = None
    stamped: bool = True
    covariance: Optional[np.ndarray] = None

    @property
    def label(self) -> str:
        """
        Return the series name in CSV's topic column.

        The topic, or '<topic>[<i>]' for an element without a child frame.
        """
        return self.key if isinstance(self.key, str) else self.key[0]


@dataclass
class Chunk:
    """
    What one read step gives: series rows, raw messages if copying, messages read per topic.

    ``fast``/``deserialized``: messages decoded from the bytes / by rosbags.
    """

    rows: list[Rows]
    raw: Optional[list[tuple[Connection, int, bytes]]]
    messages_read: int
    per_topic: dict[str, int] = field(default_factory=dict)
    fast: int = 0
    deserialized: int = 0


def iter_chunks(
    recording: Recording,
    paths: Sequence[Path],
    sources: Sequence[TopicSource],
    *,
    copy_all: bool = False,
    chunk_messages: int = CHUNK_MESSAGES,
    covariance: bool = False,
) -> Iterator[Chunk]:
    """
    Chunks of at most ``chunk_messages`` messages in receive-time order, decoded per series.

    Each chunk is one Batch of the recording (storage reader or rosbags);
    a topic whose source is ``fast`` is decoded from the bytes, any other
    deserialized by rosbags per message.
    """
    by_topic = {source.topic: source for source in sources}
    connections = [c for c in recording.connections if copy_all or c.topic in by_topic]
    where = describe_inputs(paths)
    # Batch channel id -> position of its topic in ``sources`` (-1: copied only).
    topic_number = {source.topic: n for n, source in enumerate(sources)}
    ids = [recording.channel_id(c) for c in connections]
    lookup = np.full(max(ids, default=0) + 1, -1, dtype=np.int64)
    for connection, channel in zip(connections, ids):
        number = topic_number.get(connection.topic, -1)
        # A connection of the topic with another type (a metadata.yaml that lies) is not decoded
        # as the selected type: copied only, and unread_topics reports its messages.
        type_name = messages.canonical_type_name(connection.msgtype)
        if number >= 0 and type_name == sources[number].type_name:
            lookup[channel] = number
    by_id = recording.by_id
    try:
        for packed in recording.batches(connections, chunk_messages):
            numbers = lookup[packed.channel_ids]
            chunk = Chunk([], None, len(packed))
            for number, source in enumerate(sources):
                at = np.flatnonzero(numbers == number)
                if len(at):
                    chunk.rows.extend(
                        _decode_topic(recording, packed, at, source, where, covariance, chunk)
                    )
                    chunk.per_topic[source.topic] = len(at)
            if copy_all:
                chunk.raw = [
                    (by_id[channel], receive, packed.message(i))
                    for i, (channel, receive) in enumerate(
                        zip(packed.channel_ids.tolist(), packed.receive_ns.tolist())
                    )
                ]
                chunk.per_topic = dict(Counter(conn.topic for conn, _time, _data in chunk.raw))
            del packed, numbers  # its buffer is not held while the chunk is used, nor the next
            yield chunk
    except BagError:
        raise
    except storage.StorageError as exc:
        raise BagError(exc.path, f'corrupt or truncated bag ({exc.problem})') from None
    except (
        Exception
    ) as exc:  # a truncated or corrupt storage file fails in the middle of the stream (rosbags)
        raise BagError(
            where, f'corrupt or truncated bag ({str(exc).strip() or type(exc).__name__})'
        ) from None


def unread_topics(
    recording: Recording, paths: Sequence[Path], read: Mapping[str, int], topics: Iterable[str]
) -> list[Skipped]:
    """
    Find topics of which fewer messages came than the bag counts (a metadata.yaml that lies).

    rosbags yields no message of a topic whose type, serialization format or
    QoS in a bag folder's metadata.yaml differ from its storage file's; such
    a topic would silently be missing.  Topics the storage reader has no
    count of are not checked (it says where counts and storage disagree).
    """
    advice = (
        ": the bag folder's metadata.yaml does not describe the topic as its storage file does "
        '(type, format or QoS); give the storage file (.db3, .mcap) itself to read what it holds'
        if any(path.is_dir() for path in paths)
        else ''
    )
    expected: dict[str, int] = {}
    types: dict[str, str] = {}
    for connection in recording.connections:
        expected[connection.topic] = expected.get(connection.topic, 0) + connection.msgcount
        types.setdefault(connection.topic, connection.msgtype)
    unread = []
    for topic in topics:
        got, want = read.get(topic, 0), expected.get(topic, 0)
        if got < want:
            unread.append(
                Skipped(
                    topic,
                    types[topic],
                    UNREAD,
                    f'{want - got} of {want} {types[topic]} messages could not be read{advice}',
                )
            )
    return unread


def _decode_topic(
    recording: Recording,
    packed: storage.Batch,
    at: np.ndarray,
    source: TopicSource,
    where: str,
    covariance: bool,
    chunk: Chunk,
) -> list[Rows]:
    """Decode one topic's messages of a Batch (positions ``at``); count them per path."""
    receive = packed.receive_ns[at]
    want_covariance = covariance and source.covariance is not None
    try:
        if source.fast:
            decoded = batch.decode_packed(
                packed.buffer,
                packed.offsets[at],
                packed.lengths[at],
                source.type_name,
                source.path_text,
                want_covariance,
            )
            chunk.fast += len(at)
        else:
            by_id = recording.by_id
            types = [by_id[c].msgtype for c in packed.channel_ids[at].tolist()]
            datas = [packed.message(i) for i in at.tolist()]
            msgs = [recording.deserialize(data, msgtype) for data, msgtype in zip(datas, types)]
            decoded = decode_messages(msgs, source, want_covariance)
            chunk.deserialized += len(at)
    except (CdrError, SerdeError, AttributeError, TypeError, ValueError) as exc:
        raise BagError(where, f'topic {source.topic!r}: corrupt message ({exc})') from None
    return split_series(source, receive, decoded)


def split_series(
    source: TopicSource, receive: np.ndarray, decoded: batch.DecodedRows
) -> list[Rows]:
    """
    Split a decoded chunk into Rows per series.

    A series is the topic; for a [*] path, one per child frame, or per element
    index without one.
    """
    receive_ns = receive[decoded.message_index]
    stamp_ns = (
        decoded.sec * NANOSECONDS_PER_SECOND + decoded.nanosec if decoded.stamped else receive_ns
    )

    def rows(
        key: SeriesKey, at: Any, child: Optional[str], element: Optional[tuple[int, ...]]
    ) -> Rows:
        covariance = decoded.covariance[at] if decoded.covariance is not None else None
        return Rows(
            key,
            source,
            child,
            receive_ns[at],
            stamp_ns[at],
            decoded.frame_ids[at],
            decoded.values[at],
            element,
            decoded.stamped,
            covariance,
        )

    if not source.elementwise:
        return [rows(source.topic, slice(None), None, None)]
    series = []
    if decoded.child_frames is not None:
        children = decoded.child_frames
        for child in dict.fromkeys(children.tolist()):
            series.append(
                rows((source.topic, child), np.flatnonzero(children == child), child, None)
            )
        return series
    unique, inverse = np.unique(decoded.element_index, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    for number, element in enumerate(map(tuple, unique.tolist())):
        series.append(
            rows(
                element_series_name(source.topic, element),
                np.flatnonzero(inverse == number),
                None,
                element,
            )
        )
    return series


def decode_messages(
    msgs: Sequence[Any], source: TopicSource, covariance: bool = False
) -> batch.DecodedRows:
    """
    Decode deserialized messages the generic way: every value the source's field path names.

    One row per value.

    A fixed index past an array's end gives a NaN row (a bad sample); the
    element's own header is used when it has one, else the message's.
    """
    width = messages.QUATERNION_WIDTH if source.kind == QUATERNION else messages.VECTOR_WIDTH
    names = ('x', 'y', 'z', 'w')[:width]
    nan_row = (float('nan'),) * width
    index, elements, fields = [], [], []
    stamped = True
    with_covariance = covariance and source.covariance is not None
    has_child = False
    for message_index, msg in enumerate(msgs):
        try:
            items = list(resolve_field_path(msg, source.path))
        except FieldPathError:
            if source.elementwise:
                continue  # an inner fixed index missing in this message: nothing to convert
            items = [((), None, msg)]
        for indices, value, owner in items:
            header = element_header(msg, owner)
            stamped = header is not None
            child = element_child_frame(msg, owner) if source.elementwise else None
            has_child = has_child or child is not None
            index.append(message_index)
            elements.append(indices)
            fields.append((
                header.stamp.sec if stamped else 0,
                header.stamp.nanosec if stamped else 0,
                header.frame_id if stamped else '',
                child or '',
                nan_row if value is None else tuple(getattr(value, name) for name in names),
                messages.rotation_covariance_of(msg, source.covariance)
                if with_covariance
                else None,
            ))
    return batch.rows_of(
        index,
        elements,
        fields,
        width=width,
        steps=sum(1 for step in source.path if step.index == '*'),
        stamped=stamped,
        child_frames=has_child,
        covariance=with_covariance,
    )
