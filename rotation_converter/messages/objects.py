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
Standard messages as objects to and from plain numbers: read one message, build the outputs.

Works on rclpy message objects and on rosbags' deserialized messages alike,
because both expose the same field names as attributes.  Nothing here imports
rclpy or rosbags: output classes are passed in (a mapping from type name, such
as 'geometry_msgs/msg/Vector3', to the class), so the node and the bag tool
share them.  No math here: values go to and come from the core.
"""

from __future__ import annotations

from operator import attrgetter
from typing import Any, Mapping, Optional, Sequence

from .layouts import Layout, rotation_block_indices
from .vocabulary import AXIS_ANGLE_STAMPED_TYPE, EULER_WITH_COVARIANCE_STAMPED_TYPE
from .vocabulary import VECTOR3_STAMPED_TYPE
from ..core import Representations

__all__ = [
    'MessageClasses',
    'axis_angle_stamped',
    'convert_request_values',
    'euler_with_covariance_stamped',
    'fill_convert_response',
    'header_of',
    'rotation_covariance_of',
    'vector3',
    'vector3_stamped',
]

MessageClasses = Mapping[str, Any]
VECTOR3_TYPE = 'geometry_msgs/msg/Vector3'


def header_of(msg: Any, layout: Layout) -> Optional[Any]:
    """Return the message's std_msgs/Header, or None for an unstamped type."""
    return layout.get_header(msg) if layout.get_header is not None else None


def rotation_covariance_of(msg: Any, layout: Layout) -> Optional[list[float]]:
    """
    Return the 3x3 rotation covariance, row-major (9 floats), as the message stores it.

    None if the type has none.
    """
    if layout.covariance is None:
        return None
    values = list(attrgetter(layout.covariance)(msg))
    return [values[index] for index in rotation_block_indices(layout.covariance_size)]


def vector3(classes: MessageClasses, values: Sequence[float]) -> Any:
    """Build a geometry_msgs/Vector3 of three numbers."""
    x, y, z = values
    return classes[VECTOR3_TYPE](x=float(x), y=float(y), z=float(z))


def vector3_stamped(classes: MessageClasses, header: Any, values: Sequence[float]) -> Any:
    """Build a geometry_msgs/Vector3Stamped with the given header (kept, not copied)."""
    return classes[VECTOR3_STAMPED_TYPE](header=header, vector=vector3(classes, values))


def axis_angle_stamped(
    classes: MessageClasses, header: Any, axis: Sequence[float], angle: float
) -> Any:
    """Build a rotation_converter_interfaces/AxisAngleStamped (unit axis, angle)."""
    return classes[AXIS_ANGLE_STAMPED_TYPE](
        header=header, axis=vector3(classes, axis), angle=float(angle)
    )


def euler_with_covariance_stamped(
    classes: MessageClasses,
    header: Any,
    angles: Sequence[float],
    axes: str,
    degrees: bool,
    covariance: Any,
) -> Any:
    """
    Build a rotation_converter_interfaces/EulerWithCovarianceStamped.

    Angles in the order of axes, covariance[9] row-major.
    """
    return classes[EULER_WITH_COVARIANCE_STAMPED_TYPE](
        header=header,
        angles=vector3(classes, angles),
        axes=axes,
        degrees=bool(degrees),
        covariance=covariance,
    )


def convert_request_values(request: Any) -> tuple[str, list[float]]:
    """(representation, numbers) of a Convert.srv request, in the order the core expects."""
    representation = request.representation.strip().lower()
    if representation == 'quaternion':
        q = request.quaternion
        return representation, [q.x, q.y, q.z, q.w]
    if representation == 'euler':
        e = request.euler
        return representation, [e.x, e.y, e.z]
    if representation == 'axis_angle':
        a = request.axis
        return representation, [a.x, a.y, a.z, request.angle]
    if representation == 'rotation_vector':
        r = request.rotation_vector
        return representation, [r.x, r.y, r.z]
    return representation, list(request.matrix)


def fill_convert_response(response: Any, result: Representations) -> Any:
    """Write every representation into a Convert.srv response (success=True) and return it."""
    q = response.quaternion
    q.x, q.y, q.z, q.w = result.quaternion
    for name, values in (
        ('euler', result.euler),
        ('axis', result.axis),
        ('rotation_vector', result.rotation_vector),
    ):
        target = getattr(response, name)
        target.x, target.y, target.z = values
    response.angle = result.angle
    response.matrix = [value for row in result.matrix for value in row]
    response.gimbal_lock = result.gimbal_lock
    response.success = True
    response.message = ''
    return response
