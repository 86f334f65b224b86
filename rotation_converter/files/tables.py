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
Arrow tables of converted orientations: the bag and fleet tools' columns, as CSV and Parquet.

ROS-free (numpy and pyarrow only).  One row per sample; columns, in order:

- ``topic``: the series name (a topic, or ``<topic>[<i>]`` for one element
  of a ``[*]`` field path);
- ``header_stamp``: the message's header stamp, missing for types without a
  header; ``receive_time``: when the bag recorded the message;
- ``frame_id``: the header's frame_id, or the child frame of a TF series;
- the value columns of the representation (Euler angles named after their
  axes, radians unless degrees), then the standard deviations
  (``<angle>_std``) with covariance;
- ``gimbal_lock`` for Euler angles.

CSV: stamps as exact decimal seconds ``sec.nnnnnnnnn`` (never a float),
floats in the shortest text that reads back to the same double (``nan``,
``inf``), gimbal_lock as 0/1, text fields unquoted unless they hold a comma,
a quote or a line break (then that row's text fields are quoted, RFC 4180).
Parquet: stamps as ``timestamp[ns, UTC]`` (exact int64 nanoseconds),
``topic`` and ``frame_id`` dictionary-encoded, gimbal_lock boolean; what the
values are (representation, axes, units, package version) is in the file's
metadata under ``rotation_converter`` (JSON) and in each value column's
``unit`` field metadata.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import json
import re
from typing import Any, BinaryIO, Optional

import numpy as np
import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from .. import __version__

__all__ = [
    'METADATA_KEY',
    'Block',
    'Layout',
    'arrow_numbers',
    'arrow_strings',
    'csv_header',
    'exact_seconds',
    'open_parquet',
    'parquet_table',
    'read_metadata',
    'write_csv_rows',
]

METADATA_KEY = 'rotation_converter'
NANOSECONDS_PER_SECOND = 1_000_000_000
FRACTION_DIGITS = 9
WHOLE_DIGITS = 10  # |int64| nanoseconds are below 10**10 seconds
SECONDS_WIDTH = 1 + WHOLE_DIGITS + 1 + FRACTION_DIGITS  # sign, seconds, point, fraction
HALF_DIGITS = WHOLE_DIGITS // 2
CSV_SPECIAL = re.compile('[,"\r\n]')  # characters that make a CSV field need quotes (RFC 4180)
STAMP_TYPE = pa.timestamp('ns', tz='UTC')
TEXT_TYPE = pa.dictionary(pa.int32(), pa.string())
PARQUET_COMPRESSION = 'zstd'
DICTIONARY_COLUMNS = ['topic', 'frame_id']


# Arrow arrays are built from their buffers here, never with pa.array or pa.scalar: those make
# pyarrow import pandas when it is installed (about 0.8 s, in every process that writes a table).


def arrow_numbers(
    values: np.ndarray,
    arrow_type: Optional[pa.DataType] = None,
    missing: Optional[np.ndarray] = None,
) -> pa.Array:
    """
    Return an Arrow array over a 1-D numpy array of numbers or bools (copied only if strided).

    ``arrow_type``: the Arrow type (default: the numpy dtype's); ``missing``: bool
    (N,) of the rows that are null, or None.
    """
    values = np.asarray(values)
    if values.ndim != 1:
        raise ValueError(f'arrow_numbers takes a 1-D array, not one of shape {values.shape}')
    if arrow_type is None:
        arrow_type = pa.from_numpy_dtype(values.dtype)
    elif values.dtype != np.bool_ and arrow_type.bit_width != 8 * values.dtype.itemsize:
        raise ValueError(f'{values.dtype} values cannot be the buffer of an Arrow {arrow_type}')
    if values.dtype == np.bool_:
        data = pa.py_buffer(np.packbits(values, bitorder='little'))
    else:
        data = pa.py_buffer(np.ascontiguousarray(values))
    validity, nulls = _validity(missing)
    return pa.Array.from_buffers(arrow_type, len(values), [validity, data], null_count=nulls)


def _validity(missing: Optional[np.ndarray]) -> tuple[Optional[pa.Buffer], int]:
    """Return (Arrow validity bitmap or None, null count) of the rows ``missing`` marks."""
    if missing is None or not np.any(missing):
        return None, 0
    missing = np.asarray(missing, dtype=bool)
    return pa.py_buffer(np.packbits(~missing, bitorder='little')), int(np.count_nonzero(missing))


def _string_array(
    offsets: np.ndarray, data: Any, missing: Optional[np.ndarray] = None
) -> pa.Array:
    """
    Return the strings ``data[offsets[i]:offsets[i + 1]]`` (int64 offsets (N+1,), UTF-8 bytes).

    A string array, or a large_string one beyond 2 GiB of text (int32 offsets would overflow).
    """
    text_type = pa.large_string()
    if offsets[-1] <= np.iinfo(np.int32).max:
        text_type, offsets = pa.string(), offsets.astype(np.int32)
    validity, nulls = _validity(missing)
    return pa.Array.from_buffers(
        text_type, len(offsets) - 1, [validity, pa.py_buffer(offsets), pa.py_buffer(data)],
        null_count=nulls,
    )


def arrow_strings(texts: Sequence[str]) -> pa.Array:
    """Return an Arrow string array of the texts (str, UTF-8 encoded)."""
    encoded = [text.encode() for text in texts]
    offsets = np.zeros(len(encoded) + 1, dtype=np.int64)
    np.cumsum([len(item) for item in encoded], out=offsets[1:])
    return _string_array(offsets, b''.join(encoded))


@dataclass(frozen=True)
class Layout:
    """
    The columns of one output: value columns (then std columns), gimbal_lock or not, metadata.

    ``with_topic``: whether the ``topic`` column is written (a fleet
    dataset's partition files leave it to the folder name).
    ``description``: what the values are, written as the file metadata.
    ``units``: the unit of each value column ('rad', 'deg' or '' for unitless).
    """

    value_columns: tuple[str, ...]
    gimbal_lock: bool
    description: Mapping[str, Any]
    units: tuple[str, ...] = ()
    with_topic: bool = True

    def column_names(self) -> list[str]:
        """Every column, in order."""
        names = ['topic'] if self.with_topic else []
        names += ['header_stamp', 'receive_time', 'frame_id', *self.value_columns]
        if self.gimbal_lock:
            names.append('gimbal_lock')
        return names

    def parquet_schema(self) -> pa.Schema:
        """Return the Arrow schema of the Parquet files, with the description as metadata."""
        fields = [pa.field('topic', TEXT_TYPE, nullable=False)] if self.with_topic else []
        fields += [
            pa.field('header_stamp', STAMP_TYPE),
            pa.field('receive_time', STAMP_TYPE, nullable=False),
            pa.field('frame_id', TEXT_TYPE, nullable=False),
        ]
        units = self.units or ('',) * len(self.value_columns)
        for name, unit in zip(self.value_columns, units):
            fields.append(pa.field(name, pa.float64(), metadata={'unit': unit} if unit else None))
        if self.gimbal_lock:
            fields.append(pa.field('gimbal_lock', pa.bool_(), nullable=False))
        metadata = dict(self.description)
        metadata.setdefault('version', __version__)
        return pa.schema(fields, metadata={METADATA_KEY: json.dumps(metadata, sort_keys=True)})


@dataclass(frozen=True)
class Block:
    """
    Rows of one or more series, as numpy arrays of one length N.

    ``topics``: series names (object array of str, or one str for every row);
    ``stamped``: whether each row has a header stamp (bool (N,), or one
    bool); ``header_ns``, ``receive_ns``: int64 nanoseconds since the epoch;
    ``frame_ids``: object array of str; ``values``: float64 (N, columns);
    ``gimbal_lock``: bool (N,) or None.
    """

    topics: Any
    stamped: Any
    header_ns: np.ndarray
    receive_ns: np.ndarray
    frame_ids: np.ndarray
    values: np.ndarray
    gimbal_lock: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return len(self.receive_ns)

    def _text_codes(self, column: Any) -> tuple[list[str], np.ndarray]:
        """Return (distinct texts in order of first row, int32 (N,) index of each row's text)."""
        if not isinstance(column, str) and len(column) and (column == column[0]).all():
            column = column[0]  # one text for every row, as usual for a series: no hashing
        if isinstance(column, str):
            return [column], np.zeros(len(self), dtype=np.int32)
        first_seen: dict[str, int] = {}
        indices = np.fromiter(
            (first_seen.setdefault(text, len(first_seen)) for text in column),
            dtype=np.int32,
            count=len(column),
        )
        return list(first_seen), indices

    def text_codes(self) -> tuple[tuple[list[str], np.ndarray], tuple[list[str], np.ndarray]]:
        """(topic, frame_id) as (distinct texts, int32 index of each row's text)."""
        return self._text_codes(self.topics), self._text_codes(self.frame_ids)

    def text_columns(self) -> tuple[pa.DictionaryArray, pa.DictionaryArray]:
        """(topic, frame_id) as dictionary arrays."""
        topics, frames = self.text_codes()
        return _dictionary(*topics), _dictionary(*frames)

    def _stamped_mask(self) -> Optional[np.ndarray]:
        """Return the rows without a header stamp (None when every row has one)."""
        stamped = np.broadcast_to(np.asarray(self.stamped, dtype=bool), (len(self),))
        return None if stamped.all() else ~stamped


def _text_rows(texts: Sequence[str], indices: np.ndarray) -> pa.Array:
    """Return the string array of row texts ``texts[indices]`` (no dictionary)."""
    encoded = [text.encode() for text in texts]
    sizes = np.array([len(item) for item in encoded], dtype=np.int64)
    starts = np.zeros(len(encoded), dtype=np.int64)
    np.cumsum(sizes[:-1], out=starts[1:])
    pool = np.frombuffer(b''.join(encoded), dtype=np.uint8)
    indices = np.asarray(indices, dtype=np.int64)
    lengths = sizes[indices]
    offsets = np.zeros(len(indices) + 1, dtype=np.int64)
    np.cumsum(lengths, out=offsets[1:])
    # byte k of the output is byte k - (row start - text start) of the pool
    shift = np.repeat(offsets[:-1] - starts[indices], lengths)
    return _string_array(offsets, pool[np.arange(offsets[-1], dtype=np.int64) - shift])


def _dictionary(texts: Sequence[str], indices: np.ndarray) -> pa.DictionaryArray:
    """Return the dictionary array of row texts ``texts[indices]``."""
    return pa.DictionaryArray.from_buffers(
        TEXT_TYPE, len(indices), [None, pa.py_buffer(indices)], arrow_strings(texts)
    )


def _stamps(ns: np.ndarray, missing: Optional[np.ndarray]) -> pa.Array:
    return arrow_numbers(np.asarray(ns, dtype=np.int64), STAMP_TYPE, missing)


def parquet_table(block: Block, layout: Layout) -> pa.Table:
    """Return the block as a table of ``layout.parquet_schema()``."""
    schema = layout.parquet_schema()
    topics, frames = block.text_columns()
    columns: list[pa.Array] = [topics] if layout.with_topic else []
    columns += [
        _stamps(block.header_ns, block._stamped_mask()),
        _stamps(block.receive_ns, None),
        frames,
    ]
    values = np.asarray(block.values, dtype=np.float64)
    columns += [arrow_numbers(values[:, index]) for index in range(values.shape[1])]
    if layout.gimbal_lock:
        columns.append(arrow_numbers(np.asarray(block.gimbal_lock, dtype=bool)))
    return pa.Table.from_arrays(columns, schema=schema)


def open_parquet(sink: BinaryIO, layout: Layout) -> pq.ParquetWriter:
    """Start a Parquet writer of ``layout``'s schema on an open binary file (left open by it)."""
    return pq.ParquetWriter(
        sink,
        layout.parquet_schema(),
        compression=PARQUET_COMPRESSION,
        use_dictionary=DICTIONARY_COLUMNS,  # not the floats and stamps: few repeat, trying costs
    )


def read_metadata(schema: pa.Schema) -> dict[str, Any]:
    """Return the description written by ``Layout.parquet_schema`` ({} when there is none)."""
    raw = (schema.metadata or {}).get(METADATA_KEY.encode())
    return json.loads(raw) if raw else {}


def exact_seconds(ns: np.ndarray, missing: Optional[np.ndarray] = None) -> pa.Array:
    """Format integer nanoseconds as exact seconds text, e.g. 1700000000.000000005 (no float)."""
    ns = np.asarray(ns, dtype=np.int64)
    count = len(ns)
    magnitude = np.abs(ns).astype(np.uint64)  # uint64 holds |INT64_MIN|
    whole, fraction = np.divmod(magnitude, np.uint64(NANOSECONDS_PER_SECOND))
    negative = ns < 0
    whole_digits = np.ones(count, dtype=np.int64)
    for power in range(1, WHOLE_DIGITS):
        whole_digits += whole >= np.uint64(10**power)
    widths = negative + whole_digits + 1 + FRACTION_DIGITS
    if missing is not None:
        widths[np.asarray(missing, dtype=bool)] = 0  # a null is no text
    # Every row right-aligned in a matrix of characters as wide as the widest, the padding then
    # dropped; when every row is as wide (the usual case) the matrix is the text itself.
    shown = widths[widths > 0]
    uniform = shown.size == 0 or bool(np.all(shown == shown[0]))
    width = int(shown[0]) if shown.size and uniform else SECONDS_WIDTH
    text = np.empty((count, width), dtype=np.uint8)
    point = width - FRACTION_DIGITS - 1
    _digits(text, fraction, width, FRACTION_DIGITS)
    if point >= 0:
        text[:, point] = ord('.')
    places = min(point, WHOLE_DIGITS)  # the sign, if any, lies beyond these
    high, low = np.divmod(whole, np.uint64(10**HALF_DIGITS))
    _digits(text, low, point, min(places, HALF_DIGITS))
    _digits(text, high, point - HALF_DIGITS, places - HALF_DIGITS)
    starts = width - widths
    rows = np.flatnonzero(negative & (widths > 0))
    text[rows, starts[rows]] = ord('-')
    if uniform:
        kept = text[widths > 0] if shown.size < count else text
    else:
        kept = text[np.arange(width) >= starts[:, None]]
    offsets = np.zeros(count + 1, dtype=np.int64)
    np.cumsum(widths, out=offsets[1:])
    return _string_array(offsets, kept, missing)


def _digits(text: np.ndarray, values: np.ndarray, stop: int, places: int) -> None:
    """Write ``values`` (each below 10**places) as ``places`` ASCII digits ending at ``stop``."""
    if places <= 0:
        return
    rest = values.astype(np.uint32)  # below 10**9: uint32 divides faster than uint64
    ten = np.uint32(10)
    for column in range(stop - 1, stop - 1 - places, -1):
        quotient = rest // ten
        text[:, column] = rest - quotient * ten + np.uint32(ord('0'))
        rest = quotient


def csv_header(layout: Layout) -> bytes:
    """Return the CSV header row (column names are plain words: never quoted)."""
    return (','.join(layout.column_names()) + '\n').encode()


def _csv_table(block: Block, layout: Layout) -> tuple[pa.Table, Optional[np.ndarray]]:
    """Return the block as CSV-ready columns, and the rows that need quoted text (None: none)."""
    codes = block.text_codes()
    topics, frames = (_text_rows(*code) for code in codes)
    quoted = None
    for texts, indices in codes:
        special = np.array([CSV_SPECIAL.search(text) is not None for text in texts], dtype=bool)
        if special.any():
            rows = special[indices]
            quoted = rows if quoted is None else quoted | rows
    columns: dict[str, pa.Array] = {}
    if layout.with_topic:
        columns['topic'] = topics
    columns['header_stamp'] = exact_seconds(block.header_ns, block._stamped_mask())
    columns['receive_time'] = exact_seconds(block.receive_ns)
    columns['frame_id'] = frames
    values = np.asarray(block.values, dtype=np.float64)
    for index, name in enumerate(layout.value_columns):
        columns[name] = arrow_numbers(values[:, index])
    if layout.gimbal_lock:
        columns['gimbal_lock'] = arrow_numbers(np.asarray(block.gimbal_lock, dtype=np.int8))
    return pa.Table.from_arrays(list(columns.values()), names=list(columns)), quoted


def _runs(flags: np.ndarray) -> Sequence[tuple[int, int, bool]]:
    """(start, stop, flag) of the runs of equal flags."""
    edges = np.flatnonzero(np.diff(flags.astype(np.int8))) + 1
    starts = np.concatenate(([0], edges))
    stops = np.concatenate((edges, [len(flags)]))
    return [(int(a), int(b), bool(flags[a])) for a, b in zip(starts, stops)]


_PLAIN = pa_csv.WriteOptions(include_header=False, quoting_style='none')
_QUOTED = pa_csv.WriteOptions(include_header=False, quoting_style='needed')


def write_csv_rows(sink: BinaryIO, block: Block, layout: Layout) -> None:
    """Write the block's rows (no header) as CSV text to an open binary file."""
    if len(block) == 0:
        return
    table, quoted = _csv_table(block, layout)
    if quoted is None:
        pa_csv.write_csv(table, sink, _PLAIN)
        return
    for start, stop, needs_quotes in _runs(quoted):
        pa_csv.write_csv(
            table.slice(start, stop - start), sink, _QUOTED if needs_quotes else _PLAIN
        )
