"""Message definitions the bag tool needs at run time without ROS: rosbags typestores."""

from __future__ import annotations

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

AXIS_ANGLE_STAMPED_TYPE = "rotation_converter_interfaces/msg/AxisAngleStamped"
VECTOR3_STAMPED_TYPE = "geometry_msgs/msg/Vector3Stamped"
# rotation_converter_interfaces/msg/AxisAngleStamped.msg, verbatim (a test compares the two).
AXIS_ANGLE_STAMPED_MSG = """\
# A rotation as a unit axis and an angle about it.
std_msgs/Header header
geometry_msgs/Vector3 axis  # unit axis
float64 angle               # radians, in [0, pi]
"""


def reference_typestore() -> Typestore:
    """ROS 2 Jazzy's message types (rosbags' copy): the layouts the CDR decoder was written for."""
    return get_typestore(Stores.ROS2_JAZZY)


def output_typestore() -> Typestore:
    """Jazzy's types plus AxisAngleStamped: everything the output bag's new topics use."""
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(AXIS_ANGLE_STAMPED_MSG, AXIS_ANGLE_STAMPED_TYPE))
    return store
