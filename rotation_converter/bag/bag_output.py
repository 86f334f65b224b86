"""The --out-bag bag: the input's messages copied as they are, plus ``<series>/euler`` and ``<series>/axis_angle``.

``<series>`` is the topic, or ``<topic>/<child_frame>`` for TFMessage.  The
new messages keep the source's header (stamp and frame_id; the receive time
and '' for unstamped types) and its receive time.  Euler angles follow --axes
and --degrees (stored in the bag's custom data); AxisAngleStamped is always
radians, as its definition says.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Optional

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Connection, MessageDefinitionFormat
from rosbags.rosbag2 import StoragePlugin, Writer

from .. import messages
from .atomic import AtomicDirectory
from .conversion import Converted, Options
from .definitions import AXIS_ANGLE_STAMPED_TYPE, VECTOR3_STAMPED_TYPE, output_typestore
from .errors import BagError
from .reading import NANOSECONDS_PER_SECOND, SeriesKey

STORAGES = ("sqlite3", "mcap")
BAG_VERSION = 9
EULER_SUFFIX = "euler"
AXIS_ANGLE_SUFFIX = "axis_angle"
CUSTOM_DATA_PREFIX = "rotation_converter."
_NOT_IN_NAME = re.compile(r"[^A-Za-z0-9_/]")


def input_storage(paths: list[Path]) -> str:
    """'sqlite3' or 'mcap': the storage of the first input (a bag folder's metadata or a file's suffix)."""
    first = paths[0]
    candidates = [first] if first.is_file() else sorted(first.iterdir())
    for candidate in candidates:
        if candidate.suffix == ".mcap":
            return "mcap"
        if candidate.suffix == ".db3":
            return "sqlite3"
    return "sqlite3"


def series_topic(key: SeriesKey) -> str:
    """The topic prefix of a series: the topic, or topic/child_frame (made a valid ROS name) for TF."""
    if isinstance(key, str):
        return key
    topic, child = key
    name = _NOT_IN_NAME.sub("_", child).strip("/") or "_"
    name = "/".join(f"_{part}" if part[:1].isdigit() else part for part in name.split("/") if part)
    return f"{topic.rstrip('/')}/{name}"


class BagOutput:
    """The output bag, staged in a temporary folder until commit()."""

    def __init__(self, path: Path, storage: str, reader: AnyReader, options: Options) -> None:
        self.folder = AtomicDirectory(path)
        self.storage = storage
        self.reader = reader
        self.options = options
        self.typestore = output_typestore()
        self.classes = self.typestore.types
        self.writer: Optional[Writer] = None
        self._copies: dict[int, Connection] = {}
        self._converted: dict[tuple[SeriesKey, str], Connection] = {}
        self.messages_written = 0

    def open(self) -> None:
        """Create the staged bag and register every input connection."""
        inner = self.folder.open()
        try:
            self.writer = Writer(inner, version=BAG_VERSION, storage_plugin=StoragePlugin[self.storage.upper()])
            self.writer.open()
            for key, value in (("axes", self.options.axes), ("degrees", str(self.options.degrees).lower()),
                               ("unwrap", str(self.options.unwrap).lower())):
                self.writer.set_custom_data(CUSTOM_DATA_PREFIX + key, value)
            seen: dict[tuple, Connection] = {}
            for conn in self.reader.connections:
                ident = (conn.topic, conn.msgtype, conn.ext.serialization_format, tuple(conn.ext.offered_qos_profiles))
                if ident not in seen:
                    seen[ident] = self._add_copy(conn)
                self._copies[id(conn)] = seen[ident]
        except BagError:
            raise
        except Exception as exc:
            raise BagError(str(self.folder.final), f"cannot write bag ({exc})") from None

    def _add_copy(self, conn: Connection) -> Connection:
        ext = conn.ext
        if conn.msgdef.format != MessageDefinitionFormat.NONE and conn.msgdef.data and conn.digest:
            return self.writer.add_connection(
                conn.topic, conn.msgtype, msgdef=conn.msgdef.data, rihs01=conn.digest,
                serialization_format=ext.serialization_format, offered_qos_profiles=ext.offered_qos_profiles,
            )
        return self.writer.add_connection(
            conn.topic, conn.msgtype, typestore=self.reader.typestore,
            serialization_format=ext.serialization_format, offered_qos_profiles=ext.offered_qos_profiles,
        )

    def write_raw(self, raw: list[tuple[Connection, int, bytes]]) -> None:
        """Copy input messages as they are."""
        write, copies = self.writer.write, self._copies
        for conn, timestamp, data in raw:
            write(copies[id(conn)], timestamp, data)
        self.messages_written += len(raw)

    def _connection(self, key: SeriesKey, suffix: str, type_name: str) -> Connection:
        conn = self._converted.get((key, suffix))
        if conn is None:
            topic = f"{series_topic(key)}/{suffix}"
            if any(c.topic == topic for c in self.writer.connections):
                raise BagError(str(self.folder.final), f"topic {topic!r} is in the input already; not writing a second one")
            conn = self.writer.add_connection(topic, type_name, typestore=self.typestore)
            self._converted[(key, suffix)] = conn
        return conn

    def write_converted(self, converted: Converted) -> None:
        """Write the chunk's ``/euler`` (Vector3Stamped) and ``/axis_angle`` (AxisAngleStamped) messages."""
        rows = converted.rows
        euler_conn = self._connection(rows.key, EULER_SUFFIX, VECTOR3_STAMPED_TYPE)
        axis_conn = self._connection(rows.key, AXIS_ANGLE_SUFFIX, AXIS_ANGLE_STAMPED_TYPE)
        serialize, classes, write = self.typestore.serialize_cdr, self.classes, self.writer.write
        header_class, time_class = classes["std_msgs/msg/Header"], classes["builtin_interfaces/msg/Time"]
        sec, nanosec = np.divmod(rows.stamp_ns, NANOSECONDS_PER_SECOND)
        frames = rows.frame_ids.tolist() if rows.stamped else [""] * len(sec)
        for receive, s, ns, frame, euler, axis, angle in zip(
            rows.receive_ns.tolist(), sec.tolist(), nanosec.tolist(), frames,
            converted.euler.tolist(), converted.axis.tolist(), converted.angle.tolist(),
        ):
            header = header_class(stamp=time_class(sec=s, nanosec=ns), frame_id=frame)
            write(euler_conn, receive, serialize(messages.vector3_stamped(classes, header, euler), VECTOR3_STAMPED_TYPE))
            write(axis_conn, receive, serialize(messages.axis_angle_stamped(classes, header, axis, angle), AXIS_ANGLE_STAMPED_TYPE))
        self.messages_written += 2 * len(sec)

    def commit(self) -> None:
        """Finish the bag (metadata) and move it into place."""
        try:
            self.writer.close()
        except Exception as exc:
            raise BagError(str(self.folder.final), f"cannot write bag ({exc})") from None
        self.writer = None
        self.folder.commit()

    def discard(self) -> None:
        """Abandon the staged bag."""
        if self.writer is not None:
            try:
                self.writer.abort()
            except Exception:
                pass  # the folder goes anyway
            self.writer = None
        self.folder.discard()
