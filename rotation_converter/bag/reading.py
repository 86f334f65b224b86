"""Reading bags in chunks: open the inputs, pick the orientation topics, decode their rotations.

Every input error becomes a BagError naming the file.  ROS 2 messages whose
type matches ROS 2 Jazzy's definition are decoded from their bytes (cdr.py);
anything else (ROS 1 bags, other definitions) is deserialized by rosbags and
read through messages.py.  Nothing here converts rotations.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection

from .. import messages
from . import cdr
from .definitions import reference_typestore
from .errors import BagError

# Messages read before the chunk is converted and written: bounds memory whatever the bag's length.
CHUNK_MESSAGES = 65536
NANOSECONDS_PER_SECOND = 1_000_000_000
QUATERNION = "quaternion"
VECTOR = "vector"
TF_MESSAGE_TYPE = cdr.TF_MESSAGE_TYPE
SeriesKey = Any  # topic (str), or (topic, child_frame) for TFMessage


@dataclass(frozen=True)
class TopicSource:
    """A selected topic: its type and whether it holds quaternions or Vector3s."""

    topic: str
    type_name: str
    kind: str
    fast: bool

    @property
    def is_tf(self) -> bool:
        """Whether it is a tf2_msgs/TFMessage topic (one series per child frame)."""
        return self.type_name == TF_MESSAGE_TYPE


@dataclass(frozen=True)
class Rows:
    """One chunk of one series: receive times, header stamps (ns), frame ids and raw rotations."""

    key: SeriesKey
    source: TopicSource
    child_frame: Optional[str]
    receive_ns: np.ndarray
    stamp_ns: np.ndarray
    frame_ids: np.ndarray
    values: np.ndarray

    @property
    def stamped(self) -> bool:
        """Whether the type has a header (else stamp_ns is the receive time)."""
        return self.source.is_tf or messages.layout_for(self.source.type_name).header is not None


@dataclass
class Chunk:
    """What one read step gives: the series rows, the raw messages (when copying) and how many were read."""

    rows: list[Rows]
    raw: Optional[list[tuple[Connection, int, bytes]]]
    messages_read: int


def describe_inputs(paths: Sequence[Path]) -> str:
    """The inputs as they appear in error messages."""
    return ", ".join(str(path) for path in paths)


def _bag_problem(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return f"not a readable bag ({text})"


def open_inputs(paths: Sequence[Path]) -> AnyReader:
    """An open AnyReader over the inputs, read as one recording; BagError names the first bad input."""
    for path in paths:
        if not path.exists():
            raise BagError(str(path), "no such file or directory")
        _check_one(path)
    reader = AnyReader(list(paths), default_typestore=reference_typestore())
    try:
        reader.open()
    except Exception as exc:  # rosbags raises many types (AnyReaderError, apsw errors, OSError, ...)
        raise BagError(describe_inputs(paths), _bag_problem(exc)) from None
    return reader


def _check_one(path: Path) -> None:
    """Open and close one input alone, so that an error names that file."""
    try:
        reader = AnyReader([path], default_typestore=reference_typestore())
        reader.open()
    except Exception as exc:
        raise BagError(str(path), _bag_problem(exc)) from None
    reader.close()


def topic_types(reader: AnyReader) -> dict[str, str]:
    """Topic -> message type name of every topic in the bag."""
    return {conn.topic: conn.msgtype for conn in reader.connections}


def _kind(type_name: str) -> Optional[str]:
    name = messages.canonical_type_name(type_name)
    if name in messages.ORIENTATION_LAYOUTS or name == TF_MESSAGE_TYPE:
        return QUATERNION
    if name in messages.VECTOR_LAYOUTS:
        return VECTOR
    return None


def _fast_decodable(reader: AnyReader, type_name: str) -> bool:
    """Whether the bag's definition of the type is Jazzy's (CDR, same hash): then cdr.py reads its bytes."""
    if not reader.is2 or (type_name not in cdr.CDR_LAYOUTS and type_name != TF_MESSAGE_TYPE):
        return False
    try:
        return reader.typestore.hash_rihs01(type_name) == reference_typestore().hash_rihs01(type_name)
    except Exception:  # a definition rosbags cannot hash: let rosbags deserialize it
        return False


def select_topics(
    reader: AnyReader, paths: Sequence[Path], topics: Optional[Sequence[str]], vector_input: Optional[str]
) -> list[TopicSource]:
    """The topics to convert: those asked for (each must exist and carry a rotation), or every one that does."""
    types = topic_types(reader)
    where = describe_inputs(paths)
    supported = ", ".join(messages.SUPPORTED_TYPES + (TF_MESSAGE_TYPE,))
    if topics:
        for topic in topics:
            if topic not in types:
                known = ", ".join(sorted(types)) or "none"
                raise BagError(where, f"no topic {topic!r} in the bag (its topics: {known})")
            kind = _kind(types[topic])
            if kind is None:
                raise BagError(where, f"topic {topic!r} is {types[topic]}, which carries no orientation (supported: {supported})")
            if kind == VECTOR and vector_input is None:
                raise BagError(
                    where, f"topic {topic!r} is {types[topic]}: say what its vectors are with --vector-input rotation_vector|euler"
                )
        chosen = list(dict.fromkeys(topics))
    else:
        chosen = [
            topic for topic in sorted(types)
            if (kind := _kind(types[topic])) == QUATERNION or (kind == VECTOR and vector_input is not None)
        ]
        if not chosen:
            raise BagError(where, f"no topic carries an orientation (supported: {supported})")
    return [
        TopicSource(topic, messages.canonical_type_name(types[topic]), _kind(types[topic]), _fast_decodable(reader, types[topic]))
        for topic in chosen
    ]


def iter_chunks(
    reader: AnyReader, paths: Sequence[Path], sources: Sequence[TopicSource], *,
    copy_all: bool = False, chunk_messages: int = CHUNK_MESSAGES,
) -> Iterator[Chunk]:
    """Chunks of at most ``chunk_messages`` messages in receive-time order, decoded per series."""
    by_topic = {source.topic: source for source in sources}
    connections = [conn for conn in reader.connections if copy_all or conn.topic in by_topic]
    where = describe_inputs(paths)
    raw: Optional[list] = [] if copy_all else None
    pending: dict[str, tuple[list[int], list[bytes], list[Connection]]] = {topic: ([], [], []) for topic in by_topic}
    count = 0
    # One reader: its own message stream (AnyReader's merge of several readers costs per message).
    stream = reader.readers[0] if len(reader.readers) == 1 else reader
    try:
        for connection, timestamp, data in stream.messages(connections=connections):
            bucket = pending.get(connection.topic)
            if bucket is not None:
                bucket[0].append(timestamp)
                bucket[1].append(data)
                bucket[2].append(connection)
            if raw is not None:
                raw.append((connection, timestamp, data))
            count += 1
            if count == chunk_messages:
                yield Chunk(_decode_pending(reader, by_topic, pending, where), raw, count)
                pending = {topic: ([], [], []) for topic in by_topic}
                raw = [] if copy_all else None
                count = 0
    except BagError:
        raise
    except Exception as exc:  # a truncated or corrupt storage file fails in the middle of the stream
        raise BagError(where, f"corrupt or truncated bag ({str(exc).strip() or type(exc).__name__})") from None
    if count:
        yield Chunk(_decode_pending(reader, by_topic, pending, where), raw, count)


def _decode_pending(reader: AnyReader, by_topic: dict[str, TopicSource], pending: dict, where: str) -> list[Rows]:
    rows: list[Rows] = []
    for topic, (timestamps, datas, connections) in pending.items():
        if not datas:
            continue
        source = by_topic[topic]
        receive = np.array(timestamps, dtype=np.int64)
        try:
            decoded = cdr.decode(datas, source.type_name) if source.fast else _deserialize(reader, datas, connections, source)
        except (cdr.CdrError, AnyReaderError, AttributeError, TypeError, ValueError) as exc:
            raise BagError(where, f"topic {topic!r}: corrupt message ({exc})") from None
        rows.extend(_split_series(source, receive, decoded))
    return rows


def _split_series(source: TopicSource, receive: np.ndarray, decoded: cdr.DecodedRows) -> list[Rows]:
    """Rows per series: the topic, or one per child frame for TFMessage."""
    receive_ns = receive[decoded.message_index]
    stamped = source.is_tf or messages.layout_for(source.type_name).header is not None
    stamp_ns = decoded.sec * NANOSECONDS_PER_SECOND + decoded.nanosec if stamped else receive_ns
    if not source.is_tf:
        return [Rows(source.topic, source, None, receive_ns, stamp_ns, decoded.frame_ids, decoded.values)]
    series = []
    children = decoded.child_frames
    for child in dict.fromkeys(children.tolist()):
        at = np.flatnonzero(children == child)
        series.append(Rows((source.topic, child), source, child, receive_ns[at], stamp_ns[at], decoded.frame_ids[at], decoded.values[at]))
    return series


def _deserialize(reader: AnyReader, datas: list[bytes], connections: list[Connection], source: TopicSource) -> cdr.DecodedRows:
    """The slow path: rosbags deserializes each message, messages.py reads its fields."""
    index, sec, nanosec, frames, children, values = [], [], [], [], [], []
    for message_index, (data, connection) in enumerate(zip(datas, connections)):
        msg = reader.deserialize(data, connection.msgtype)
        if source.is_tf:
            items = [(transform, messages.layout_for(cdr.TRANSFORM_STAMPED_TYPE)) for transform in msg.transforms]
        else:
            items = [(msg, messages.layout_for(source.type_name))]
        for item, layout in items:
            header = messages.header_of(item, layout)
            index.append(message_index)
            sec.append(header.stamp.sec if header is not None else 0)
            nanosec.append(header.stamp.nanosec if header is not None else 0)
            frames.append(header.frame_id if header is not None else "")
            children.append(messages.child_frame_of(item, layout) or "")
            values.append(messages.quat_of(item, layout) if source.kind == QUATERNION else messages.vector_of(item, layout))
    width = 4 if source.kind == QUATERNION else 3
    return cdr.DecodedRows(
        np.array(index, dtype=np.int64), np.array(sec, dtype=np.int64), np.array(nanosec, dtype=np.int64),
        np.array(frames, dtype=object), np.array(children, dtype=object),
        np.array(values, dtype=np.float64).reshape(-1, width),
    )
