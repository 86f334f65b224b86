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
The words the node, the bag tool and the command line share, each defined once.

Representation names, the kinds of output topics, what a Vector3 input may
hold, ``TOPIC:PATH`` entries, the rule for where a message type keeps its
rotation (and the covariance that goes with it), and the rule for
``degrees``.  Nothing here imports rclpy or rosbags.

The degrees rule: ``degrees`` covers every angle, in and out: Euler angles,
the axis-angle angle and the rotation vector (whose length is an angle).
Quaternions and matrices hold no angles.  It is the same on the node's topics,
in its Convert service, in the bag tool and on the command line; without it
every angle is in radians (docs/conventions.md, "Units").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from . import layouts
from .fieldpaths import (
    check_quaternion_path,
    FIELD_SEPARATOR,
    FieldLister,
    FieldPath,
    FieldPathError,
    find_quaternion_paths,
    format_field_path,
    parse_field_path,
    QUATERNION_TYPE,
)
from ..core import REPRESENTATIONS

__all__ = [
    'ANGLE_REPRESENTATIONS',
    'AXIS_ANGLE_STAMPED_TYPE',
    'EULER_WITH_COVARIANCE_STAMPED_TYPE',
    'FIELD_SEPARATOR',
    'OUTPUT_KINDS',
    'QUATERNION',
    'QUATERNION_STAMPED_TYPE',
    'REPRESENTATIONS',
    'VECTOR',
    'VECTOR3_STAMPED_TYPE',
    'VECTOR_INPUTS',
    'NoQuaternionField',
    'OutputKind',
    'RotationSource',
    'SeveralQuaternionFields',
    'angle_unit',
    'covariance_layout',
    'parse_topic_path',
    'rotation_source',
    'split_topic_path',
]

# What a geometry_msgs/Vector3 input holds (the node's vector_input, the bag's --vector-input).
VECTOR_INPUTS: tuple[str, ...] = ('rotation_vector', 'euler')
# The representations with angles among their numbers: ``degrees`` applies to exactly these.
ANGLE_REPRESENTATIONS: tuple[str, ...] = ('euler', 'axis_angle', 'rotation_vector')
# What a source's rotation is: a geometry_msgs/Quaternion, or a Vector3 read per VECTOR_INPUTS.
QUATERNION = 'quaternion'
VECTOR = 'vector'

VECTOR3_STAMPED_TYPE = 'geometry_msgs/msg/Vector3Stamped'
QUATERNION_STAMPED_TYPE = 'geometry_msgs/msg/QuaternionStamped'
AXIS_ANGLE_STAMPED_TYPE = 'rotation_converter_interfaces/msg/AxisAngleStamped'
EULER_WITH_COVARIANCE_STAMPED_TYPE = 'rotation_converter_interfaces/msg/EulerWithCovarianceStamped'


def angle_unit(degrees: bool, spelled_out: bool = False) -> str:
    """
    Return the unit of every angle under the degrees rule: 'deg' or 'rad'.

    ``spelled_out``: 'degrees' or 'radians' (summaries and file metadata).
    """
    if spelled_out:
        return 'degrees' if degrees else 'radians'
    return 'deg' if degrees else 'rad'


@dataclass(frozen=True)
class OutputKind:
    """
    One kind of output topic, ``<input>/<name>`` of message type ``type_name``.

    ``needs_interfaces``: the type is one of rotation_converter_interfaces;
    ``needs_covariance``: only inputs with a rotational covariance have it.
    """

    name: str
    type_name: str
    needs_interfaces: bool = False
    needs_covariance: bool = False
    description: str = ''


# The output topics a converted input gets (the node's ``outputs``; the bag tool writes
# euler, axis_angle and euler_covariance with the same names and types).
OUTPUT_KINDS: dict[str, OutputKind] = {
    kind.name: kind
    for kind in (
        OutputKind(
            'euler',
            VECTOR3_STAMPED_TYPE,
            description='x, y, z = first, second, third angle of the Euler axes',
        ),
        OutputKind(
            'axis_angle',
            AXIS_ANGLE_STAMPED_TYPE,
            needs_interfaces=True,
            description='unit axis and angle in [0, pi] rad or [0, 180] deg',
        ),
        OutputKind('rotation_vector', VECTOR3_STAMPED_TYPE, description='axis * angle'),
        OutputKind(
            'quaternion',
            QUATERNION_STAMPED_TYPE,
            description='canonical (w >= 0) unit quaternion',
        ),
        OutputKind(
            'euler_covariance',
            EULER_WITH_COVARIANCE_STAMPED_TYPE,
            needs_interfaces=True,
            needs_covariance=True,
            description="Euler angles and their 3x3 covariance in the angles' units squared",
        ),
    )
}


def split_topic_path(text: str, require_path: bool = False) -> tuple[str, Optional[str]]:
    """
    Split 'topic' or 'topic:field.path' into (topic, path text or None).

    Raises FieldPathError naming the text when a side is empty, or when
    ``require_path`` and there is no path.
    """
    topic, separator, path = text.partition(FIELD_SEPARATOR)
    if separator and topic and path.strip():
        return topic, path
    if not separator and text and not require_path:
        return text, None
    # The bag tool's --field requires a path (TOPIC:PATH); the node's inputs take either.
    expected = (
        f'TOPIC{FIELD_SEPARATOR}PATH'
        if require_path
        else f'TOPIC or TOPIC{FIELD_SEPARATOR}FIELD.PATH'
    )
    raise FieldPathError(f'{text!r} is not {expected} (e.g. /robot_state:base.orientation)')


def parse_topic_path(text: str, require_path: bool = False) -> tuple[str, Optional[FieldPath]]:
    """Split and parse 'topic' or 'topic:field.path' into (topic, parsed path or None)."""
    topic, path = split_topic_path(text, require_path)
    return topic, None if path is None else parse_field_path(path)


class NoQuaternionField(FieldPathError):
    """A type with no geometry_msgs/Quaternion field (and no field path to one)."""

    def __init__(self, type_name: str) -> None:
        super().__init__(f'{type_name} has no {QUATERNION_TYPE} field')
        self.type_name = type_name


class SeveralQuaternionFields(FieldPathError):
    """A type with several geometry_msgs/Quaternion fields: a field path must choose one."""

    def __init__(self, type_name: str, paths: list[str]) -> None:
        super().__init__(
            f'{type_name} has {len(paths)} {QUATERNION_TYPE} fields: {", ".join(paths)}'
        )
        self.type_name = type_name
        self.paths = paths


@dataclass(frozen=True)
class RotationSource:
    """
    Where a message type keeps the rotation to convert.

    ``kind``: QUATERNION or VECTOR; ``path``: the field path to it ('' is the
    message itself); ``layout``: the standard layout when the path is the
    type's standard place (its header, child frame and covariance are known,
    and its bytes can be read directly), else None; ``covariance``: the
    layout whose rotational covariance goes with this rotation, else None.
    """

    type_name: str
    kind: str
    path: FieldPath
    layout: Optional[layouts.Layout] = None
    covariance: Optional[layouts.Layout] = None

    @property
    def path_text(self) -> str:
        """Return the field path as text ('' for the message itself)."""
        return format_field_path(self.path)


def covariance_layout(type_name: str, path: FieldPath) -> Optional[layouts.Layout]:
    """
    Return the layout whose covariance belongs to the rotation at ``path``, or None.

    Only a standard type at its standard path has one (Imu, Odometry,
    PoseWithCovariance[Stamped]): elsewhere nothing says which covariance
    goes with which rotation.
    """
    layout = layouts.ORIENTATION_LAYOUTS.get(layouts.canonical_type_name(type_name))
    if layout is None or layout.covariance is None or format_field_path(path) != layout.value:
        return None
    return layout


def _parsed(text: str) -> FieldPath:
    return parse_field_path(text) if text else ()


def rotation_source(
    type_name: str, list_fields: FieldLister, requested: Optional[FieldPath] = None
) -> RotationSource:
    """
    Apply the rule for where a type's rotation is.

    The requested field path when there is one (it must lead to a
    geometry_msgs/Quaternion); else the standard place of a standard type
    (layouts.ORIENTATION_LAYOUTS; a Vector3 type's vector is a VECTOR
    source); else the type's only geometry_msgs/Quaternion field, found in its
    definition through ``list_fields`` (nested and in arrays, fieldpaths).
    Raises NoQuaternionField, SeveralQuaternionFields (with the paths to
    choose from) or FieldPathError (a requested path that does not fit, a
    definition the lister does not have).
    """
    name = layouts.canonical_type_name(type_name)
    standard = layouts.ORIENTATION_LAYOUTS.get(name)
    if requested is not None:
        check_quaternion_path(name, requested, list_fields)
        at_standard = standard is not None and format_field_path(requested) == standard.value
        return RotationSource(
            name,
            QUATERNION,
            requested,
            standard if at_standard else None,
            covariance_layout(name, requested),
        )
    if standard is not None:
        path = _parsed(standard.value)
        return RotationSource(name, QUATERNION, path, standard, covariance_layout(name, path))
    vector = layouts.VECTOR_LAYOUTS.get(name)
    if vector is not None:
        return RotationSource(name, VECTOR, _parsed(vector.value), vector)
    paths = find_quaternion_paths(name, list_fields)
    if not paths:
        raise NoQuaternionField(name)
    if len(paths) > 1:
        raise SeveralQuaternionFields(name, paths)
    return RotationSource(name, QUATERNION, _parsed(paths[0]))
