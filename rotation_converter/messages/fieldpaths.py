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
Orientation fields anywhere in a message: field paths and type introspection.

A field path names a field inside a message: ``base.orientation``,
``poses[2].orientation``, ``pose[*].orientation`` (``[*]``: every element).
``find_quaternion_paths`` walks a message type's definition and returns the
path of every geometry_msgs/Quaternion in it, nested and in arrays; it reads
definitions through a *field lister*, so the same search serves rclpy classes
(the node) and a rosbags typestore (the bag tool).  Nothing here imports
rclpy or rosbags at import time.
"""

from __future__ import annotations

from dataclasses import dataclass
import re
from typing import Any, Callable, Iterator, Optional, Sequence, Union

from .layouts import canonical_type_name

QUATERNION_TYPE = 'geometry_msgs/msg/Quaternion'
HEADER_FIELD = 'header'
CHILD_FRAME_FIELD = 'child_frame_id'
EVERY = '*'
# Separates topic and field path where both are given in one string:
# '/robot_state:base.orientation'.
FIELD_SEPARATOR = ':'
# An element's topic without a child frame: '<topic>/element_<i>' ('<i>_<j>' for two [*] steps).
ELEMENT_PREFIX = 'element_'
_NOT_IN_NAME = re.compile(r'[^A-Za-z0-9_/]')
# Deeper than this, a definition is taken to be recursive (ROS messages are not) and the search
# stops.
MAX_FIELD_DEPTH = 16

_STEP = re.compile(r'([A-Za-z][A-Za-z0-9_]*)(?:\[(\*|\d+)\])?$')


class FieldPathError(ValueError):
    """A field path that does not parse, or does not lead to a value in a message."""


@dataclass(frozen=True)
class FieldStep:
    """One step of a field path: a field name, then optionally an element index or EVERY."""

    name: str
    index: Union[None, int, str] = None

    def __str__(self) -> str:
        return self.name if self.index is None else f'{self.name}[{self.index}]'


FieldPath = tuple[FieldStep, ...]
# type name -> [(field name, field type name, is array or sequence)] for its message-typed fields.
FieldLister = Callable[[str], Sequence[tuple[str, str, bool]]]


def parse_field_path(text: str) -> FieldPath:
    """'poses[2].orientation' -> (FieldStep('poses', 2), FieldStep('orientation'))."""
    steps = []
    for part in text.strip().split('.'):
        match = _STEP.match(part)
        if not match:
            raise FieldPathError(
                f'field path {text!r}: {part!r} is not a field name with an optional [index] '
                'or [*]'
            )
        name, index = match.groups()
        steps.append(
            FieldStep(name, None if index is None else (EVERY if index == EVERY else int(index)))
        )
    return tuple(steps)


def format_field_path(path: FieldPath) -> str:
    """Return the text form of a parsed field path."""
    return '.'.join(map(str, path))


def has_every(path: FieldPath) -> bool:
    """Whether the path has a [*] step (one value per element)."""
    return any(step.index == EVERY for step in path)


def resolve_field_path(msg: Any, path: FieldPath) -> Iterator[tuple[tuple[int, ...], Any, Any]]:
    """
    Yield (indices of the [*] steps, value, innermost element) for every value the path names.

    The innermost element is the array element the value sits in (the message
    itself when the path has no index), so a caller can take its header or
    child_frame_id.
    """

    def walk(node: Any, steps: FieldPath, indices: tuple[int, ...], owner: Any):
        if not steps:
            yield indices, node, owner
            return
        step, rest = steps[0], steps[1:]
        try:
            value = getattr(node, step.name)
        except AttributeError:
            raise FieldPathError(
                f'field path {format_field_path(path)!r}: no field {step.name!r} here'
            ) from None
        if step.index is None:
            yield from walk(value, rest, indices, owner)
        elif step.index == EVERY:
            for index, element in enumerate(value):
                yield from walk(element, rest, indices + (index,), element)
        else:
            try:
                element = value[step.index]
            except (IndexError, TypeError):
                raise FieldPathError(
                    f'field path {format_field_path(path)!r}: '
                    f'{step.name} has no element {step.index}'
                ) from None
            yield from walk(element, rest, indices, element)

    yield from walk(msg, path, (), msg)


def find_quaternion_paths(type_name: str, list_fields: FieldLister) -> list[str]:
    """Find every geometry_msgs/Quaternion field of a message type, nested and in arrays ([*])."""
    found: list[str] = []

    def search(name: str, prefix: str, depth: int) -> None:
        if depth > MAX_FIELD_DEPTH:
            return
        for field_name, field_type, is_array in list_fields(name):
            step = f'{prefix}{field_name}{"[*]" if is_array else ""}'
            if canonical_type_name(field_type) == QUATERNION_TYPE:
                found.append(step)
            else:
                search(canonical_type_name(field_type), step + '.', depth + 1)

    if canonical_type_name(type_name) == QUATERNION_TYPE:
        return ['']
    search(canonical_type_name(type_name), '', 0)
    return found


def check_quaternion_path(type_name: str, path: FieldPath, list_fields: FieldLister) -> None:
    """
    Raise FieldPathError unless ``path`` leads to a geometry_msgs/Quaternion.

    The type's definition decides: every step must be a message-typed field;
    arrays and sequences need an [index] or [*], other fields must not have
    one.
    """
    current = canonical_type_name(type_name)
    where = format_field_path(path) or '(the message itself)'
    for step in path:
        fields = {
            name: (field_type, is_array) for name, field_type, is_array in list_fields(current)
        }
        if step.name not in fields:
            known = ', '.join(sorted(fields)) or 'none'
            raise FieldPathError(
                f'field path {where!r}: {current} has no message field {step.name!r} '
                f'(its message fields: {known})'
            )
        field_type, is_array = fields[step.name]
        if is_array and step.index is None:
            raise FieldPathError(
                f'field path {where!r}: {step.name} is an array: '
                f'say {step.name}[N] or {step.name}[*]'
            )
        if not is_array and step.index is not None:
            raise FieldPathError(
                f'field path {where!r}: {step.name} is not an array: no [{step.index}]'
            )
        current = canonical_type_name(field_type)
    if current != QUATERNION_TYPE:
        raise FieldPathError(f'field path {where!r} leads to a {current}, not a {QUATERNION_TYPE}')


def element_header(msg: Any, owner: Any) -> Optional[Any]:
    """
    Return the header of a value (None: unstamped).

    Its array element's own header when it has one, else the message's.
    """
    if owner is not msg:
        header = getattr(owner, HEADER_FIELD, None)
        if header is not None:
            return header
    return getattr(msg, HEADER_FIELD, None)


def element_child_frame(msg: Any, owner: Any) -> Optional[str]:
    """
    Return the child_frame_id of a value's array element, or None.

    Elements that have one: TransformStamped, Odometry, ...
    """
    return None if owner is msg else getattr(owner, CHILD_FRAME_FIELD, None)


def element_series_name(topic: str, indices: Sequence[int]) -> str:
    """Name an element's series when it has no child frame: '/poses' and (2,) -> '/poses[2]'."""
    return topic + ''.join(f'[{index}]' for index in indices)


def element_topic(topic: str, indices: Sequence[int], child_frame: Optional[str] = None) -> str:
    """
    Return the topic prefix of one element's outputs.

    '<topic>/<child_frame>' (made a valid ROS name), else '<topic>/element_<i>'.
    Shared by the node and the bag tool, so an element has the same topic
    names live and in a converted bag.
    """
    base = topic.rstrip('/')
    if child_frame is None:
        return f'{base}/{ELEMENT_PREFIX}{"_".join(map(str, indices))}'
    name = _NOT_IN_NAME.sub('_', child_frame).strip('/') or '_'
    name = '/'.join(f'_{part}' if part[:1].isdigit() else part for part in name.split('/') if part)
    return f'{base}/{name}'


def typestore_field_lister(typestore: Any) -> FieldLister:
    """Return a field lister over a rosbags typestore's definitions (what the bag tool sees)."""

    def list_fields(type_name: str) -> list[tuple[str, str, bool]]:
        _constants, definition = typestore.fielddefs[type_name]
        fields = []
        for field_name, (nodetype, detail) in definition:
            kind = getattr(nodetype, 'name', str(nodetype))
            if kind == 'NAME':
                fields.append((field_name, detail, False))
            elif kind in ('ARRAY', 'SEQUENCE'):
                (sub_kind, sub_detail), _count = detail
                if getattr(sub_kind, 'name', str(sub_kind)) == 'NAME':
                    fields.append((field_name, sub_detail, True))
        return fields

    return list_fields
