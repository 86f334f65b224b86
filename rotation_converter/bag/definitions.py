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

from collections.abc import Sequence

from rosbags.interfaces import Connection, MessageDefinitionFormat
from rosbags.typesys import get_types_from_idl, get_types_from_msg, get_typestore, Stores
from rosbags.typesys.store import Typestore

# The output types, under the names bag_output imports from here.
from ..messages.vocabulary import (  # noqa: F401
    AXIS_ANGLE_STAMPED_TYPE,
    EULER_WITH_COVARIANCE_STAMPED_TYPE,
    VECTOR3_STAMPED_TYPE,
)

# Why a topic cannot be read (the summary's reasons): its connection's stored definition.
SERVICE_EVENTS = 'service events (a srv type; --out-bag copies them)'
UNPARSED = 'a message definition that does not parse (--out-bag copies it)'
HASH_MISMATCH = 'a message definition that does not match its hash (--out-bag copies it)'
SERVICE_EVENT_SUFFIX = '/_service_event'
SERVICE_TYPE_PART = '/srv/'
IDL_SEPARATOR = '=' * 80 + '\n'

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


def _types_of(connection: Connection) -> dict:
    """Parse one connection's stored definition (msg or idl), as rosbags' AnyReader does."""
    data = connection.msgdef.data
    if connection.msgdef.format == MessageDefinitionFormat.MSG:
        return dict(get_types_from_msg(data, connection.msgtype))
    types: dict = {}
    if data.startswith(f'{IDL_SEPARATOR}IDL: '):
        for part in data.split(IDL_SEPARATOR)[1:]:
            _header, idl = part.split('\n', 1)
            types.update(get_types_from_idl(idl))
    else:
        types.update(get_types_from_idl(data))
    return types


def is_service_event(connection: Connection) -> bool:
    """Whether a connection records a service's events (``<service>/_service_event``, srv type)."""
    return connection.topic.endswith(SERVICE_EVENT_SUFFIX) or SERVICE_TYPE_PART in (
        connection.msgtype
    )


def bag_typestore(
    connections: Sequence[Connection], is2: bool
) -> tuple[Typestore, dict[str, str]]:
    """
    Return the types to read the connections with, and why some topics cannot be read.

    As rosbags' AnyReader builds them: the bag's own definitions when it
    stores any, else ROS 2 Jazzy's (``reference_typestore``); but each
    connection's definition is parsed alone, so a service event or a
    definition that does not parse (or does not match its hash) costs that
    topic only.  The second value maps such topics to the reason
    (SERVICE_EVENTS, UNPARSED or HASH_MISMATCH).
    """
    failed: dict[str, str] = {}
    for connection in connections:
        if is_service_event(connection):
            failed[connection.topic] = SERVICE_EVENTS
    stored = [
        c
        for c in connections
        if c.msgdef.format != MessageDefinitionFormat.NONE and c.topic not in failed
    ]
    types: dict = {}
    digests: dict[str, tuple[str, str]] = {}
    if any(c.msgdef.format != MessageDefinitionFormat.NONE for c in connections):
        for connection in stored:
            try:
                types.update(_types_of(connection))
            except Exception:  # rosbags' parsers raise several types; this topic only is lost
                failed[connection.topic] = UNPARSED
                continue
            if connection.digest:
                digests[connection.msgtype] = (connection.digest, connection.topic)
    else:
        types.update(reference_typestore().fielddefs)
    store = get_typestore(Stores.EMPTY)
    try:
        store.register(types)
    except Exception:  # conflicting definitions: register each type alone, keep what registers
        for name, definition in types.items():
            try:
                store.register({name: definition})
            except Exception:
                continue
    digest_of = store.hash_rihs01 if is2 else lambda name: store.generate_msgdef(name)[1]
    for msgtype, (digest, topic) in digests.items():
        try:
            matches = digest_of(msgtype) == digest
        except Exception:  # a type that does not resolve (a dependency missing)
            matches = True  # not a mismatch: the topic is left out as a missing definition
        if not matches:
            for connection in connections:
                if connection.msgtype == msgtype:
                    failed.setdefault(connection.topic, HASH_MISMATCH)
    return store, failed
