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
Where an input's rotation is and which QoS reaches its publishers, in the node's words.

Pure decisions over the graph and the vocabulary, for inputs.py: whether
``inputs`` entries fit this node (names resolved in its namespace, field
paths checked against types the graph knows), where a type keeps its
rotation (vocabulary.rotation_source, with errors that say how to choose in
``inputs``), and the subscription QoS (qos.py's rule for ``qos: auto``).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

from . import qos
from .message_classes import message_class, rclpy_field_lister
from .. import messages
from ..messages.fieldpaths import check_quaternion_path, FIELD_SEPARATOR, FieldPath, FieldPathError
from ..messages.vocabulary import (
    NoQuaternionField,
    rotation_source,
    RotationSource,
    SeveralQuaternionFields,
)

__all__ = ['check_entries', 'input_policies', 'rotation_source_for']


def check_entries(node: Any, entries: Sequence[Any]) -> Optional[str]:
    """
    Say why parsed ``inputs`` entries are refused on this node, or return None.

    A topic name must be valid and given once (after resolution); a field
    path is checked against the topic's type when the graph knows it.
    """
    seen: set[str] = set()
    types: Optional[dict[str, list[str]]] = None
    for entry in entries:
        try:
            resolved = node.resolve_topic_name(entry.topic)
        except Exception as error:  # rclpy raises several exception types for bad names
            return f'input {entry.topic!r} is not a valid topic name: {error}'
        if resolved in seen:
            return (
                f'input {entry.text!r}: topic {resolved} is given twice (one field path per topic)'
            )
        seen.add(resolved)
        if entry.path is None:
            continue
        if types is None:
            types = dict(node.get_topic_names_and_types())
        known = types.get(resolved, [])
        if len(known) == 1:
            try:
                check_quaternion_path(known[0], entry.path, rclpy_field_lister)
            except (FieldPathError, ImportError) as error:
                return f'input {entry.text!r}: {error}'
    return None


def rotation_source_for(
    topic: str, type_name: str, requested_path: Optional[FieldPath]
) -> RotationSource:
    """
    Return where the type keeps its rotation (vocabulary.rotation_source), in the node's words.

    Raises ImportError (the type's Python classes are not installed) or
    FieldPathError saying what is supported, or which paths to choose from.
    """
    try:
        message_class(type_name)
        return rotation_source(type_name, rclpy_field_lister, requested_path)
    except ImportError as error:
        raise ImportError(
            f'unsupported type {type_name}: its Python classes are not installed ({error})'
        ) from None
    except NoQuaternionField:
        raise FieldPathError(
            f'unsupported type {type_name}: it has no geometry_msgs/Quaternion field; '
            'supported are types with one (or a field path, '
            f'{topic}{FIELD_SEPARATOR}PATH in inputs), and '
            f'{", ".join(messages.SUPPORTED_TYPES)}'
        ) from None
    except SeveralQuaternionFields as error:
        raise FieldPathError(
            f'{type_name} has {len(error.paths)} geometry_msgs/Quaternion fields; choose one '
            f'in inputs as {topic}{FIELD_SEPARATOR}PATH, PATH one of: {", ".join(error.paths)}'
        ) from None


def input_policies(
    choice: str,
    type_name: str,
    publishers: Sequence[Any],
    current: Optional[qos.QosPolicies],
) -> Optional[qos.QosPolicies]:
    """
    Return the QoS policies for an input now (``choice``: the qos parameter).

    With ``auto``: those matching the topic's ``publishers`` (rclpy
    TopicEndpointInfo) of the type; while there are none, ``current`` (keep
    the subscription; None: none yet).
    """
    if choice != qos.QOS_AUTO:
        return qos.policies_for(choice)
    profiles = [
        info.qos_profile
        for info in publishers
        if messages.canonical_type_name(info.topic_type) == type_name
    ]
    if not profiles:
        return current
    return qos.matching_policies(profiles)
