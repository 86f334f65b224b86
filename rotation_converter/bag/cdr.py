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
Orientation fields straight from serialized ROS 2 messages (CDR), without deserializing them.

Only the header stamp, frame ids and the quaternion or vector are read; the
rest of each message is skipped.  The byte layouts and the walk through one
message are rotation_converter.cdr's (shared with the node); this module reads
whole chunks with numpy.  The tests check every layout against rosbags' own
deserializer.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Optional, Sequence

import numpy as np

from .. import messages
from ..cdr import align as _align
from ..cdr import CDR_LAYOUTS, CdrError, CdrLayout
from ..cdr import decode_one as _decode_one
from ..cdr import ENCAPSULATION_HEADER_SIZE
from ..cdr import endianness as _endianness
from ..cdr import FLOAT64_SIZE, HEADER_STRING_LENGTH_OFFSET, HEADER_STRING_OFFSET
from ..cdr import string_at as _string_at
from ..cdr import TRANSFORM_STAMPED_TYPE

TF_MESSAGE_TYPE = 'tf2_msgs/msg/TFMessage'
ROTATION_BLOCK_ENTRIES = 9  # a 3x3 rotation covariance, row-major


# TFMessage: a sequence of TransformStamped; the fast decoder reads each element with the
# TransformStamped layout.
TF_ROTATION_PATH = 'transforms[*].transform.rotation'
# The fast decoders, by (type, field path of the rotation): only these pairs are read from the
# bytes here.
FAST_PATHS: dict[tuple[str, str], str] = {
    **{(name, messages.layout_for(name).value): name for name in CDR_LAYOUTS},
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


def _strings(rows: np.ndarray) -> np.ndarray:
    """Object array of the str in each row of bytes (all rows the same length)."""
    if len(rows) and rows.shape[1] and not (rows != rows[0]).any():
        return np.full(len(rows), rows[0].tobytes().decode(), dtype=object)
    return np.array(
        [row.tobytes().decode() for row in rows] if rows.shape[1] else [''] * len(rows),
        dtype=object,
    )


def _decode_uniform(
    raws: Sequence[bytes], layout: CdrLayout, covariance: bool
) -> Optional[DecodedRows]:
    """
    Decode all messages at once as one (N, size) byte array; None unless they all match.

    They match when they share one size and one set of string lengths.
    """
    first = raws[0]
    size = len(first)
    if any(len(raw) != size for raw in raws):
        return None
    table = np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(len(raws), size)
    if (table[:, :ENCAPSULATION_HEADER_SIZE] != table[0, :ENCAPSULATION_HEADER_SIZE]).any():
        return None
    order = _endianness(first)
    # String length fields must match too: equal sizes alone do not fix where frame_id ends and
    # child_frame_id starts.
    position = 0
    string_spans = []
    if layout.header:
        position = HEADER_STRING_LENGTH_OFFSET
        string_spans.append(position)
        _text, position = _string_at(first, position, order)
    if layout.child_frame:
        position = _align(position, 4)
        string_spans.append(position)
        _text, position = _string_at(first, position, order)
    for length_at in string_spans:
        column = ENCAPSULATION_HEADER_SIZE + length_at
        if (table[:, column:column + 4] != table[0, column:column + 4]).any():
            return None
    with_covariance = covariance and layout.covariance_size > 0
    *_fields, end = _decode_one(first, layout, order, covariance=with_covariance)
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
        block = stored[:, list(messages.rotation_block_indices(layout.covariance_size))].astype(
            np.float64
        )
    rows = len(raws)
    frame_ids = np.full(rows, '', dtype=object)
    child_frames = None
    sec = np.zeros(rows, dtype=np.int64)
    nanosec = np.zeros(rows, dtype=np.int64)
    if layout.header:
        stamp = np.ascontiguousarray(
            table[:, ENCAPSULATION_HEADER_SIZE:ENCAPSULATION_HEADER_SIZE + 8]
        )
        sec = stamp[:, :4].copy().view(order + 'i4')[:, 0].astype(np.int64)
        nanosec = stamp[:, 4:].copy().view(order + 'u4')[:, 0].astype(np.int64)
        start = ENCAPSULATION_HEADER_SIZE + HEADER_STRING_OFFSET
        length = int(struct.unpack_from(order + 'I', first, start - 4)[0])
        frame_ids = _strings(table[:, start:start + max(length - 1, 0)])
    if layout.child_frame:
        length_at = ENCAPSULATION_HEADER_SIZE + string_spans[-1]
        length = int(struct.unpack_from(order + 'I', first, length_at)[0])
        child_frames = _strings(table[:, length_at + 4:length_at + 4 + max(length - 1, 0)])
    return DecodedRows(
        np.arange(rows),
        sec,
        nanosec,
        frame_ids,
        child_frames,
        values.astype(np.float64),
        np.zeros((rows, 0), dtype=np.int64),
        layout.header,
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
            TF_ROTATION_PATH
            if type_name == TF_MESSAGE_TYPE
            else messages.layout_for(type_name).value
        )
    if FAST_PATHS.get((type_name, path)) is None:
        raise KeyError(f'no fast decoder for {type_name} at {path!r}')
    if type_name == TF_MESSAGE_TYPE:
        return _decode_sequence(raws, CDR_LAYOUTS[TRANSFORM_STAMPED_TYPE], covariance)
    layout = CDR_LAYOUTS[type_name]
    with_covariance = covariance and layout.covariance_size > 0
    if not raws:
        return _empty(layout, 0, with_covariance)
    try:
        uniform = _decode_uniform(raws, layout, covariance)
        if uniform is not None:
            return uniform
        rows = [
            _decode_one(raw, layout, _endianness(raw), covariance=with_covariance)[:6]
            for raw in raws
        ]
    except (struct.error, UnicodeDecodeError, CdrError) as exc:
        raise CdrError(f'not a valid {type_name}: {exc}') from None
    sec, nanosec, frame_ids, child_frames, values, blocks = zip(*rows)
    return DecodedRows(
        np.arange(len(raws)),
        np.array(sec, dtype=np.int64),
        np.array(nanosec, dtype=np.int64),
        np.array(frame_ids, dtype=object),
        np.array(child_frames, dtype=object) if layout.child_frame else None,
        np.array(values, dtype=np.float64),
        np.zeros((len(raws), 0), dtype=np.int64),
        layout.header,
        np.array(blocks, dtype=np.float64) if with_covariance else None,
    )


def _decode_sequence(raws: Sequence[bytes], layout: CdrLayout, covariance: bool) -> DecodedRows:
    """
    Decode messages that are one sequence of ``layout`` elements (TFMessage).

    One row per element.
    """
    index, elements, rows = [], [], []
    with_covariance = covariance and layout.covariance_size > 0
    try:
        for message, raw in enumerate(raws):
            order = _endianness(raw)
            (count,) = struct.unpack_from(order + 'I', raw, ENCAPSULATION_HEADER_SIZE)
            position = 4
            for element in range(count):
                *row, position = _decode_one(raw, layout, order, position, with_covariance)
                rows.append(row)
                index.append(message)
                elements.append(element)
    except (struct.error, UnicodeDecodeError, CdrError) as exc:
        raise CdrError(f'not a valid {TF_MESSAGE_TYPE}: {exc}') from None
    if not rows:
        return _empty(layout, 1, with_covariance)
    sec, nanosec, frame_ids, child_frames, values, blocks = zip(*rows)
    return DecodedRows(
        np.array(index, dtype=np.int64),
        np.array(sec, dtype=np.int64),
        np.array(nanosec, dtype=np.int64),
        np.array(frame_ids, dtype=object),
        np.array(child_frames, dtype=object) if layout.child_frame else None,
        np.array(values, dtype=np.float64),
        np.array(elements, dtype=np.int64).reshape(-1, 1),
        layout.header,
        np.array(blocks, dtype=np.float64) if with_covariance else None,
    )


def _empty(layout: CdrLayout, every_steps: int, covariance: bool) -> DecodedRows:
    """No rows, with the columns a layout would give."""
    return DecodedRows(
        np.zeros(0, dtype=np.int64),
        np.zeros(0, dtype=np.int64),
        np.zeros(0, dtype=np.int64),
        np.zeros(0, dtype=object),
        np.zeros(0, dtype=object) if layout.child_frame else None,
        np.zeros((0, layout.width)),
        np.zeros((0, every_steps), dtype=np.int64),
        layout.header,
        np.zeros((0, ROTATION_BLOCK_ENTRIES)) if covariance else None,
    )
