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
The standard message types: ONE table of where each keeps its rotation, in objects and in bytes.

A row (``Layout``) says where a type keeps its rotation, header, child frame
and covariance as attribute paths (for rclpy messages and rosbags'
deserialized messages alike, which share the field names) and where the same
fields sit in its CDR bytes (messages/cdr.py walks them).  Adding a standard
type is one row in ``STANDARD_TYPES``.  Nothing here imports rclpy, rosbags
or numpy.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from operator import attrgetter
from typing import Any, Callable, Optional

__all__ = [
    'ORIENTATION_COVARIANCE_SIZE',
    'ORIENTATION_LAYOUTS',
    'POSE_COVARIANCE_SIZE',
    'POSE_ROTATION_BLOCK',
    'QUATERNION_WIDTH',
    'ROTATION_COVARIANCE_SIZE',
    'STANDARD_TYPES',
    'SUPPORTED_TYPES',
    'TRANSFORM_STAMPED_TYPE',
    'VECTOR_LAYOUTS',
    'VECTOR_WIDTH',
    'Layout',
    'canonical_type_name',
    'layout_for',
    'rotation_block_indices',
]

# Covariance sizes: a 6x6 pose covariance (x, y, z, then rotation about X, Y, Z) and Imu's 3x3
# orientation covariance.
POSE_COVARIANCE_SIZE = 36
ORIENTATION_COVARIANCE_SIZE = 9
# The rotational block every covariance is reduced to: 3x3, row-major.
ROTATION_COVARIANCE_SIZE = ORIENTATION_COVARIANCE_SIZE
_POSE_COVARIANCE_SIDE = 6
_ROTATION_ROWS = range(3, 6)
# Row-major indices of the rotational 3x3 block (rows/columns 3..5) in a 6x6 pose covariance.
POSE_ROTATION_BLOCK: tuple[int, ...] = tuple(
    _POSE_COVARIANCE_SIDE * row + col for row in _ROTATION_ROWS for col in _ROTATION_ROWS
)
# float64 values of a rotation: a geometry_msgs/Quaternion (x, y, z, w) or a Vector3 (x, y, z).
QUATERNION_WIDTH = 4
VECTOR_WIDTH = 3
TRANSFORM_STAMPED_TYPE = 'geometry_msgs/msg/TransformStamped'


def _getter(path: str) -> Callable[[Any], Any]:
    return attrgetter(path) if path else (lambda msg: msg)


@dataclass(frozen=True)
class Layout:
    """
    Where a standard message type keeps its rotation, header, child frame and covariance.

    As objects: ``value``, ``header``, ``child_frame`` and ``covariance`` are
    dotted attribute paths ('' is the message itself; None: the type has no
    such field).  ``covariance`` names a 6x6 pose covariance (rows/columns
    3..5 are the rotation) when ``covariance_size`` is 36, or Imu's 3x3
    orientation covariance when 9.

    As CDR bytes: a header is the message's first field and a child frame
    (a string) follows it; ``skip``: float64 values between those and the
    rotation (a position or translation); ``width``: 4 for a quaternion
    (x, y, z, w), 3 for a Vector3; the covariance (``covariance_size``
    float64 values) comes right after the rotation; ``tail``: float64 values
    after the rotation (and covariance) up to the end of the message (a
    twist, the Imu's rates).
    """

    type_name: str
    value: str
    header: Optional[str] = None
    child_frame: Optional[str] = None
    covariance: Optional[str] = None
    covariance_size: int = 0
    skip: int = 0
    width: int = QUATERNION_WIDTH
    tail: int = 0
    get_value: Callable[[Any], Any] = field(init=False, repr=False, compare=False)
    get_header: Optional[Callable[[Any], Any]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'get_value', _getter(self.value))
        object.__setattr__(
            self, 'get_header', _getter(self.header) if self.header is not None else None
        )

    @property
    def stamped(self) -> bool:
        """Whether the type starts with a std_msgs/Header."""
        return self.header is not None


# Every standard type, once. Quaternion types first, then the Vector3 types (width 3: a
# rotation vector or Euler angles, by configuration).
STANDARD_TYPES: dict[str, Layout] = {
    layout.type_name: layout
    for layout in (
        Layout('geometry_msgs/msg/Pose', 'orientation', skip=3),
        Layout('geometry_msgs/msg/PoseStamped', 'pose.orientation', 'header', skip=3),
        Layout(
            'geometry_msgs/msg/PoseWithCovariance',
            'pose.orientation',
            covariance='covariance',
            covariance_size=POSE_COVARIANCE_SIZE,
            skip=3,
        ),
        Layout(
            'geometry_msgs/msg/PoseWithCovarianceStamped',
            'pose.pose.orientation',
            'header',
            covariance='pose.covariance',
            covariance_size=POSE_COVARIANCE_SIZE,
            skip=3,
        ),
        Layout('geometry_msgs/msg/Quaternion', ''),
        Layout('geometry_msgs/msg/QuaternionStamped', 'quaternion', 'header'),
        Layout('geometry_msgs/msg/Transform', 'rotation', skip=3),
        Layout(
            TRANSFORM_STAMPED_TYPE,
            'transform.rotation',
            'header',
            child_frame='child_frame_id',
            skip=3,
        ),
        # Imu: angular_velocity, its covariance, linear_acceleration, its covariance follow.
        Layout(
            'sensor_msgs/msg/Imu',
            'orientation',
            'header',
            covariance='orientation_covariance',
            covariance_size=ORIENTATION_COVARIANCE_SIZE,
            tail=24,
        ),
        # Odometry: the twist (6) and its covariance (36) follow.
        Layout(
            'nav_msgs/msg/Odometry',
            'pose.pose.orientation',
            'header',
            child_frame='child_frame_id',
            covariance='pose.covariance',
            covariance_size=POSE_COVARIANCE_SIZE,
            skip=3,
            tail=42,
        ),
        Layout('geometry_msgs/msg/Vector3', '', width=VECTOR_WIDTH),
        Layout('geometry_msgs/msg/Vector3Stamped', 'vector', 'header', width=VECTOR_WIDTH),
    )
}
# Types whose value is a geometry_msgs/Quaternion.
ORIENTATION_LAYOUTS: dict[str, Layout] = {
    name: layout for name, layout in STANDARD_TYPES.items() if layout.width == QUATERNION_WIDTH
}
# Types whose value is a geometry_msgs/Vector3 (a rotation vector or Euler angles, by
# configuration).
VECTOR_LAYOUTS: dict[str, Layout] = {
    name: layout for name, layout in STANDARD_TYPES.items() if layout.width == VECTOR_WIDTH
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
    """Return the layout of a standard type (orientation or vector), or None."""
    return STANDARD_TYPES.get(canonical_type_name(type_name))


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
