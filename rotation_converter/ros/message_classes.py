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
Generated ROS message classes by type name, and their fields for the field-path search.

The node's side of messages/fieldpaths.py's field lister: it imports the
message packages (geometry_msgs.msg, ...) on demand.
"""

from __future__ import annotations

from importlib import import_module
import re
from typing import Any

from ..messages.layouts import canonical_type_name

__all__ = ['message_class', 'rclpy_field_lister']

_ARRAY_SUFFIX = re.compile(r'^(?:sequence<(?P<seq>[^,>]+)(?:,\s*\d+)?>|(?P<arr>[^\[]+)\[\d*\])$')


def rclpy_field_lister(type_name: str) -> list[tuple[str, str, bool]]:
    """List the message-typed fields of a generated message class (what the node sees), by type."""
    cls = message_class(type_name)
    fields = []
    for field_name, field_type in cls.get_fields_and_field_types().items():
        match = _ARRAY_SUFFIX.match(field_type)
        inner = (match.group('seq') or match.group('arr')) if match else field_type
        if '/' in inner:
            fields.append((field_name, inner, match is not None))
    return fields


def message_class(type_name: str) -> Any:
    """Return the generated class of 'pkg/msg/Name' (or 'pkg/Name'); ImportError if absent."""
    package, _, name = canonical_type_name(type_name).split('/')
    try:
        return getattr(import_module(f'{package}.msg'), name)
    except AttributeError:
        raise ImportError(f'{package}.msg has no message {name}') from None
