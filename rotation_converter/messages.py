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
ROS messages to and from plain numbers: the one place that knows message layouts.

Works on rclpy message objects and on rosbags' deserialized messages alike,
because both expose the same field names as attributes.  Nothing here imports
rclpy or rosbags: output classes are passed in (a mapping from type name, such
as 'geometry_msgs/msg/Vector3', to the class), so the node and the bag tool
share the layouts.  No math here: values go to and come from the core.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from operator import attrgetter
from typing import Any, Callable, Mapping, Optional, Sequence

from .core import Representations

Quat = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]
MessageClasses = Mapping[str, Any]
# Covariance sizes: a 6x6 pose covariance (x, y, z, then rotation about X, Y, Z) and Imu's 3x3
# orientation covariance.
POSE_COVARIANCE_SIZE = 36
ORIENTATION_COVARIANCE_SIZE = 9
_POSE_COVARIANCE_SIDE = 6
_ROTATION_ROWS = range(3, 6)
# Row-major indices of the rotational 3x3 block (rows/columns 3..5) in a 6x6 pose covariance.
POSE_ROTATION_BLOCK: tuple[int, ...] = tuple(
    _POSE_COVARIANCE_SIDE * row + col for row in _ROTATION_ROWS for col in _ROTATION_ROWS
)


def _getter(path: str) -> Callable[[Any], Any]:
    return attrgetter(path) if path else (lambda msg: msg)


@dataclass(frozen=True)
class Layout:
    """
    Where a message type keeps its rotation, header, child frame and covariance.

    Paths are dotted attribute paths ('' is the message itself).  ``covariance``
    names a 6x6 pose covariance (rows/columns 3..5 are the rotation) when
    ``covariance_size`` is 36, or Imu's 3x3 orientation covariance when 9.
    """

    type_name: str
    value: str
    header: Optional[str] = None
    child_frame: Optional[str] = None
    covariance: Optional[str] = None
    covariance_size: int = 0
    get_value: Callable[[Any], Any] = field(init=False, repr=False, compare=False)
    get_header: Optional[Callable[[Any], Any]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'get_value', _getter(self.value))
        object.__setattr__(
            self, 'get_header', _getter(self.header) if self.header is not None else None
        )


# Types whose value is a geometry_msgs/Quaternion.
ORIENTATION_LAYOUTS: dict[str, Layout] = {
    layout.type_name: layout
    for layout in (
        Layout('geometry_msgs/msg/Pose', 'orientation'),
        Layout('geometry_msgs/msg/PoseStamped', 'pose.orientation', 'header'),
        Layout(
            'geometry_msgs/msg/PoseWithCovariance',
            'pose.orientation',
            covariance='covariance',
            covariance_size=POSE_COVARIANCE_SIZE,
        ),
        Layout(
            'geometry_msgs/msg/PoseWithCovarianceStamped',
            'pose.pose.orientation',
            'header',
            covariance='pose.covariance',
            covariance_size=POSE_COVARIANCE_SIZE,
        ),
        Layout('geometry_msgs/msg/Quaternion', ''),
        Layout('geometry_msgs/msg/QuaternionStamped', 'quaternion', 'header'),
        Layout('geometry_msgs/msg/Transform', 'rotation'),
        Layout(
            'geometry_msgs/msg/TransformStamped',
            'transform.rotation',
            'header',
            child_frame='child_frame_id',
        ),
        Layout(
            'sensor_msgs/msg/Imu',
            'orientation',
            'header',
            covariance='orientation_covariance',
            covariance_size=ORIENTATION_COVARIANCE_SIZE,
        ),
        Layout(
            'nav_msgs/msg/Odometry',
            'pose.pose.orientation',
            'header',
            child_frame='child_frame_id',
            covariance='pose.covariance',
            covariance_size=POSE_COVARIANCE_SIZE,
        ),
    )
}
# Types whose value is a geometry_msgs/Vector3 (a rotation vector or Euler angles, by
# configuration).
VECTOR_LAYOUTS: dict[str, Layout] = {
    layout.type_name: layout
    for layout in (
        Layout('geometry_msgs/msg/Vector3', ''),
        Layout('geometry_msgs/msg/Vector3Stamped', 'vector', 'header'),
    )
}
SUPPORTED_TYPES: tuple[str, ...] = tuple(sorted(ORIENTATION_LAYOUTS)) + tuple(
    sorted(VECTOR_LAYOUTS)
)


def canonical_type_name(name: str) -> str:
    """
    Return the full type name: 'geometry_msgs/PoseStamped' -> 'geometry_msgs/msg/PoseStamped'.

    A full name ('geometry_msgs/msg/PoseStamped') is returned as it is.
    """
    parts = name.split('/')
    if len(parts) == 2:
        return f'{parts[0]}/msg/{parts[1]}'
    return name


def layout_for(type_name: str) -> Optional[Layout]:
    """Return the layout of a supported type (orientation or vector), or None."""
    name = canonical_type_name(type_name)
    return ORIENTATION_LAYOUTS.get(name) or VECTOR_LAYOUTS.get(name)


def quat_of(msg: Any, layout: Layout) -> Quat:
    """(x, y, z, w) of the message's quaternion, as plain floats."""
    q = layout.get_value(msg)
    return (q.x, q.y, q.z, q.w)


def vector_of(msg: Any, layout: Layout) -> Vec3:
    """(x, y, z) of the message's Vector3."""
    v = layout.get_value(msg)
    return (v.x, v.y, v.z)


def header_of(msg: Any, layout: Layout) -> Optional[Any]:
    """Return the message's std_msgs/Header, or None for an unstamped type."""
    return layout.get_header(msg) if layout.get_header is not None else None


def child_frame_of(msg: Any, layout: Layout) -> Optional[str]:
    """Return the child frame id (TransformStamped, Odometry), or None."""
    return attrgetter(layout.child_frame)(msg) if layout.child_frame else None


def rotation_covariance_of(msg: Any, layout: Layout) -> Optional[list[float]]:
    """
    Return the 3x3 rotation covariance, row-major (9 floats), as the message stores it.

    None if the type has none.
    """
    if layout.covariance is None:
        return None
    values = list(attrgetter(layout.covariance)(msg))
    return [values[index] for index in rotation_block_indices(layout.covariance_size)]


def rotation_block_indices(covariance_size: int) -> tuple[int, ...]:
    """
    Row-major indices of the 3x3 rotational block in a stored covariance of that size.

    Sizes: 36 (pose) or 9 (Imu).
    """
    if covariance_size == POSE_COVARIANCE_SIZE:
        return POSE_ROTATION_BLOCK
    if covariance_size == ORIENTATION_COVARIANCE_SIZE:
        return tuple(range(ORIENTATION_COVARIANCE_SIZE))
    raise ValueError(f'no rotational block in a covariance of {covariance_size} entries')


def vector3(classes: MessageClasses, values: Sequence[float]) -> Any:
    """Build a geometry_msgs/Vector3 of three numbers."""
    x, y, z = values
    return classes['geometry_msgs/msg/Vector3'](x=float(x), y=float(y), z=float(z))


def vector3_stamped(classes: MessageClasses, header: Any, values: Sequence[float]) -> Any:
    """Build a geometry_msgs/Vector3Stamped with the given header (kept, not copied)."""
    return classes['geometry_msgs/msg/Vector3Stamped'](
        header=header, vector=vector3(classes, values)
    )


def axis_angle_stamped(
    classes: MessageClasses, header: Any, axis: Sequence[float], angle: float
) -> Any:
    """Build a rotation_converter_interfaces/AxisAngleStamped (unit axis, angle)."""
    return classes['rotation_converter_interfaces/msg/AxisAngleStamped'](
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
    return classes['rotation_converter_interfaces/msg/EulerWithCovarianceStamped'](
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
