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
Serialized ROS 2 messages (CDR): where a rotation sits in the bytes; the outputs' bytes.

Where a standard type keeps its rotation in the bytes is its row of
layouts.STANDARD_TYPES.  Shared by the bag tool (batch.py decodes whole chunks
with numpy on top of this) and the node's hot loop (one message at a time).
Nothing here imports rclpy, rosbags or numpy.

Byte layouts follow the CDR rules that ROS 2 (rmw, Fast CDR) uses: a 4-byte
encapsulation header (byte 1: 0 big endian, 1 little endian), then each
primitive aligned to its own size relative to the end of that header; a
string is a uint32 length (including the terminating NUL) and its bytes.
Positions below are payload-relative (0 = just after the encapsulation
header) unless they are called offsets.

The encoders write little-endian plain CDR with zero padding; apart from the
padding bytes (which rclpy leaves uninitialized) their output is what
``rclpy.serialization.serialize_message`` gives for the same message (the
tests compare the two).
"""

from __future__ import annotations

import struct
from typing import Optional, Sequence

from .layouts import Layout, rotation_block_indices, ROTATION_COVARIANCE_SIZE

__all__ = [
    'CDR_BIG_ENDIAN',
    'CDR_LITTLE_ENDIAN',
    'ENCAPSULATION_HEADER_SIZE',
    'ENCAPSULATION_LITTLE_ENDIAN',
    'FLOAT64_SIZE',
    'UINT32_SIZE',
    'HEADER_STRING_LENGTH_OFFSET',
    'HEADER_STRING_OFFSET',
    'STAMP_SIZE',
    'CdrError',
    'CdrWriter',
    'RawReader',
    'align',
    'decode_one',
    'encode_axis_angle_stamped',
    'encode_euler_with_covariance_stamped',
    'encode_header',
    'encode_quaternion_stamped',
    'encode_vector3_stamped',
    'endianness',
    'euler_with_covariance_middle',
    'scan',
    'string_at',
]

# Encapsulation header (bytes 0..3): plain CDR, big or little endian; nothing else is read here.
ENCAPSULATION_HEADER_SIZE = 4
CDR_BIG_ENDIAN = b'\x00\x00'
CDR_LITTLE_ENDIAN = b'\x00\x01'
# What rclpy writes for a message: plain CDR, little endian, no options.
ENCAPSULATION_LITTLE_ENDIAN = CDR_LITTLE_ENDIAN + b'\x00\x00'
FLOAT64_SIZE = 8
UINT32_SIZE = 4
# Header = builtin_interfaces/Time (int32 sec, uint32 nanosec) then frame_id's uint32 length.
STAMP_SIZE = 8
HEADER_STRING_LENGTH_OFFSET = 8
HEADER_STRING_OFFSET = 12


class CdrError(ValueError):
    """Bytes that are not a message of the expected type; the message says where."""


_UINT32 = {order: struct.Struct(order + 'I') for order in '<>'}
_STAMP = {order: struct.Struct(order + 'iI') for order in '<>'}
_PADDING = tuple(b'\x00' * size for size in range(FLOAT64_SIZE))


def align(position: int, size: int) -> int:
    """``position`` rounded up to a multiple of ``size`` (a power of two)."""
    return (position + size - 1) & -size


def endianness(raw: bytes) -> str:
    """Return '<' or '>' (struct's byte order) of plain CDR bytes; CdrError for other encodings."""
    head = raw[:2]
    if head == CDR_LITTLE_ENDIAN:
        return '<'
    if head == CDR_BIG_ENDIAN:
        return '>'
    raise CdrError(
        f'unsupported CDR encapsulation header {bytes(raw[:ENCAPSULATION_HEADER_SIZE]).hex()}'
    )


def _string_end(raw: bytes, position: int, order: str) -> int:
    """Return the position after the CDR string whose length is at ``position``."""
    start = ENCAPSULATION_HEADER_SIZE + position
    (length,) = _UINT32[order].unpack_from(raw, start)
    end = start + UINT32_SIZE + length
    if end > len(raw):
        raise CdrError(
            f'string of {length} bytes at offset {start} runs past the end ({len(raw)} bytes)'
        )
    return position + UINT32_SIZE + length


def string_at(raw: bytes, position: int, order: str) -> tuple[str, int]:
    """(text, position after it) of the CDR string whose length field is at ``position``."""
    end = _string_end(raw, position, order)
    start = ENCAPSULATION_HEADER_SIZE + position + UINT32_SIZE
    stop = ENCAPSULATION_HEADER_SIZE + end
    last = stop - 1
    text = bytes(raw[start:last]) if stop > start else b''
    return text.decode(), end


def scan(
    raw: bytes, layout: Layout, order: str, position: int = 0, covariance: bool = False
) -> tuple[int, int, Optional[tuple[int, int]], tuple, Optional[list[float]], int]:
    """
    Walk one message of ``layout`` starting at ``position``.

    Returns (header start, header end, (child frame start, end) or None,
    rotation values, rotational covariance block (9 floats, row-major, as
    stored) or None, position after what was read: the rotation, and the
    covariance when asked for).  The header span covers
    the stamp and frame_id (length, bytes, NUL); without a header both are
    ``position``.  Raises CdrError, or struct.error when the bytes end early.
    """
    header_start = header_end = position
    if layout.stamped:
        header_start = align(position, UINT32_SIZE)
        header_end = position = _string_end(raw, header_start + STAMP_SIZE, order)
    child = None
    if layout.child_frame is not None:
        start = align(position, UINT32_SIZE)
        position = _string_end(raw, start, order)
        child = (start, position)
    position = align(position, FLOAT64_SIZE) + FLOAT64_SIZE * layout.skip
    values = struct.unpack_from(
        f'{order}{layout.width}d', raw, ENCAPSULATION_HEADER_SIZE + position
    )
    position += FLOAT64_SIZE * layout.width
    block = None
    if covariance and layout.covariance_size:
        stored = struct.unpack_from(
            f'{order}{layout.covariance_size}d', raw, ENCAPSULATION_HEADER_SIZE + position
        )
        block = [
            stored[index] for index in rotation_block_indices(layout.covariance_size)
        ]
        position += FLOAT64_SIZE * layout.covariance_size
    return header_start, header_end, child, values, block, position


def decode_one(
    raw: bytes, layout: Layout, order: str, position: int = 0, covariance: bool = False
) -> tuple:
    """Decode one message: (sec, nanosec, frame_id, child_frame, values, covariance, end)."""
    header_start, _header_end, child, values, block, end = scan(
        raw, layout, order, position, covariance
    )
    sec = nanosec = 0
    frame_id = child_frame = ''
    if layout.stamped:
        sec, nanosec = _STAMP[order].unpack_from(raw, ENCAPSULATION_HEADER_SIZE + header_start)
        frame_id, _ = string_at(raw, header_start + STAMP_SIZE, order)
    if child is not None:
        child_frame, _ = string_at(raw, child[0], order)
    return sec, nanosec, frame_id, child_frame, values, block, end


class RawReader:
    """
    Reads one complete little-endian message of a standard type for the node's hot loop.

    ``read(raw)`` gives (header bytes or None, rotation values, covariance
    block or None).  The header bytes are the payload's std_msgs/Header as it
    is serialized (stamp, frame_id's length, bytes and NUL), ready to be the
    start of an output's payload.  Anything that is not exactly such a message
    raises CdrError: another encapsulation (big endian, XCDR2, ...), bytes
    that end early or go on past the message, a string without its NUL, or a
    frame_id that is not UTF-8 or holds a NUL (rclpy would change those when
    deserializing); the caller then deserializes the message the ordinary way.
    """

    def __init__(self, layout: Layout, covariance: bool = False) -> None:
        self.layout = layout
        self.covariance = covariance and layout.covariance_size > 0
        # What follows the last value read, to the end of a complete message.
        unread = layout.tail + (0 if self.covariance else layout.covariance_size)
        self._rest = FLOAT64_SIZE * unread

    def read(self, raw: bytes) -> tuple[Optional[bytes], tuple, Optional[list[float]]]:
        """Return (header bytes or None, values, covariance or None) of ``raw``."""
        if raw[:ENCAPSULATION_HEADER_SIZE] != ENCAPSULATION_LITTLE_ENDIAN:
            raise CdrError('not little-endian plain CDR')
        try:
            start, end, child, values, block, position = scan(
                raw, self.layout, '<', 0, self.covariance
            )
        except struct.error as error:
            raise CdrError(str(error)) from None
        if ENCAPSULATION_HEADER_SIZE + position + self._rest != len(raw):
            raise CdrError('not the size of the message its strings make')
        if not self.layout.stamped:
            return None, values, block
        frame_start = ENCAPSULATION_HEADER_SIZE + start + HEADER_STRING_OFFSET
        _check_text(raw, frame_start, ENCAPSULATION_HEADER_SIZE + end)
        if child is not None:
            _check_text(
                raw,
                ENCAPSULATION_HEADER_SIZE + child[0] + UINT32_SIZE,
                ENCAPSULATION_HEADER_SIZE + child[1],
            )
        first, last = ENCAPSULATION_HEADER_SIZE + start, ENCAPSULATION_HEADER_SIZE + end
        header = raw[first:last]
        return header, values, block


def _check_text(raw: bytes, start: int, stop: int) -> None:
    """Raise CdrError unless raw[start:stop] is UTF-8 text without NUL, then one NUL."""
    if stop <= start or raw[stop - 1] != 0 or raw.find(b'\x00', start, stop - 1) != -1:
        raise CdrError('a string without its NUL terminator, or with a NUL inside')
    try:
        last = stop - 1
        raw[start:last].decode()
    except UnicodeDecodeError as error:
        raise CdrError(f'a string that is not UTF-8 ({error})') from None


def encode_header(sec: int, nanosec: int, frame_id: str) -> bytes:
    """Serialize a std_msgs/Header (no encapsulation): stamp, frame_id's length, bytes, NUL."""
    text = frame_id.encode()
    return _STAMP['<'].pack(sec, nanosec) + _UINT32['<'].pack(len(text) + 1) + text + b'\x00'


class CdrWriter:
    """
    Serializes a message field by field: plain CDR, little endian, with its encapsulation.

    Each field is aligned to its size, counted from the end of the
    encapsulation header, as CDR wants; ``data`` returns the message's bytes.
    """

    def __init__(self) -> None:
        self._out = bytearray(ENCAPSULATION_LITTLE_ENDIAN)

    def octet(self, value: int) -> None:
        """Write a byte, uint8 or char (0..255)."""
        self._out.append(value)

    def uint32(self, value: int) -> None:
        """Write an unsigned 32-bit integer (also the length of a sequence)."""
        out = self._out
        out += _PADDING[-len(out) % UINT32_SIZE]  # the encapsulation header is 4 bytes long
        out += _UINT32['<'].pack(value)

    def stamp(self, sec: int, nanosec: int) -> None:
        """Write a builtin_interfaces/Time."""
        out = self._out
        out += _PADDING[-len(out) % UINT32_SIZE]
        out += _STAMP['<'].pack(sec, nanosec)

    def string(self, text: str) -> None:
        """Write a string: its length with the NUL, its UTF-8 bytes, the NUL."""
        data = text.encode()
        out = self._out
        out += _PADDING[-len(out) % UINT32_SIZE]
        out += _UINT32['<'].pack(len(data) + 1)
        out += data
        out.append(0)

    def data(self) -> bytes:
        """Return the bytes written so far, with the encapsulation header."""
        return bytes(self._out)


_VECTOR3 = struct.Struct('<3d')
_QUATERNION = struct.Struct('<4d')
_COVARIANCE = struct.Struct(f'<{ROTATION_COVARIANCE_SIZE}d')


def _start(header: bytes) -> bytes:
    """Return encapsulation, header, and the padding that aligns what follows to 8."""
    return ENCAPSULATION_LITTLE_ENDIAN + header + _PADDING[-len(header) % FLOAT64_SIZE]


def encode_vector3_stamped(header: bytes, values: Sequence[float]) -> bytes:
    """Serialize a geometry_msgs/Vector3Stamped of a serialized header and (x, y, z)."""
    return _start(header) + _VECTOR3.pack(*values)


def encode_quaternion_stamped(header: bytes, values: Sequence[float]) -> bytes:
    """Serialize a geometry_msgs/QuaternionStamped of a serialized header and (x, y, z, w)."""
    return _start(header) + _QUATERNION.pack(*values)


def encode_axis_angle_stamped(header: bytes, axis: Sequence[float], angle: float) -> bytes:
    """Serialize a rotation_converter_interfaces/AxisAngleStamped: header, unit axis, angle."""
    x, y, z = axis
    return _start(header) + _QUATERNION.pack(x, y, z, angle)


def euler_with_covariance_middle(axes: str, degrees: bool) -> bytes:
    """
    Serialize what EulerWithCovarianceStamped holds between angles and covariance.

    That is axes, degrees and the padding before the covariance.

    They depend on ``axes`` and ``degrees`` only (the angles end 8-aligned),
    so a writer computes them once.
    """
    text = axes.encode()
    middle = _UINT32['<'].pack(len(text) + 1) + text + b'\x00' + (b'\x01' if degrees else b'\x00')
    return middle + _PADDING[-len(middle) % FLOAT64_SIZE]


def encode_euler_with_covariance_stamped(
    header: bytes, angles: Sequence[float], middle: bytes, covariance: Sequence[float]
) -> bytes:
    """
    Serialize a rotation_converter_interfaces/EulerWithCovarianceStamped.

    Of a serialized header, the angles, ``middle`` (euler_with_covariance_middle)
    and covariance[9], row-major.
    """
    return _start(header) + _VECTOR3.pack(*angles) + middle + _COVARIANCE.pack(*covariance)
