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
The --out-bag bag: every message of the input as it is, plus the converted topics.

The converted topics are ``<series>/euler``, ``/axis_angle`` (and ``/euler_covariance``).

Every connection of the input is copied whatever its type: its topic, type
name, serialization format, QoS profiles (ROS 2) or caller id and latching
(ROS 1), its message definition and hash as the input has them, and every
message's bytes and receive time.  Where the input stores no definition (a
bag recorded by ROS 2 Humble), the copy gets the one it was read with
(ROS 2 Jazzy's), or none for a type that nobody here knows.  The new topics'
definitions are written too.  A ROS 2 input gives a ROS 2 bag folder (sqlite3 or mcap);
a ROS 1 input gives a ROS 1 .bag file (its messages are ROS 1 bytes, which
no ROS 2 storage holds as they are).

``<series>`` is the topic, ``<topic>/<child_frame>`` for an element-wise
series keyed by child frame (TFMessage), ``<topic>/element_<i>`` for one
keyed by index.  With --covariance, series whose type carries a covariance
also get ``/euler_covariance`` (EulerWithCovarianceStamped, in the units of
the angles squared, NaN when not available).  The new messages keep the
source's header (stamp and frame_id; the receive time and '' for unstamped
types; ``seq`` 0 in ROS 1) and its receive time.  Euler angles follow --axes
and --degrees (stored in a ROS 2 bag's custom data), and so do the axis-angle
angles (every angle follows --degrees).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from io import StringIO
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag1,
    ConnectionExtRosbag2,
    MessageDefinition,
    MessageDefinitionFormat,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.errors import WriterError
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.rosbag2.storage_mcap import McapWriter, Schema, write_schema
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer
from rosbags.typesys.store import Typestore
from ruamel.yaml import YAML

from .conversion import Converted, Options
from .definitions import (
    AXIS_ANGLE_STAMPED_TYPE,
    EULER_WITH_COVARIANCE_STAMPED_TYPE,
    output_typestore,
    VECTOR3_STAMPED_TYPE,
)
from .inputs import Recording
from .outputs import Needs, RawMessages
from .reading import NANOSECONDS_PER_SECOND, Rows, SeriesKey
from .. import core, messages
from ..files.atomic import AtomicDirectory
from ..files.errors import BagError, Named, ParameterError
from ..messages.fieldpaths import element_topic
from ..messages.vocabulary import OUTPUT_KINDS

__all__ = [
    'BAG_VERSION',
    'STORAGES',
    'BagOutput',
    'check_out_bag',
    'input_storage',
    'series_topic',
]

STORAGES = ('sqlite3', 'mcap')
BAG_VERSION = 9
ROS1_SUFFIX = '.bag'
EULER_SUFFIX = OUTPUT_KINDS['euler'].name
AXIS_ANGLE_SUFFIX = OUTPUT_KINDS['axis_angle'].name
EULER_COVARIANCE_SUFFIX = OUTPUT_KINDS['euler_covariance'].name
COVARIANCE_ENTRIES = 9  # float64[9], row-major 3x3
CUSTOM_DATA_PREFIX = 'rotation_converter.'
NO_SCHEMA_ENCODING = ''  # an MCAP schema with no definition (rosbags reads it back as none)


def input_storage(paths: list[Path]) -> str:
    """Return 'sqlite3' or 'mcap': the storage of the first input (its files or its suffix)."""
    first = paths[0]
    candidates = [first] if first.is_file() else sorted(first.iterdir())
    for candidate in candidates:
        if candidate.suffix == '.mcap':
            return 'mcap'
        if candidate.suffix == '.db3':
            return 'sqlite3'
    return 'sqlite3'


def check_out_bag(path: Path, ros2: bool, storage: Optional[str]) -> None:
    """Raise BagError when --out-bag / --storage cannot hold a copy of this input byte for byte."""
    if ros2:
        if path.suffix == ROS1_SUFFIX:
            raise BagError(
                str(path),
                'a ROS 2 input is rewritten as a ROS 2 bag folder, and a name ending in .bag '
                'is read as a ROS 1 bag file: choose another name',
            )
        return
    if storage is not None:
        raise ParameterError(
            'storage',
            f'a ROS 1 input is rewritten as a ROS 1 .bag file (its messages copied as they are), '
            f'not as {storage}',
        )
    if path.suffix != ROS1_SUFFIX:
        raise BagError(
            str(path),
            'a ROS 1 input is rewritten as a ROS 1 bag file: give ',
            Named('out_bag'),
            ' a .bag name',
        )


def series_topic(
    key: SeriesKey, element: Optional[tuple[int, ...]] = None, topic: Optional[str] = None
) -> str:
    """Return the topic prefix of a series: topic, topic/child_frame, or topic/element_<i>."""
    if element is not None:
        return element_topic(topic, element)
    if isinstance(key, str):
        return key
    topic, child = key
    return element_topic(topic, (), child)


class _Sqlite3Copier(Sqlite3Writer):
    """rosbags' sqlite3 storage: a type without definition gets no message_definitions row."""

    def add_msgtype(self, connection: Connection) -> None:
        if connection.msgdef.format != MessageDefinitionFormat.NONE:
            super().add_msgtype(connection)


class _McapCopier(McapWriter):
    """rosbags' mcap storage: a type without definition gets a schema with no encoding, no data."""

    def add_msgtype(self, connection: Connection) -> None:
        if connection.msgdef.format != MessageDefinitionFormat.NONE:
            super().add_msgtype(connection)
            return
        schema = Schema(len(self.schemas) + 1, connection.msgtype, NO_SCHEMA_ENCODING, '')
        self.schemas.append(schema)
        write_schema(self.chunk.bio, schema)


def _definition(source: Connection, typestore: Typestore) -> tuple[MessageDefinition, str]:
    """
    Return the definition and hash of a copy: its own, else those it was read with, else none.

    A bag that stores no definitions (ROS 2 Humble) is read with ROS 2
    Jazzy's; once the new topics bring definitions into the output bag,
    readers use only the bag's own (rosbags' AnyReader does), so the copies
    get the ones they were read with.  A type that nobody knows keeps none.
    """
    if source.msgdef.format != MessageDefinitionFormat.NONE:
        return source.msgdef, source.digest
    try:
        text, _digest = typestore.generate_msgdef(source.msgtype, ros_version=2)
        digest = typestore.hash_rihs01(source.msgtype)
    except Exception:  # not in the typestore (or not complete there): copied without one
        return source.msgdef, source.digest
    return MessageDefinition(MessageDefinitionFormat.MSG, text), digest


class _CopyingWriter(Writer):
    """
    rosbags' rosbag2 Writer that can also add a connection as an input has it.

    ``add_connection`` needs a definition and a hash (or a typestore that
    knows the type); ``add_copy`` takes them from the input connection (see
    ``_definition``), empty or not, so a type that nobody here knows is
    copied as well.
    """

    STORAGE_PLUGINS = {StoragePlugin.SQLITE3: _Sqlite3Copier, StoragePlugin.MCAP: _McapCopier}

    def add_copy(self, source: Connection, typestore: Typestore) -> Connection:
        """Add a connection with the topic, type, definition, hash, format, QoS of ``source``."""
        if not self.storage:
            raise WriterError('Bag was not opened.')
        ext = source.ext
        msgdef, digest = _definition(source, typestore)
        connection = Connection(
            id=len(self.connections) + 1,
            topic=source.topic,
            msgtype=source.msgtype,
            msgdef=msgdef,
            digest=digest,
            msgcount=0,
            ext=ConnectionExtRosbag2(
                serialization_format=ext.serialization_format,
                offered_qos_profiles=list(ext.offered_qos_profiles),
            ),
            owner=self,
        )
        stream = StringIO()
        yaml = YAML(typ='safe')
        yaml.default_flow_style = False
        yaml.dump(dump_qos_v9(list(ext.offered_qos_profiles)), stream)
        if connection.msgtype not in self.added_types:
            self.storage.add_msgtype(connection)
            self.added_types.add(connection.msgtype)
        self.storage.add_connection(connection, stream.getvalue().strip())
        self.connections.append(connection)
        self.counts[connection.id] = 0
        return connection


def _copy_key(connection: Connection) -> tuple:
    """Return what makes input connections one output connection (the parts of a split bag)."""
    ext = connection.ext
    if isinstance(ext, ConnectionExtRosbag1):
        extra: tuple = (ext.callerid, ext.latching)
    else:
        extra = (ext.serialization_format, tuple(ext.offered_qos_profiles))
    return (connection.topic, connection.msgtype, connection.msgdef, connection.digest, extra)


class BagOutput:
    """The output bag (a ROS 2 folder, or a ROS 1 .bag file), staged until publish."""

    needs = Needs(euler=True, axis_angle=True, raw=True)

    def __init__(
        self, path: Path, storage: Optional[str], reader: Recording, options: Options
    ) -> None:
        self.ros1 = not reader.is2
        self.path = path
        self.target = AtomicDirectory(path)
        self.storage = 'ros1' if self.ros1 else storage
        self.reader = reader
        self.options = options
        self.typestore = output_typestore(ros1=self.ros1)
        self.classes = self.typestore.types
        self.serialize = (
            self.typestore.serialize_ros1 if self.ros1 else self.typestore.serialize_cdr
        )
        self.writer: Any = None  # rosbags' ROS 1 Writer or a _CopyingWriter, once created
        self._copies: dict[int, Connection] = {}
        self._converted: dict[tuple[SeriesKey, str], Connection] = {}
        self.messages_written = 0

    @contextmanager
    def _writing(self) -> Iterator[None]:
        """Turn any failure of the bag writer (a full disk, ...) into BagError naming the bag."""
        try:
            yield
        except BagError:
            raise
        except Exception as exc:
            raise BagError(str(self.target.final), f'cannot write bag ({exc})') from None

    def create(self) -> None:
        """Create the staged bag and register every input connection as it is."""
        inner = self.target.create()
        with self._writing():
            if self.ros1:
                from rosbags.rosbag1 import Writer as Writer1  # ROS 1 outputs only

                self.writer = Writer1(inner)
                self.writer.open()
            else:
                self.writer = _CopyingWriter(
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
                key = _copy_key(conn)
                if key not in seen:
                    seen[key] = self._add_copy(conn)
                self._copies[id(conn)] = seen[key]

    def _add_copy(self, conn: Connection) -> Connection:
        if self.ros1:
            ext = conn.ext
            return self.writer.add_connection(
                conn.topic,
                conn.msgtype,
                msgdef=conn.msgdef.data,
                md5sum=conn.digest,
                callerid=ext.callerid,
                latching=ext.latching,
            )
        return self.writer.add_copy(conn, self.reader.typestore)

    def describe(self) -> str:
        """Return the path, the messages written and the storage."""
        return f'{self.path} ({self.messages_written} messages, {self.storage})'

    def write(self, raw: RawMessages, converted: Sequence[Converted]) -> None:
        """Copy one chunk's messages of the input, then write its converted series' messages."""
        self.write_raw(raw)
        for item in converted:
            self.write_converted(item)

    def write_raw(self, raw: list[tuple[Connection, int, bytes]]) -> None:
        """Copy input messages as they are."""
        write, copies = self.writer.write, self._copies
        with self._writing():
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
                    str(self.target.final),
                    f'topic {topic!r} is in the input already; not writing a second one',
                )
            conn = self.writer.add_connection(topic, type_name, typestore=self.typestore)
            self._converted[(key, suffix)] = conn
        return conn

    def write_converted(self, converted: Converted) -> None:
        """Write the chunk's ``/euler``, ``/axis_angle`` (and ``/euler_covariance``) messages."""
        with self._writing():
            self._write_converted(converted)

    def _write_converted(self, converted: Converted) -> None:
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
        serialize, classes, write = self.serialize, self.classes, self.writer.write
        ros1 = self.ros1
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
            stamp = time_class(sec=s, nanosec=ns)
            header = (
                header_class(seq=0, stamp=stamp, frame_id=frame)
                if ros1
                else header_class(stamp=stamp, frame_id=frame)
            )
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

    def finish(self) -> None:
        """Close the bag (index, metadata) in its staging place."""
        with self._writing():
            self.writer.close()
        self.writer = None

    def discard(self) -> None:
        """Abandon the staged bag."""
        if self.writer is not None:
            try:
                self.writer.abort()
            except Exception:
                pass  # the staging folder goes anyway
            self.writer = None
        self.target.discard()
