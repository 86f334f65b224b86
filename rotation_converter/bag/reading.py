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
Reading bags in chunks: open the inputs, pick the orientation fields, decode their rotations.

Every input error becomes a BagError naming the file.  A topic is converted
through a field path to a geometry_msgs/Quaternion (or a Vector3 with
--vector-input): given with ``--field TOPIC:PATH``, or found by introspecting
the type's definition (the bag's own definitions, registered by AnyReader).
A path with [*] gives one series per element: keyed by the element's
child_frame_id when it has one (TFMessage), else by its index; each row takes
the element's own header when it has one, else the message's.  Pairs of
(type, path) that messages/batch.py knows, in a bag whose definition is Jazzy's, are
decoded from the bytes; everything else is deserialized by rosbags.
Nothing here converts rotations.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection

from .definitions import reference_typestore
from .. import messages
from ..files.errors import BagError, Named, ParameterError
from ..messages import batch
from ..messages.cdr import CdrError
from ..messages.fieldpaths import (
    element_child_frame,
    element_header,
    element_series_name,
    FieldPath,
    FieldPathError,
    format_field_path,
    has_every,
    parse_field_path,
    QUATERNION_TYPE,
    resolve_field_path,
    typestore_field_lister,
)
from ..messages.vocabulary import (
    FIELD_SEPARATOR,
    NoQuaternionField,
    QUATERNION,
    rotation_source,
    RotationSource,
    SeveralQuaternionFields,
    split_topic_path,
    VECTOR,
)

# Messages read before the chunk is converted and written: bounds memory whatever the bag's length.
CHUNK_MESSAGES = 65536
NANOSECONDS_PER_SECOND = 1_000_000_000
# A series' key: the topic (str), '<topic>[<i>]' (str) per element without a child frame, or
# (topic, child_frame).
SeriesKey = Any
# Why a topic of the bag is not converted (Skipped.reason), as the summary says it.
NO_DEFINITION = 'no message definition (neither in the bag nor in ROS 2 Jazzy)'
NO_ORIENTATION = 'no orientation'
VECTOR_ONLY = 'a vector: convert it with --vector-input rotation_vector|euler'
SEVERAL_ORIENTATIONS = 'several orientations: choose one with --field'
UNREAD = 'messages that could not be read'


@dataclass(frozen=True)
class TopicSource:
    """
    A selected topic: its type, the path to its rotation, what the rotation is, how it is read.

    ``kind``: QUATERNION or VECTOR; ``covariance``: the standard layout whose
    rotational covariance goes with this path (Imu, Odometry,
    PoseWithCovariance(Stamped) at their standard path), else None; ``fast``:
    decoded from the CDR bytes by messages/batch.py.
    """

    topic: str
    type_name: str
    kind: str
    path: FieldPath
    fast: bool
    covariance: Optional[messages.Layout] = None

    @property
    def path_text(self) -> str:
        """Return the field path as text ('' for the message itself)."""
        return format_field_path(self.path)

    @property
    def elementwise(self) -> bool:
        """Whether the path has a [*] step: one series per element."""
        return has_every(self.path)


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
    """What one read step gives: series rows, raw messages if copying, messages read per topic."""

    rows: list[Rows]
    raw: Optional[list[tuple[Connection, int, bytes]]]
    messages_read: int
    per_topic: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class Skipped:
    """A topic that is not converted: its name, its type in the bag, and why (a reason above)."""

    topic: str
    type_name: str
    reason: str
    detail: str = ''


@dataclass(frozen=True)
class Selection:
    """The topics to convert, those left out of the default selection (and why), notes."""

    sources: list[TopicSource]
    notes: list[str]
    skipped: list[Skipped] = field(default_factory=list)


def describe_inputs(paths: Sequence[Path]) -> str:
    """Return the inputs as they appear in error messages."""
    return ', '.join(str(path) for path in paths)


def _bag_problem(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return f'not a readable bag ({text})'


def open_inputs(paths: Sequence[Path]) -> AnyReader:
    """
    Open an AnyReader over the inputs, read as one recording.

    BagError names the first bad input.
    """
    for path in paths:
        if not path.exists():
            raise BagError(str(path), 'no such file or directory')
        _check_one(path)
    reader = AnyReader(list(paths), default_typestore=reference_typestore())
    try:
        reader.open()
    except (
        Exception
    ) as exc:  # rosbags raises many types (AnyReaderError, apsw errors, OSError, ...)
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


def parse_fields(fields: Optional[Any]) -> dict[str, FieldPath]:
    """
    Parse --field values to {topic: parsed path}; BagError if malformed.

    ``fields``: 'TOPIC:PATH' strings, or a {topic: path} mapping.
    """
    if not fields:
        return {}
    pairs = list(fields.items()) if isinstance(fields, Mapping) else []
    if not isinstance(fields, Mapping):
        for text in fields:
            try:
                pairs.append(split_topic_path(str(text), require_path=True))
            except FieldPathError as exc:
                raise ParameterError('fields', str(exc)) from None
    parsed: dict[str, FieldPath] = {}
    for topic, path in pairs:
        if topic in parsed:
            raise ParameterError(
                'fields', f'topic {topic!r} is given twice: one field path per topic'
            )
        try:
            parsed[topic] = parse_field_path(path)
        except FieldPathError as exc:
            raise ParameterError('fields', f'{topic}: {exc}') from None
    return parsed


class MissingDefinition(FieldPathError):
    """A type whose definition is neither in the bag nor in the default typestore."""

    def __init__(self, type_name: str) -> None:
        super().__init__(f'the bag has no definition of {type_name}')
        self.type_name = type_name


def _lister(reader: AnyReader) -> Callable[[str], list[tuple[str, str, bool]]]:
    """Return the typestore's field lister; a missing definition raises MissingDefinition."""
    inner = typestore_field_lister(reader.typestore)

    def list_fields(type_name: str) -> list[tuple[str, str, bool]]:
        try:
            return inner(type_name)
        except KeyError:
            raise MissingDefinition(type_name) from None

    return list_fields


def _fast_decodable(reader: AnyReader, type_name: str, path: str) -> bool:
    """
    Whether messages/batch.py reads (type, path) from the bytes.

    It does when it has a decoder for the pair and the bag's definition of the
    type is Jazzy's (CDR, same hash).
    """
    if not reader.is2 or not batch.has_fast_decoder(type_name, path):
        return False
    try:
        return reader.typestore.hash_rihs01(type_name) == reference_typestore().hash_rihs01(
            type_name
        )
    except Exception:  # a definition rosbags cannot hash: let rosbags deserialize it
        return False


def _source(reader: AnyReader, topic: str, rotation: RotationSource) -> TopicSource:
    return TopicSource(
        topic,
        rotation.type_name,
        rotation.kind,
        rotation.path,
        _fast_decodable(reader, rotation.type_name, rotation.path_text),
        rotation.covariance,
    )


def select_topics(
    reader: AnyReader,
    paths: Sequence[Path],
    topics: Optional[Sequence[str]],
    vector_input: Optional[str],
    fields: Optional[Mapping[str, FieldPath]] = None,
    allow_none: bool = False,
) -> Selection:
    """
    Select the topics to convert: those asked for (--topics, --field), else the default selection.

    The default selection is every topic whose type has exactly one orientation.

    Asked-for topics that do not exist, carry no orientation or carry several
    (without --field) are a BagError; in the default selection, the others are
    left out and listed in ``skipped`` with the reason (several orientations
    also with a note naming the paths).  No topic to convert is a BagError
    unless ``allow_none`` (the output bag is then a copy).
    """
    types = topic_types(reader)
    where = describe_inputs(paths)
    fields = dict(fields or {})
    candidates = _candidates(types, where, topics, fields)
    lister = _lister(reader)
    selection = Selection([], [], [])
    for topic in candidates:
        asked = bool(topics) or topic in fields
        try:
            rotation = rotation_source(
                messages.canonical_type_name(types[topic]), lister, fields.get(topic)
            )
        except FieldPathError as exc:
            _not_selected(selection, exc, topic, types[topic], where, fields, asked)
            continue
        if rotation.kind == VECTOR and vector_input is None:
            if asked:
                raise BagError(
                    where,
                    f'topic {topic!r} is {types[topic]}: say what its vectors are with ',
                    Named('vector_input', 'rotation_vector|euler'),
                )
            selection.skipped.append(Skipped(topic, types[topic], VECTOR_ONLY))
            continue
        selection.sources.append(_source(reader, topic, rotation))
    if not selection.sources and not allow_none:
        notes = selection.notes
        raise BagError(
            where,
            'no topic carries an orientation (a geometry_msgs/Quaternion field, or '
            'Vector3(Stamped) with ',
            Named('vector_input'),
            ')' + (f'; {"; ".join(notes)}' if notes else ''),
        )
    return selection


def _candidates(
    types: Mapping[str, str],
    where: str,
    topics: Optional[Sequence[str]],
    fields: Mapping[str, FieldPath],
) -> list[str]:
    """Return the topics to look at: those asked for, else all; BagError for a missing one."""
    for topic in [*(topics or ()), *fields]:
        if topic not in types:
            known = ', '.join(sorted(types)) or 'none'
            raise BagError(where, f'no topic {topic!r} in the bag (its topics: {known})')
    if not topics:
        return sorted(types)
    return list(dict.fromkeys([*topics, *fields]))


def _not_selected(
    selection: Selection,
    exc: FieldPathError,
    topic: str,
    bag_type: str,
    where: str,
    fields: Mapping[str, FieldPath],
    asked: bool,
) -> None:
    """
    Deal with a topic whose rotation rotation_source cannot place.

    A BagError when the topic was asked for; else the topic is left out and listed in
    ``selection.skipped`` (with a note when it has several orientations).
    """
    type_name = messages.canonical_type_name(bag_type)
    if isinstance(exc, SeveralQuaternionFields):
        problem = (
            f'topic {topic!r} is {type_name}, which has {len(exc.paths)} '
            'geometry_msgs/Quaternion fields; choose one with '
        )
        choice = Named('fields', f'{topic}{FIELD_SEPARATOR}PATH')
        choices = f', PATH one of: {", ".join(exc.paths)}'
        if asked:
            raise BagError(where, problem, choice, choices) from None
        selection.notes.append(f'left out {problem}--field {choice.value}{choices}')
        selection.skipped.append(
            Skipped(topic, bag_type, SEVERAL_ORIENTATIONS, ', '.join(exc.paths))
        )
        return
    # a path that does not fit, no quaternion, a missing definition
    if topic in fields:
        field = Named('fields', f'{topic}{FIELD_SEPARATOR}{format_field_path(fields[topic])}')
        raise BagError(where, field, f': {exc}') from None
    if asked:
        reason = f'no {QUATERNION_TYPE} field' if isinstance(exc, NoQuaternionField) else exc
        raise BagError(
            where,
            f'topic {topic!r} is {bag_type}, which carries no orientation '
            f'({reason}; supported: any type with a geometry_msgs/Quaternion field, '
            'and Vector3(Stamped) with ',
            Named('vector_input'),
            ')',
        ) from None
    if isinstance(exc, MissingDefinition):
        detail = bag_type + ('' if exc.type_name == type_name else f', which uses {exc.type_name}')
        selection.skipped.append(Skipped(topic, bag_type, NO_DEFINITION, detail))
    else:
        selection.skipped.append(Skipped(topic, bag_type, NO_ORIENTATION))


def iter_chunks(
    reader: AnyReader,
    paths: Sequence[Path],
    sources: Sequence[TopicSource],
    *,
    copy_all: bool = False,
    chunk_messages: int = CHUNK_MESSAGES,
    covariance: bool = False,
) -> Iterator[Chunk]:
    """Chunks of at most ``chunk_messages`` messages in receive-time order, decoded per series."""
    by_topic = {source.topic: source for source in sources}
    connections = [conn for conn in reader.connections if copy_all or conn.topic in by_topic]
    where = describe_inputs(paths)
    raw: Optional[list] = [] if copy_all else None
    pending: dict[str, tuple[list[int], list[bytes], list[Connection]]] = {
        topic: ([], [], []) for topic in by_topic
    }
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
                yield Chunk(
                    _decode_pending(reader, by_topic, pending, where, covariance),
                    raw,
                    count,
                    _per_topic(pending, raw),
                )
                pending = {topic: ([], [], []) for topic in by_topic}
                raw = [] if copy_all else None
                count = 0
    except BagError:
        raise
    except (
        Exception
    ) as exc:  # a truncated or corrupt storage file fails in the middle of the stream
        raise BagError(
            where, f'corrupt or truncated bag ({str(exc).strip() or type(exc).__name__})'
        ) from None
    if count:
        yield Chunk(
            _decode_pending(reader, by_topic, pending, where, covariance),
            raw,
            count,
            _per_topic(pending, raw),
        )


def _per_topic(pending: dict, raw: Optional[list]) -> dict[str, int]:
    """Messages read per topic in a chunk: every topic when copying, else the converted ones."""
    if raw is not None:
        return dict(Counter(connection.topic for connection, _time, _data in raw))
    return {topic: len(bucket[0]) for topic, bucket in pending.items() if bucket[0]}


def unread_topics(
    reader: AnyReader, paths: Sequence[Path], read: Mapping[str, int], topics: Iterable[str]
) -> list[Skipped]:
    """
    Find topics of which fewer messages came than the bag counts (a metadata.yaml that lies).

    rosbags yields no message of a topic whose type, serialization format or
    QoS in a bag folder's metadata.yaml differ from its storage file's; such
    a topic would silently be missing.
    """
    advice = (
        ": the bag folder's metadata.yaml does not describe the topic as its storage file does "
        '(type, format or QoS); give the storage file (.db3, .mcap) itself to read what it holds'
        if any(path.is_dir() for path in paths)
        else ''
    )
    expected: dict[str, int] = {}
    types: dict[str, str] = {}
    for connection in reader.connections:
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


def _decode_pending(
    reader: AnyReader,
    by_topic: dict[str, TopicSource],
    pending: dict,
    where: str,
    covariance: bool,
) -> list[Rows]:
    rows: list[Rows] = []
    for topic, (timestamps, datas, connections) in pending.items():
        if not datas:
            continue
        source = by_topic[topic]
        receive = np.array(timestamps, dtype=np.int64)
        want_covariance = covariance and source.covariance is not None
        try:
            if source.fast:
                decoded = batch.decode(datas, source.type_name, source.path_text, want_covariance)
            else:
                msgs = [
                    reader.deserialize(data, connection.msgtype)
                    for data, connection in zip(datas, connections)
                ]
                decoded = decode_messages(msgs, source, want_covariance)
        except (CdrError, AnyReaderError, AttributeError, TypeError, ValueError) as exc:
            raise BagError(where, f'topic {topic!r}: corrupt message ({exc})') from None
        rows.extend(split_series(source, receive, decoded))
    return rows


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
