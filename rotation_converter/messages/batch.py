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
Orientation fields straight from many serialized ROS 2 messages (CDR), without deserializing them.

Only the header stamp, frame ids and the quaternion or vector are read; the
rest of each message is skipped.  The byte layouts are layouts.STANDARD_TYPES'
and the walk through one message is cdr.py's (shared with the node); this
module reads a whole packed batch (one buffer, offsets, lengths: what the
storage reader hands out) with numpy, for the bag tool: per-message byte
order, frame ids of any length, every message checked, and any message that
is not exactly one plain-CDR message of its type read by cdr.decode_one.  The
tests check every layout against rosbags' own deserializer and the
per-message path, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Any, Optional, Sequence

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from .cdr import (
    align,
    CdrError,
    decode_one,
    ENCAPSULATION_HEADER_SIZE,
    endianness,
    FLOAT64_SIZE,
    HEADER_STRING_OFFSET,
    STAMP_SIZE,
    UINT32_SIZE,
)
from .layouts import (
    Layout,
    rotation_block_indices,
    ROTATION_COVARIANCE_SIZE,
    STANDARD_TYPES,
    TRANSFORM_STAMPED_TYPE,
)

__all__ = [
    'FAST_PATHS',
    'FAST_TYPE_HASHES',
    'TF_MESSAGE_TYPE',
    'TF_ROTATION_PATH',
    'DecodedRows',
    'decode',
    'decode_packed',
    'has_fast_decoder',
    'rows_of',
]

TF_MESSAGE_TYPE = 'tf2_msgs/msg/TFMessage'
# TFMessage: a sequence of TransformStamped; the fast decoder reads each element with the
# TransformStamped layout.
TF_ROTATION_PATH = 'transforms[*].transform.rotation'
# The fast decoders, by (type, field path of the rotation): only these pairs are read from the
# bytes here.
FAST_PATHS: dict[tuple[str, str], str] = {
    **{(name, layout.value): name for name, layout in STANDARD_TYPES.items()},
    (TF_MESSAGE_TYPE, TF_ROTATION_PATH): TF_MESSAGE_TYPE,
}
# The RIHS01 hash of the ROS 2 Jazzy definition of each type the fast decoders read: a recording
# whose definition of a type hashes otherwise is not read here (its layout may differ).
FAST_TYPE_HASHES: dict[str, str] = {
    'geometry_msgs/msg/Pose':
        'RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa',
    'geometry_msgs/msg/PoseStamped':
        'RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8',
    'geometry_msgs/msg/PoseWithCovariance':
        'RIHS01_9a7c0fd234b7f45c6098745ecccd773ca1085670e64107135397aee31c02e1bb',
    'geometry_msgs/msg/PoseWithCovarianceStamped':
        'RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e',
    'geometry_msgs/msg/Quaternion':
        'RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684',
    'geometry_msgs/msg/QuaternionStamped':
        'RIHS01_381add86c6c3160644d228ca342182c7fd6c7fab11c7a85ad817a9cc22dbac6e',
    'geometry_msgs/msg/Transform':
        'RIHS01_beb83fbe698636351461f6f35d1abb20010c43d55374d81bd041f1ba2581fddc',
    'geometry_msgs/msg/TransformStamped':
        'RIHS01_0a241f87d04668d94099cbb5ba11691d5ad32c2f29682e4eb5653424bd275206',
    'geometry_msgs/msg/Vector3':
        'RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d',
    'geometry_msgs/msg/Vector3Stamped':
        'RIHS01_d4829622288cbb443886e7ea94ea5671a3b1be6bab4ad04224432a65f7d7887a',
    'nav_msgs/msg/Odometry':
        'RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0',
    'sensor_msgs/msg/Imu':
        'RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b',
    TF_MESSAGE_TYPE:
        'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
}


@dataclass(frozen=True)
class DecodedRows:
    """
    Rotations read from a list of messages; one row per value (per transform for TFMessage).

    ``message_index`` maps each row to its message in the input list;
    ``element_index`` (rows, k) holds the indices of the path's [*] steps (k = 0
    without any); ``frame_ids``/``child_frames`` are object arrays of str
    (``child_frames`` None when the element has no child frame); ``stamped``:
    the rows have a header (else sec/nanosec are 0); ``covariance`` (rows, 9):
    the rotational 3x3 block row-major as stored (rad^2), when asked for and the type has one.
    """

    message_index: np.ndarray
    sec: np.ndarray
    nanosec: np.ndarray
    frame_ids: np.ndarray
    child_frames: Optional[np.ndarray]
    values: np.ndarray
    element_index: Optional[np.ndarray] = None
    stamped: bool = True
    covariance: Optional[np.ndarray] = None


def rows_of(
    message_index: Sequence[int],
    element_index: Sequence[Sequence[int]],
    fields: Sequence[tuple[Any, ...]],
    *,
    width: int,
    steps: int,
    stamped: bool,
    child_frames: bool,
    covariance: bool,
) -> DecodedRows:
    """
    Build DecodedRows of one row per value, from lists.

    ``fields``: one (sec, nanosec, frame_id, child_frame, values, covariance
    block) per row; ``width``: numbers per value; ``steps``: [*] steps of the
    path; ``child_frames``/``covariance``: whether the rows have them.
    """
    count = len(fields)
    sec, nanosec, frame_ids, children, values, blocks = zip(*fields) if count else ((),) * 6
    return DecodedRows(
        np.array(message_index, dtype=np.int64).reshape(count),
        np.array(sec, dtype=np.int64).reshape(count),
        np.array(nanosec, dtype=np.int64).reshape(count),
        np.array(frame_ids, dtype=object).reshape(count),
        np.array(children, dtype=object).reshape(count) if child_frames else None,
        np.array(values, dtype=np.float64).reshape(count, width),
        np.array(element_index, dtype=np.int64).reshape(count, steps),
        stamped,
        np.array(blocks, dtype=np.float64).reshape(count, ROTATION_COVARIANCE_SIZE)
        if covariance
        else None,
    )


# Messages decoded at once: bounds the index arrays (a few times 8 bytes per byte read) whatever
# the batch's length.
_CHUNK_MESSAGES = 65536
_BIG_ENDIAN_BYTE = 0  # byte 1 of the encapsulation header: 0 big endian, 1 little endian
_LITTLE_ENDIAN_BYTE = 1


def _gather(buffer: np.ndarray, starts: np.ndarray, width: int) -> np.ndarray:
    """
    Return the (len(starts), width) uint8 rows buffer[start:start + width], each start any byte.

    One fancy index over a sliding window of the buffer: a copy of ``width``
    bytes per row, with no index array of the bytes.
    """
    if not len(starts):
        return np.zeros((0, width), dtype=np.uint8)
    return sliding_window_view(buffer, width)[starts]


def _read(
    buffer: np.ndarray,
    starts: np.ndarray,
    ok: np.ndarray,
    count: int,
    size: int,
    big: np.ndarray,
) -> np.ndarray:
    """
    Return the ``count`` unsigned ints of ``size`` bytes from each ``ok`` row's start (others 0).

    In the machine's little-endian order: a row of ``big`` has its words
    byte-swapped (an integer copy, so float bits stay as they were).
    """
    dtype = np.dtype(f'<u{size}')
    every = bool(ok.all())
    rows = slice(None) if every else np.flatnonzero(ok)
    got = _gather(buffer, starts[rows], count * size).view(dtype)
    swap = big[rows]
    if swap.any():
        got[swap] = got[swap].byteswap()
    if every:
        return got
    out = np.zeros((len(starts), count), dtype=dtype)
    out[rows] = got
    return out


def _texts(
    buffer: np.ndarray, starts: np.ndarray, sizes: np.ndarray, ok: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """
    Return (str of each ``ok`` row's bytes buffer[start:start + size], rows that are not UTF-8).

    Each distinct byte string is decoded once.
    """
    texts = np.full(len(starts), '', dtype=object)
    bad = np.zeros(len(starts), dtype=bool)
    rows = np.flatnonzero(ok & (sizes > 0))
    for size in sorted(set(sizes[rows].tolist())):  # (np.unique would load numpy.ma, 30 ms)
        group = rows[sizes[rows] == size]
        table = _gather(buffer, starts[group], size)
        if not (table != table[0]).any():
            uniques, inverse = table[:1], np.zeros(len(group), dtype=np.intp)
        else:
            uniques, inverse = np.unique(table, axis=0, return_inverse=True)
            inverse = inverse.reshape(-1)
        decoded = []
        for row in uniques:
            try:
                decoded.append(row.tobytes().decode())
            except UnicodeDecodeError:
                decoded.append(None)
        column = np.array(decoded + [None], dtype=object)[:-1][inverse]
        failed = np.equal(column, None)
        texts[group] = column
        bad[group[failed]] = True
    return texts, bad


@dataclass(frozen=True)
class _Fast:
    """What _decode_fast read: the fields of the rows in ``ok`` (the others are 0 or '')."""

    ok: np.ndarray
    sec: np.ndarray
    nanosec: np.ndarray
    frame_ids: np.ndarray
    child_frames: Optional[np.ndarray]
    values: np.ndarray
    covariance: Optional[np.ndarray]


def _encapsulation(
    buffer: np.ndarray, offsets: np.ndarray, lengths: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return (messages in plain CDR of either byte order, those that are big endian)."""
    ok = lengths >= ENCAPSULATION_HEADER_SIZE
    rows = np.flatnonzero(ok)
    head = _gather(buffer, offsets[rows], 2)
    ok[rows] = (head[:, 0] == 0) & (
        (head[:, 1] == _BIG_ENDIAN_BYTE) | (head[:, 1] == _LITTLE_ENDIAN_BYTE)
    )
    big = np.zeros(len(offsets), dtype=bool)
    big[rows] = head[:, 1] == _BIG_ENDIAN_BYTE
    return ok, big


def _element(
    buffer: np.ndarray,
    offsets: np.ndarray,
    lengths: np.ndarray,
    ok: np.ndarray,
    big: np.ndarray,
    position: np.ndarray,
    layout: Layout,
    with_covariance: bool,
) -> tuple[_Fast, np.ndarray]:
    """
    Read one ``layout`` element at each ``ok`` message's payload ``position``, as cdr.scan does.

    Returns its fields and where the element ends (after its tail).  An
    ``ok`` row of the result has its strings and fixed fields within the
    message and its strings in UTF-8; the others are for cdr.decode_one.
    """
    count = len(offsets)
    payload = offsets + ENCAPSULATION_HEADER_SIZE
    ok = ok.copy()
    sec = nanosec = np.zeros(count, dtype=np.int64)
    frame_ids = np.full(count, '', dtype=object)
    child_frames = None
    if layout.stamped:
        start = align(position, UINT32_SIZE)
        ok &= ENCAPSULATION_HEADER_SIZE + start + HEADER_STRING_OFFSET <= lengths
        header = _read(buffer, payload + start, ok, 3, UINT32_SIZE, big)
        sec = header[:, 0].view('<i4').astype(np.int64)
        nanosec = header[:, 1].astype(np.int64)
        length = header[:, 2].astype(np.int64)
        position = start + HEADER_STRING_OFFSET + length
        ok &= ENCAPSULATION_HEADER_SIZE + position <= lengths
        frame_ids, bad = _texts(
            buffer, payload + start + HEADER_STRING_OFFSET, np.maximum(length - 1, 0), ok
        )
        ok &= ~bad
    if layout.child_frame is not None:
        position = align(position, UINT32_SIZE)
        ok &= ENCAPSULATION_HEADER_SIZE + position + UINT32_SIZE <= lengths
        length = _read(buffer, payload + position, ok, 1, UINT32_SIZE, big)[:, 0]
        length = length.astype(np.int64)
        text_start = payload + position + UINT32_SIZE
        position = position + UINT32_SIZE + length
        ok &= ENCAPSULATION_HEADER_SIZE + position <= lengths
        child_frames, bad = _texts(buffer, text_start, np.maximum(length - 1, 0), ok)
        ok &= ~bad
    position = align(position, FLOAT64_SIZE) + FLOAT64_SIZE * layout.skip
    end = position + FLOAT64_SIZE * (layout.width + layout.covariance_size + layout.tail)
    ok &= ENCAPSULATION_HEADER_SIZE + end <= lengths
    read = layout.width + layout.covariance_size * with_covariance
    numbers = _read(buffer, payload + position, ok, read, FLOAT64_SIZE, big).view('<f8')
    numbers = numbers.astype(np.float64, copy=False)
    covariance = None
    if with_covariance:
        block = layout.width + np.array(rotation_block_indices(layout.covariance_size))
        covariance = numbers[:, block]
    values = numbers[:, :layout.width]
    return _Fast(ok, sec, nanosec, frame_ids, child_frames, values, covariance), end


def _decode_fast(
    buffer: np.ndarray,
    offsets: np.ndarray,
    lengths: np.ndarray,
    layout: Layout,
    with_covariance: bool,
) -> _Fast:
    """
    Decode the messages that are exactly one ``layout`` message in plain CDR, with numpy.

    A row is ``ok`` when its encapsulation is plain CDR (either byte order),
    its strings lie within it and are UTF-8, and it ends where its strings,
    the alignment and the layout's fixed fields put the end: the others are
    for cdr.decode_one.  Positions are payload-relative, as in cdr.py.
    """
    ok, big = _encapsulation(buffer, offsets, lengths)
    start = np.zeros(len(offsets), dtype=np.int64)
    fields, end = _element(buffer, offsets, lengths, ok, big, start, layout, with_covariance)
    fields.ok[...] &= ENCAPSULATION_HEADER_SIZE + end == lengths
    return fields


def _packed(
    buffer: np.ndarray, offsets: np.ndarray, lengths: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Check and return the batch as (uint8 buffer, int64 offsets, int64 lengths)."""
    buffer = np.asarray(buffer)
    offsets = np.asarray(offsets, dtype=np.int64).reshape(-1)
    lengths = np.asarray(lengths, dtype=np.int64).reshape(-1)
    if buffer.dtype != np.uint8 or buffer.ndim != 1:
        raise ValueError(f'buffer must be 1-D uint8, not {buffer.dtype} of shape {buffer.shape}')
    if len(offsets) != len(lengths):
        raise ValueError(f'{len(offsets)} offsets but {len(lengths)} lengths')
    outside = np.flatnonzero((offsets < 0) | (lengths < 0) | (offsets + lengths > len(buffer)))
    if len(outside):
        first = int(outside[0])
        raise ValueError(
            f'message {first} (offset {int(offsets[first])}, length {int(lengths[first])}) '
            f'lies outside the buffer of {len(buffer)} bytes'
        )
    return np.ascontiguousarray(buffer), offsets, lengths


def _refused(type_name: str, index: int, exc: Exception) -> CdrError:
    return CdrError(f'not a valid {type_name}: message {index} of the batch: {exc}')


def _decode_layout(
    buffer: np.ndarray, offsets: np.ndarray, lengths: np.ndarray, layout: Layout, covariance: bool
) -> DecodedRows:
    """Decode a batch of one standard type: numpy where exact, else cdr.decode_one per message."""
    count = len(offsets)
    with_covariance = covariance and layout.covariance_size > 0
    parts = [
        _decode_fast(
            buffer,
            offsets[start:start + _CHUNK_MESSAGES],
            lengths[start:start + _CHUNK_MESSAGES],
            layout,
            with_covariance,
        )
        for start in range(0, count, _CHUNK_MESSAGES)
    ]
    if not parts:
        parts = [_decode_fast(buffer, offsets, lengths, layout, with_covariance)]

    def joined(name: str) -> Any:
        columns = [getattr(part, name) for part in parts]
        return None if columns[0] is None else np.concatenate(columns)

    ok = joined('ok')
    sec, nanosec, frame_ids = joined('sec'), joined('nanosec'), joined('frame_ids')
    child_frames, values, block = joined('child_frames'), joined('values'), joined('covariance')
    for index in np.flatnonzero(~ok).tolist():
        start = int(offsets[index])
        raw = buffer[start:start + int(lengths[index])].tobytes()
        try:
            fields = decode_one(raw, layout, endianness(raw), covariance=with_covariance)
        except (struct.error, UnicodeDecodeError, CdrError) as exc:
            raise _refused(layout.type_name, index, exc) from None
        sec[index], nanosec[index], frame_ids[index], child, values[index], cov = fields[:6]
        if child_frames is not None:
            child_frames[index] = child
        if block is not None:
            block[index] = cov
    return DecodedRows(
        np.arange(count),
        sec,
        nanosec,
        frame_ids,
        child_frames,
        values,
        np.zeros((count, 0), dtype=np.int64),
        layout.stamped,
        block,
    )


def has_fast_decoder(type_name: str, path: str) -> bool:
    """Whether (type, field path of the rotation) is one this module reads from the bytes."""
    return (type_name, path) in FAST_PATHS


def _checked_type(type_name: str, path: Optional[str]) -> None:
    """Raise KeyError unless (type, path) -- path None: the type's standard one -- is fast."""
    if path is None:
        path = (
            TF_ROTATION_PATH if type_name == TF_MESSAGE_TYPE else STANDARD_TYPES[type_name].value
        )
    if FAST_PATHS.get((type_name, path)) is None:
        raise KeyError(f'no fast decoder for {type_name} at {path!r}')


def decode_packed(
    buffer: np.ndarray,
    offsets: np.ndarray,
    lengths: np.ndarray,
    type_name: str,
    path: Optional[str] = None,
    covariance: bool = False,
) -> DecodedRows:
    """
    Decode a packed batch of serialized messages of one type: header stamps, frame ids, rotations.

    Message i is buffer[offsets[i]:offsets[i] + lengths[i]] (``buffer`` uint8,
    1-D; offsets and lengths int64), CDR with its 4-byte encapsulation header,
    little or big endian, message by message.  With ``covariance``, the
    rotation covariances too.  ``path`` is the rotation's field path (default:
    the type's standard one); (type, path) must be in FAST_PATHS (KeyError).

    The result is the per-message path's (cdr.decode_one) bit for bit: the
    whole batch is read with numpy, and a message that is not exactly one
    plain-CDR message of the type (its strings past its end, not UTF-8, bytes
    missing or left over) is handed to cdr.decode_one, which reads it or
    raises CdrError naming the message's index in the batch.  ValueError when
    a message lies outside the buffer.
    """
    _checked_type(type_name, path)
    buffer, offsets, lengths = _packed(buffer, offsets, lengths)
    if type_name == TF_MESSAGE_TYPE:
        return _decode_tf(buffer, offsets, lengths)
    return _decode_layout(buffer, offsets, lengths, STANDARD_TYPES[type_name], covariance)


def decode(
    raws: Sequence[bytes], type_name: str, path: Optional[str] = None, covariance: bool = False
) -> DecodedRows:
    """
    Decode a list of serialized messages of one type (decode_packed of the list packed).

    Same conventions, results and errors as decode_packed; message indices
    are positions in ``raws``.
    """
    _checked_type(type_name, path)
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
    offsets = np.zeros(len(raws), dtype=np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    buffer = np.frombuffer(b''.join(raws), dtype=np.uint8)
    return decode_packed(buffer, offsets, lengths, type_name, path, covariance)


def _sequence_fields(raw: bytes, layout: Layout) -> list[tuple[Any, ...]]:
    """Return (sec, nanosec, frame_id, child_frame, values, None) of each element of a message."""
    order = endianness(raw)
    (count,) = struct.unpack_from(order + 'I', raw, ENCAPSULATION_HEADER_SIZE)
    position = UINT32_SIZE
    fields = []
    for _element_index in range(count):
        *row, position = decode_one(raw, layout, order, position)
        fields.append(tuple(row))
    return fields


def _decode_tf(buffer: np.ndarray, offsets: np.ndarray, lengths: np.ndarray) -> DecodedRows:
    """
    Decode TFMessages (a sequence of TransformStamped): one row per transform.

    The k-th transforms of all messages are read at once, with numpy; a
    message that is not exactly its transforms in plain CDR goes to the
    per-message path (cdr.decode_one, element after element).
    """
    layout = STANDARD_TYPES[TRANSFORM_STAMPED_TYPE]
    messages = len(offsets)
    ok, big = _encapsulation(buffer, offsets, lengths)
    ok &= lengths >= ENCAPSULATION_HEADER_SIZE + UINT32_SIZE
    payload = offsets + ENCAPSULATION_HEADER_SIZE
    counts = _read(buffer, payload, ok, 1, UINT32_SIZE, big)[:, 0].astype(np.int64)
    # The smallest transform: a stamp, two empty strings' lengths, translation and rotation.
    smallest = STAMP_SIZE + 2 * UINT32_SIZE + FLOAT64_SIZE * (layout.skip + layout.width)
    ok &= ENCAPSULATION_HEADER_SIZE + UINT32_SIZE + counts * smallest <= lengths
    position = np.full(messages, UINT32_SIZE, dtype=np.int64)
    elements = []
    for element in range(int(counts[ok].max(initial=0))):
        active = ok & (counts > element)
        fields, end = _element(buffer, offsets, lengths, active, big, position, layout, False)
        ok &= ~active | fields.ok
        position = np.where(active, end, position)
        elements.append(fields)
    ok &= ENCAPSULATION_HEADER_SIZE + position == lengths
    slow = {}
    for index in np.flatnonzero(~ok).tolist():
        start = int(offsets[index])
        raw = buffer[start:start + int(lengths[index])].tobytes()
        try:
            slow[index] = _sequence_fields(raw, layout)
        except (struct.error, UnicodeDecodeError, CdrError) as exc:
            raise _refused(TF_MESSAGE_TYPE, index, exc) from None
        counts[index] = len(slow[index])
    first_row = np.cumsum(counts) - counts
    total = int(counts.sum())
    message_index = np.repeat(np.arange(messages), counts)
    element_index = (np.arange(total) - first_row[message_index]).reshape(total, 1)
    sec = np.zeros(total, dtype=np.int64)
    nanosec = np.zeros(total, dtype=np.int64)
    frame_ids = np.full(total, '', dtype=object)
    child_frames = np.full(total, '', dtype=object)
    values = np.zeros((total, layout.width), dtype=np.float64)
    for element, fields in enumerate(elements):
        rows = np.flatnonzero(ok & (counts > element))
        at = first_row[rows] + element
        sec[at], nanosec[at] = fields.sec[rows], fields.nanosec[rows]
        frame_ids[at], child_frames[at] = fields.frame_ids[rows], fields.child_frames[rows]
        values[at] = fields.values[rows]
    for index, rows in slow.items():
        for element, (*texts_and_stamp, row_values, _block) in enumerate(rows):
            at = first_row[index] + element
            sec[at], nanosec[at], frame_ids[at], child_frames[at] = texts_and_stamp
            values[at] = row_values
    return DecodedRows(
        message_index, sec, nanosec, frame_ids, child_frames, values, element_index, True, None
    )
