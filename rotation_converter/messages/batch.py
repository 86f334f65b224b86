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
module reads whole chunks with numpy (the bag tool).  The tests check every
layout against rosbags' own deserializer.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Any, Optional, Sequence

import numpy as np

from .cdr import (
    align,
    CdrError,
    decode_one,
    ENCAPSULATION_HEADER_SIZE,
    endianness,
    FLOAT64_SIZE,
    HEADER_STRING_LENGTH_OFFSET,
    STAMP_SIZE,
    string_at,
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
    'TF_MESSAGE_TYPE',
    'TF_ROTATION_PATH',
    'DecodedRows',
    'decode',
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


def _strings(rows: np.ndarray) -> np.ndarray:
    """Object array of the str in each row of bytes (all rows the same length)."""
    if len(rows) and rows.shape[1] and not (rows != rows[0]).any():
        return np.full(len(rows), rows[0].tobytes().decode(), dtype=object)
    return np.array(
        [row.tobytes().decode() for row in rows] if rows.shape[1] else [''] * len(rows),
        dtype=object,
    )


def _uniform_table(
    raws: Sequence[bytes], layout: Layout
) -> Optional[tuple[np.ndarray, str, list[int]]]:
    """
    Return (N, size) bytes, byte order, string length positions; None unless all messages match.

    They match when they share one size, one encapsulation and one set of string lengths.
    """
    first = raws[0]
    size = len(first)
    if any(len(raw) != size for raw in raws):
        return None
    table = np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(len(raws), size)
    if (table[:, :ENCAPSULATION_HEADER_SIZE] != table[0, :ENCAPSULATION_HEADER_SIZE]).any():
        return None
    order = endianness(first)
    # String length fields must match too: equal sizes alone do not fix where frame_id ends and
    # child_frame_id starts.
    position = 0
    string_spans = []
    if layout.stamped:
        position = HEADER_STRING_LENGTH_OFFSET
        string_spans.append(position)
        _text, position = string_at(first, position, order)
    if layout.child_frame is not None:
        position = align(position, UINT32_SIZE)
        string_spans.append(position)
        _text, position = string_at(first, position, order)
    for length_at in string_spans:
        column = ENCAPSULATION_HEADER_SIZE + length_at
        if (table[:, column:column + UINT32_SIZE] != table[0, column:column + UINT32_SIZE]).any():
            return None
    return table, order, string_spans


def _uniform_values(
    table: np.ndarray, first: bytes, layout: Layout, order: str, with_covariance: bool
) -> tuple[np.ndarray, Optional[np.ndarray]]:
    """Return the rotations (N, width) and rotational covariance blocks (N, 9) or None."""
    *_fields, end = decode_one(first, layout, order, covariance=with_covariance)
    value_start = (
        ENCAPSULATION_HEADER_SIZE
        + end
        - FLOAT64_SIZE * (layout.width + layout.covariance_size * with_covariance)
    )
    f64 = np.dtype(order + 'f8')
    values = np.ascontiguousarray(
        table[:, value_start:value_start + FLOAT64_SIZE * layout.width]
    ).view(f64)
    block = None
    if with_covariance:
        covariance_start = value_start + FLOAT64_SIZE * layout.width
        stored = np.ascontiguousarray(
            table[:, covariance_start:covariance_start + FLOAT64_SIZE * layout.covariance_size]
        ).view(f64)
        block = stored[:, list(rotation_block_indices(layout.covariance_size))].astype(
            np.float64
        )
    return values.astype(np.float64), block


def _uniform_string(table: np.ndarray, first: bytes, order: str, length_at: int) -> np.ndarray:
    """Return the strings whose length field is at payload position ``length_at``."""
    start = ENCAPSULATION_HEADER_SIZE + length_at
    length = int(struct.unpack_from(order + 'I', first, start)[0])
    text_start = start + UINT32_SIZE
    return _strings(table[:, text_start:text_start + max(length - 1, 0)])


def _uniform_stamps(table: np.ndarray, order: str) -> tuple[np.ndarray, np.ndarray]:
    """Return the header stamps' (sec, nanosec) as int64."""
    stamp = np.ascontiguousarray(
        table[:, ENCAPSULATION_HEADER_SIZE:ENCAPSULATION_HEADER_SIZE + STAMP_SIZE]
    )
    sec = stamp[:, :4].copy().view(order + 'i4')[:, 0].astype(np.int64)
    nanosec = stamp[:, 4:].copy().view(order + 'u4')[:, 0].astype(np.int64)
    return sec, nanosec


def _decode_uniform(
    raws: Sequence[bytes], layout: Layout, covariance: bool
) -> Optional[DecodedRows]:
    """
    Decode all messages at once as one (N, size) byte array; None unless they all match.

    They match when they share one size and one set of string lengths.
    """
    uniform = _uniform_table(raws, layout)
    if uniform is None:
        return None
    table, order, string_spans = uniform
    first = raws[0]
    rows = len(raws)
    values, block = _uniform_values(
        table, first, layout, order, covariance and layout.covariance_size > 0
    )
    sec = nanosec = np.zeros(rows, dtype=np.int64)
    frame_ids = np.full(rows, '', dtype=object)
    if layout.stamped:
        sec, nanosec = _uniform_stamps(table, order)
        frame_ids = _uniform_string(table, first, order, HEADER_STRING_LENGTH_OFFSET)
    child_frames = None
    if layout.child_frame is not None:
        child_frames = _uniform_string(table, first, order, string_spans[-1])
    return DecodedRows(
        np.arange(rows),
        sec,
        nanosec,
        frame_ids,
        child_frames,
        values,
        np.zeros((rows, 0), dtype=np.int64),
        layout.stamped,
        block,
    )


def has_fast_decoder(type_name: str, path: str) -> bool:
    """Whether (type, field path of the rotation) is one this module reads from the bytes."""
    return (type_name, path) in FAST_PATHS


def decode(
    raws: Sequence[bytes], type_name: str, path: Optional[str] = None, covariance: bool = False
) -> DecodedRows:
    """
    Decode serialized messages of one type: header stamps, frame ids, rotations.

    With ``covariance``, their rotation covariances too. ``path`` is the
    rotation's field path (default: the type's standard one); (type, path)
    must be in FAST_PATHS.
    """
    if path is None:
        path = (
            TF_ROTATION_PATH if type_name == TF_MESSAGE_TYPE else STANDARD_TYPES[type_name].value
        )
    if FAST_PATHS.get((type_name, path)) is None:
        raise KeyError(f'no fast decoder for {type_name} at {path!r}')
    if type_name == TF_MESSAGE_TYPE:
        return _decode_sequence(raws, STANDARD_TYPES[TRANSFORM_STAMPED_TYPE], covariance)
    layout = STANDARD_TYPES[type_name]
    with_covariance = covariance and layout.covariance_size > 0
    try:
        uniform = _decode_uniform(raws, layout, covariance) if raws else None
        if uniform is not None:
            return uniform
        fields = [
            decode_one(raw, layout, endianness(raw), covariance=with_covariance)[:6]
            for raw in raws
        ]
    except (struct.error, UnicodeDecodeError, CdrError) as exc:
        raise CdrError(f'not a valid {type_name}: {exc}') from None
    return _rows(layout, range(len(raws)), [()] * len(raws), fields, 0, with_covariance)


def _rows(
    layout: Layout,
    message_index: Sequence[int],
    element_index: Sequence[Sequence[int]],
    fields: Sequence[tuple[Any, ...]],
    steps: int,
    covariance: bool,
) -> DecodedRows:
    return rows_of(
        message_index,
        element_index,
        fields,
        width=layout.width,
        steps=steps,
        stamped=layout.stamped,
        child_frames=layout.child_frame is not None,
        covariance=covariance,
    )


def _decode_sequence(raws: Sequence[bytes], layout: Layout, covariance: bool) -> DecodedRows:
    """
    Decode messages that are one sequence of ``layout`` elements (TFMessage).

    One row per element.
    """
    index, elements, fields = [], [], []
    with_covariance = covariance and layout.covariance_size > 0
    try:
        for message, raw in enumerate(raws):
            order = endianness(raw)
            (count,) = struct.unpack_from(order + 'I', raw, ENCAPSULATION_HEADER_SIZE)
            position = UINT32_SIZE
            for element in range(count):
                *row, position = decode_one(raw, layout, order, position, with_covariance)
                fields.append(row)
                index.append(message)
                elements.append((element,))
    except (struct.error, UnicodeDecodeError, CdrError) as exc:
        raise CdrError(f'not a valid {TF_MESSAGE_TYPE}: {exc}') from None
    return _rows(layout, index, elements, fields, 1, with_covariance)
