"""The --out-bag bag: the input's messages as they are, plus ``<series>/euler``, ``/axis_angle`` (and ``/euler_covariance``).

``<series>`` is the topic, ``<topic>/<child_frame>`` for an element-wise
series keyed by child frame (TFMessage), ``<topic>/element_<i>`` for one
keyed by index.  With --covariance, series whose type carries a covariance
also get ``/euler_covariance`` (EulerWithCovarianceStamped, in the units of
the angles squared, NaN when not available).  The
new messages keep the source's header (stamp and frame_id; the receive time
and '' for unstamped types) and its receive time.  Euler angles follow --axes
and --degrees (stored in the bag's custom data), and so do the axis-angle
angles (every angle follows --degrees).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Connection, MessageDefinitionFormat
from rosbags.rosbag2 import StoragePlugin, Writer

from .. import core, messages
from ..fieldpaths import element_topic
from ..vocabulary import OUTPUT_KINDS
from .atomic import AtomicDirectory
from .conversion import Converted, Options
from .definitions import (
    AXIS_ANGLE_STAMPED_TYPE,
    EULER_WITH_COVARIANCE_STAMPED_TYPE,
    VECTOR3_STAMPED_TYPE,
    output_typestore,
)
from .errors import BagError
from .reading import NANOSECONDS_PER_SECOND, Rows, SeriesKey

STORAGES = ('sqlite3', 'mcap')
BAG_VERSION = 9
EULER_SUFFIX = OUTPUT_KINDS['euler'].name
AXIS_ANGLE_SUFFIX = OUTPUT_KINDS['axis_angle'].name
EULER_COVARIANCE_SUFFIX = OUTPUT_KINDS['euler_covariance'].name
COVARIANCE_ENTRIES = 9  # float64[9], row-major 3x3
CUSTOM_DATA_PREFIX = 'rotation_converter.'


def input_storage(paths: list[Path]) -> str:
    """'sqlite3' or 'mcap': the storage of the first input (a bag folder's metadata or a file's suffix)."""
    first = paths[0]
    candidates = [first] if first.is_file() else sorted(first.iterdir())
    for candidate in candidates:
        if candidate.suffix == '.mcap':
            return 'mcap'
        if candidate.suffix == '.db3':
            return 'sqlite3'
    return 'sqlite3'


def series_topic(
    key: SeriesKey, element: Optional[tuple[int, ...]] = None, topic: Optional[str] = None
) -> str:
    """The topic prefix of a series: the topic, topic/child_frame (made a valid ROS name), or topic/element_<i>."""
    if element is not None:
        return element_topic(topic, element)
    if isinstance(key, str):
        return key
    topic, child = key
    return element_topic(topic, (), child)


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
            self.writer = Writer(
                inner, version=BAG_VERSION, storage_plugin=StoragePlugin[self.storage.upper()]
            )
            self.writer.open()
            for key, value in (
                ('axes', self.options.axes),
                ('degrees', str(self.options.degrees).lower()),
                ('unwrap', str(self.options.unwrap).lower()),
            ):
                self.writer.set_custom_data(CUSTOM_DATA_PREFIX + key, value)
            seen: dict[tuple, Connection] = {}
            for conn in self.reader.connections:
                ident = (
                    conn.topic,
                    conn.msgtype,
                    conn.ext.serialization_format,
                    tuple(conn.ext.offered_qos_profiles),
                )
                if ident not in seen:
                    seen[ident] = self._add_copy(conn)
                self._copies[id(conn)] = seen[ident]
        except BagError:
            raise
        except Exception as exc:
            raise BagError(str(self.folder.final), f'cannot write bag ({exc})') from None

    def _add_copy(self, conn: Connection) -> Connection:
        ext = conn.ext
        if conn.msgdef.format != MessageDefinitionFormat.NONE and conn.msgdef.data and conn.digest:
            return self.writer.add_connection(
                conn.topic,
                conn.msgtype,
                msgdef=conn.msgdef.data,
                rihs01=conn.digest,
                serialization_format=ext.serialization_format,
                offered_qos_profiles=ext.offered_qos_profiles,
            )
        return self.writer.add_connection(
            conn.topic,
            conn.msgtype,
            typestore=self.reader.typestore,
            serialization_format=ext.serialization_format,
            offered_qos_profiles=ext.offered_qos_profiles,
        )

    def write_raw(self, raw: list[tuple[Connection, int, bytes]]) -> None:
        """Copy input messages as they are."""
        write, copies = self.writer.write, self._copies
        for conn, timestamp, data in raw:
            write(copies[id(conn)], timestamp, data)
        self.messages_written += len(raw)

    def _connection(self, rows: Rows, suffix: str, type_name: str) -> Connection:
        key = rows.key
        conn = self._converted.get((key, suffix))
        if conn is None:
            topic = f'{series_topic(key, rows.element, rows.source.topic)}/{suffix}'
            if any(c.topic == topic for c in self.writer.connections):
                raise BagError(
                    str(self.folder.final),
                    f'topic {topic!r} is in the input already; not writing a second one',
                )
            conn = self.writer.add_connection(topic, type_name, typestore=self.typestore)
            self._converted[(key, suffix)] = conn
        return conn

    def write_converted(self, converted: Converted) -> None:
        """Write the chunk's ``/euler``, ``/axis_angle`` (and ``/euler_covariance``) messages."""
        rows = converted.rows
        euler_conn = self._connection(rows, EULER_SUFFIX, VECTOR3_STAMPED_TYPE)
        axis_conn = self._connection(rows, AXIS_ANGLE_SUFFIX, AXIS_ANGLE_STAMPED_TYPE)
        with_covariance = converted.covariance is not None and rows.covariance is not None
        covariance_conn = (
            self._connection(rows, EULER_COVARIANCE_SUFFIX, EULER_WITH_COVARIANCE_STAMPED_TYPE)
            if with_covariance
            else None
        )
        covariances = (
            converted.covariance.reshape(-1, COVARIANCE_ENTRIES)
            if with_covariance
            else [None] * len(rows.receive_ns)
        )
        axes_name = core.euler_convention(self.options.axes).name
        serialize, classes, write = self.typestore.serialize_cdr, self.classes, self.writer.write
        header_class, time_class = (
            classes['std_msgs/msg/Header'],
            classes['builtin_interfaces/msg/Time'],
        )
        sec, nanosec = np.divmod(rows.stamp_ns, NANOSECONDS_PER_SECOND)
        frames = rows.frame_ids.tolist() if rows.stamped else [''] * len(sec)
        for receive, s, ns, frame, euler, axis, angle, covariance in zip(
            rows.receive_ns.tolist(),
            sec.tolist(),
            nanosec.tolist(),
            frames,
            converted.euler.tolist(),
            converted.axis.tolist(),
            converted.angle.tolist(),
            covariances,
        ):
            header = header_class(stamp=time_class(sec=s, nanosec=ns), frame_id=frame)
            write(
                euler_conn,
                receive,
                serialize(messages.vector3_stamped(classes, header, euler), VECTOR3_STAMPED_TYPE),
            )
            write(
                axis_conn,
                receive,
                serialize(
                    messages.axis_angle_stamped(classes, header, axis, angle),
                    AXIS_ANGLE_STAMPED_TYPE,
                ),
            )
            if covariance_conn is not None:
                msg = messages.euler_with_covariance_stamped(
                    classes,
                    header,
                    euler,
                    axes_name,
                    self.options.degrees,
                    np.array(covariance, dtype=np.float64),
                )
                write(covariance_conn, receive, serialize(msg, EULER_WITH_COVARIANCE_STAMPED_TYPE))
        self.messages_written += (3 if covariance_conn is not None else 2) * len(sec)

    def commit(self) -> None:
        """Finish the bag (metadata) and move it into place."""
        try:
            self.writer.close()
        except Exception as exc:
            raise BagError(str(self.folder.final), f'cannot write bag ({exc})') from None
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
