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

"""Message definitions the bag tool needs at run time without ROS: rosbags typestores."""

from __future__ import annotations

from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from rosbags.typesys.store import Typestore

# The output types, under the names bag_output imports from here.
from ..messages.vocabulary import (  # noqa: F401
    AXIS_ANGLE_STAMPED_TYPE,
    EULER_WITH_COVARIANCE_STAMPED_TYPE,
    VECTOR3_STAMPED_TYPE,
)

# rotation_converter_interfaces/msg/AxisAngleStamped.msg, verbatim (a test compares the two).
AXIS_ANGLE_STAMPED_MSG = """\
# A rotation as a unit axis and an angle about it.
std_msgs/Header header
geometry_msgs/Vector3 axis  # unit axis
float64 angle               # radians in [0, pi], or degrees in [0, 180] where degrees is set
"""

# rotation_converter_interfaces/msg/EulerWithCovarianceStamped.msg, verbatim (a test compares the
# two); a backslash at the end of a line joins it with the next (one line in the file).
EULER_WITH_COVARIANCE_STAMPED_MSG = """\
# Euler angles with their 3x3 covariance.
std_msgs/Header header
geometry_msgs/Vector3 angles  # angles in the order of axes (x = first, y = second, z = third)
string axes                   # axis sequence, e.g. "sxyz" (s = static/extrinsic, \
r = rotating/intrinsic)
bool degrees                  # true: angles in degrees, false: radians
float64[9] covariance         # row-major, in the units of the angles squared
"""


def reference_typestore() -> Typestore:
    """ROS 2 Jazzy's message types (rosbags' copy): the layouts the CDR decoder was written for."""
    return get_typestore(Stores.ROS2_JAZZY)


def output_typestore(ros1: bool = False) -> Typestore:
    """
    Return Jazzy's (``ros1``: Noetic's) types, AxisAngleStamped and EulerWithCovarianceStamped.

    Everything the output bag's new topics use; in ROS 1 the header has a ``seq``.
    """
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(AXIS_ANGLE_STAMPED_MSG, AXIS_ANGLE_STAMPED_TYPE))
    store.register(
        get_types_from_msg(EULER_WITH_COVARIANCE_STAMPED_MSG, EULER_WITH_COVARIANCE_STAMPED_TYPE)
    )
    return store
