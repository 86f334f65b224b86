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
Which topics of a bag are converted, and where each keeps its rotation.

A topic is converted through a field path to a geometry_msgs/Quaternion (or a
Vector3 with --vector-input): given with ``--field TOPIC:PATH``, or found by
introspecting the type's definition (the bag's own definitions, registered by
AnyReader), by the message layer's rule (messages/vocabulary.py:
rotation_source).  Asked-for topics that cannot be converted are a BagError;
in the default selection they are left out, each with its reason.  Pairs of
(type, path) that messages/batch.py knows, in a bag whose definition is
Jazzy's, are marked to be decoded from the bytes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

from .inputs import describe_inputs, Recording, topic_types
from .. import messages
from ..files.errors import BagError, Named, ParameterError
from ..messages import batch
from ..messages.fieldpaths import (
    FieldPath,
    FieldPathError,
    format_field_path,
    has_every,
    parse_field_path,
    QUATERNION_TYPE,
    typestore_field_lister,
)
from ..messages.vocabulary import (
    FIELD_SEPARATOR,
    NoQuaternionField,
    rotation_source,
    RotationSource,
    SeveralQuaternionFields,
    split_topic_path,
    VECTOR,
)

__all__ = [
    'NO_DEFINITION',
    'NO_ORIENTATION',
    'SEVERAL_ORIENTATIONS',
    'VECTOR_ONLY',
    'MissingDefinition',
    'Selection',
    'Skipped',
    'TopicSource',
    'parse_fields',
    'select_topics',
]

# Why a topic of the bag is not converted (Skipped.reason), as the summary says it.
NO_DEFINITION = 'no message definition (neither in the bag nor in ROS 2 Jazzy)'
NO_ORIENTATION = 'no orientation'
CDR = 'cdr'  # the serialization format that messages/batch.py reads
VECTOR_ONLY = 'a vector: convert it with --vector-input rotation_vector|euler'
SEVERAL_ORIENTATIONS = 'several orientations: choose one with --field'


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


def _lister(reader: Recording) -> Callable[[str], list[tuple[str, str, bool]]]:
    """Return the typestore's field lister; a missing definition raises MissingDefinition."""
    inner = typestore_field_lister(reader.typestore)

    def list_fields(type_name: str) -> list[tuple[str, str, bool]]:
        try:
            return inner(type_name)
        except KeyError:
            raise MissingDefinition(type_name) from None

    return list_fields


def _fast_decodable(reader: Recording, topic: str, type_name: str, path: str) -> bool:
    """
    Whether messages/batch.py reads (type, path) of a topic from the bytes.

    It does when it has a decoder for the pair, every connection of the topic
    is serialized as CDR, and the bag's definition of the type is Jazzy's
    (same hash as batch.FAST_TYPE_HASHES).
    """
    if not reader.is2 or not batch.has_fast_decoder(type_name, path):
        return False
    if any(
        c.ext.serialization_format != CDR for c in reader.connections if c.topic == topic
    ):
        return False
    try:
        return reader.typestore.hash_rihs01(type_name) == batch.FAST_TYPE_HASHES[type_name]
    except Exception:  # a definition rosbags cannot hash: let rosbags deserialize it
        return False


def _source(reader: Recording, topic: str, rotation: RotationSource) -> TopicSource:
    return TopicSource(
        topic,
        rotation.type_name,
        rotation.kind,
        rotation.path,
        _fast_decodable(reader, topic, rotation.type_name, rotation.path_text),
        rotation.covariance,
    )


def select_topics(
    reader: Recording,
    paths: Sequence[Path],
    topics: Optional[Sequence[str]],
    vector_input: Optional[str],
    fields: Optional[Mapping[str, FieldPath]] = None,
    allow_none: bool = False,
) -> Selection:
    """
    Select the topics to convert: those asked for (--topics, --field), else the default selection.

    The default selection is every topic whose type has exactly one orientation.

    Asked-for topics that do not exist, carry no orientation, carry several
    (without --field) or cannot be deserialized (Recording.unreadable: a
    service event, a definition that does not parse) are a BagError; in the
    default selection, the others are left out and listed in ``skipped`` with
    the reason (several orientations also with a note naming the paths).  No
    topic to convert is a BagError unless ``allow_none`` (the output bag is
    then a copy).
    """
    types = topic_types(reader)
    where = describe_inputs(paths)
    fields = dict(fields or {})
    candidates = _candidates(types, where, topics, fields)
    lister = _lister(reader)
    selection = Selection([], [], [])
    for topic in candidates:
        asked = bool(topics) or topic in fields
        unreadable = reader.unreadable.get(topic)
        if unreadable is not None:
            if asked:
                raise BagError(
                    where, f'topic {topic!r} ({types[topic]}) is not read: {unreadable}'
                )
            selection.skipped.append(Skipped(topic, types[topic], unreadable))
            continue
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
