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
The Arrow tables of the bag and fleet tools (rotation_converter.files.tables), numpy 1.26 and 2.x.

No rosbags needed: the Makefile runs this file in .venv-np126 too.  Stamps
must be exact (int64 nanoseconds in Parquet, ``sec.nnnnnnnnn`` text in CSV),
floats must read back as the same doubles, text fields quoted only when
needed.
"""

import csv
import io
import subprocess
import sys

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from rotation_converter import __version__
from rotation_converter.files.tables import (
    arrow_numbers,
    arrow_strings,
    Block,
    csv_header,
    exact_seconds,
    Layout,
    open_parquet,
    parquet_table,
    read_metadata,
    write_csv_rows,
)

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

INT64_MAX = np.iinfo(np.int64).max
INT64_MIN = np.iinfo(np.int64).min
LAYOUT = Layout(('roll', 'pitch', 'yaw'), True, {'axes': 'sxyz'}, ('rad', 'rad', 'rad'))


def _block(count=1000, seed=1):
    rng = np.random.default_rng(seed)
    values = rng.normal(scale=3.0, size=(count, 3)) * 10.0 ** rng.integers(-12, 12, (count, 3))
    values[0] = [0.0, -0.0, np.nan]
    values[1] = [np.inf, -np.inf, 5e-324]
    values[2] = [1e16, 1e-5, 2.5e-7]
    header = rng.integers(0, INT64_MAX, count, dtype=np.int64)
    header[:3] = [0, 1, INT64_MAX]
    frames = np.array(['base', 'map,odom', 'say "hi"', 'line\nbreak'] * (count // 4), dtype=object)
    return Block(
        np.array(['/imu', '/odom'] * (count // 2), dtype=object),
        np.arange(count) % 5 != 0,
        header,
        np.sort(rng.integers(0, INT64_MAX, count, dtype=np.int64)),
        frames,
        values,
        rng.integers(0, 2, count).astype(bool),
    )


def test_exact_seconds_text():
    ns = np.array([0, 5, 1_700_000_000_000_000_005, -1, -1_500_000_000, INT64_MAX], dtype=np.int64)
    assert exact_seconds(ns).to_pylist() == [
        '0.000000000',
        '0.000000005',
        '1700000000.000000005',
        '-0.000000001',
        '-1.500000000',
        '9223372036.854775807',
    ]
    assert exact_seconds(ns[:2], np.array([True, False])).to_pylist() == [None, '0.000000005']


def _seconds_text(ns):
    magnitude = abs(ns)
    return f'{"-" if ns < 0 else ""}{magnitude // 10**9}.{magnitude % 10**9:09d}'


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(st.integers(INT64_MIN, INT64_MAX), st.booleans()), max_size=40),
    st.sampled_from([1, 10**9, 10**13, 10**18]),
)
def test_exact_seconds_is_the_text_of_every_int64(rows, scale):
    # coarse scales give many rows of one width, the usual case
    coarse = [abs(value) // scale * scale for value, _ in rows]  # toward zero: stays in int64
    ns = np.array([-c if v < 0 else c for c, (v, _) in zip(coarse, rows)], dtype=np.int64)
    missing = np.array([gone for _, gone in rows], dtype=bool)
    assert exact_seconds(ns).to_pylist() == [_seconds_text(v) for v in ns.tolist()]
    assert exact_seconds(ns, missing).to_pylist() == [
        None if gone else _seconds_text(v) for v, gone in zip(ns.tolist(), missing)
    ]


def test_csv_reads_back_exactly():
    block = _block()
    sink = io.BytesIO()
    sink.write(csv_header(LAYOUT))
    write_csv_rows(sink, block, LAYOUT)
    text = sink.getvalue().decode()
    rows = list(csv.reader(io.StringIO(text, newline='')))
    assert rows[0] == LAYOUT.column_names()
    rows = rows[1:]
    assert len(rows) == len(block)
    stamped = np.asarray(block.stamped)
    for i, row in enumerate(rows):
        topic, header, receive, frame, *values, locked = row
        assert topic == block.topics[i] and frame == block.frame_ids[i]
        assert header == (
            '' if not stamped[i] else exact_seconds(block.header_ns[i:i + 1])[0].as_py()
        )
        whole, fraction = receive.split('.')
        assert int(whole) * 10**9 + int(fraction) == block.receive_ns[i] and len(fraction) == 9
        got = np.array([float(v) for v in values])
        np.testing.assert_array_equal(got, block.values[i])
        assert np.array_equal(np.signbit(got), np.signbit(block.values[i]))
        assert locked == str(int(block.gimbal_lock[i]))
    lines = text.splitlines()
    assert lines[1].startswith('/imu,,') and ',base,0,-0,nan,' in lines[1]
    assert lines[2].startswith('"/odom","0.000000001",')  # its frame id has a comma: quoted


def test_parquet_types_values_and_metadata():
    block = _block()
    sink = io.BytesIO()
    writer = open_parquet(sink, LAYOUT)
    writer.write_table(parquet_table(block, LAYOUT))
    writer.close()
    table = pq.read_table(io.BytesIO(sink.getvalue()))
    schema = table.schema
    assert schema.field('topic').type == pa.dictionary(pa.int32(), pa.string())
    assert schema.field('frame_id').type == pa.dictionary(pa.int32(), pa.string())
    assert schema.field('header_stamp').type == pa.timestamp('ns', tz='UTC')
    assert schema.field('gimbal_lock').type == pa.bool_()
    assert schema.field('yaw').metadata == {b'unit': b'rad'}
    assert read_metadata(schema) == {'axes': 'sxyz', 'version': __version__}
    header = table.column('header_stamp').cast(pa.int64()).to_pylist()
    stamped = np.asarray(block.stamped)
    assert header == [int(v) if s else None for v, s in zip(block.header_ns, stamped)]
    assert table.column('receive_time').cast(pa.int64()).to_pylist() == block.receive_ns.tolist()
    for index, name in enumerate(LAYOUT.value_columns):
        np.testing.assert_array_equal(table.column(name).to_numpy(), block.values[:, index])
    assert table.column('frame_id').to_pylist() == list(block.frame_ids)
    assert table.column('gimbal_lock').to_pylist() == block.gimbal_lock.tolist()


@pytest.mark.parametrize(
    'values, arrow_type',
    [
        (np.array([1.5, np.nan, -0.0, np.inf]), None),
        (np.arange(8, dtype=np.float64).reshape(2, 4)[:, 1], None),  # strided: copied
        (np.array([0, -5, 2**62], dtype=np.int64), pa.timestamp('ns', tz='UTC')),
        (np.array([2**64 - 1, 0], dtype=np.uint64), None),
        (np.array([True, False, True] * 5), None),
        (np.array([1, 0, 1], dtype=np.int8), None),
    ],
)
def test_arrow_numbers_equal_what_pyarrow_builds(values, arrow_type):
    missing = np.zeros(len(values), dtype=bool)
    missing[-1] = True
    for mask in (None, missing):
        built = arrow_numbers(values, arrow_type, mask)
        expected = pa.array(values, type=arrow_type, mask=mask)
        assert built.type == expected.type
        assert built.null_count == expected.null_count
        if pa.types.is_timestamp(built.type):
            built, expected = built.cast(pa.int64()), expected.cast(pa.int64())
        assert repr(built.to_pylist()) == repr(expected.to_pylist())  # NaN, -0.0 included


def test_arrow_numbers_refuse_a_buffer_of_another_width():
    with pytest.raises(ValueError, match='int32 values cannot be the buffer of an Arrow double'):
        arrow_numbers(np.zeros(3, dtype=np.int32), pa.float64())
    with pytest.raises(ValueError, match=r'1-D array, not one of shape \(2, 2\)'):
        arrow_numbers(np.zeros((2, 2)))


def test_arrow_strings_equal_what_pyarrow_builds():
    texts = ['', 'base_link', 'é, "quoted"\n', '\u4e16\u754c', 'x' * 1000]
    assert arrow_strings(texts).equals(pa.array(texts, type=pa.string()))
    assert arrow_strings([]).equals(pa.array([], type=pa.string()))


WRITE_BOTH_TABLES = """
import io, sys
import numpy as np
from rotation_converter.files.tables import (
    Block, csv_header, Layout, open_parquet, parquet_table, write_csv_rows)
layout = Layout(('roll', 'pitch', 'yaw'), True, {'axes': 'sxyz'}, ('rad',) * 3)
block = Block(np.array(['/a', '/b,c'], dtype=object), np.array([True, False]),
              np.array([-1, 2], dtype=np.int64), np.array([1, 2], dtype=np.int64),
              np.array(['f', 'g"'], dtype=object), np.ones((2, 3)), np.array([False, True]))
writer = open_parquet(io.BytesIO(), layout)
writer.write_table(parquet_table(block, layout))
writer.close()
write_csv_rows(io.BytesIO(), block, layout)
print(sorted(name for name in sys.modules if name.split('.')[0] == 'pandas'))
"""


def test_writing_tables_does_not_import_pandas():
    """Tables never make pyarrow import pandas (pa.array and pa.scalar do: 0.8 s a process)."""
    result = subprocess.run(
        [sys.executable, '-c', WRITE_BOTH_TABLES], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'
