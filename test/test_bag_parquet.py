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

"""``bag --parquet FILE``: the CSV's rows, typed; atomic; refused where it would hurt an input."""

import hashlib

from bag_helpers import one_line_error, quat, read_csv, run_bag, write_bag
from fleet_helpers import ros2_messages
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from rotation_converter.bag import read_orientations
from rotation_converter.files.tables import read_metadata


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    messages = ros2_messages(60, seed=5)
    # An unstamped type: header_stamp missing (null in Parquet, empty in CSV).
    for i in range(5):
        messages.append(
            ('/q', 'geometry_msgs/msg/Quaternion', 10**18 + i, quat((0.0, 0.0, 0.0, 1.0)))
        )
    messages.sort(key=lambda item: item[2])
    return write_bag(tmp_path_factory.mktemp('bags') / 'parquet_bag', 'sqlite3', messages)


def _ns(text):
    if text == '':
        return None
    sign = -1 if text.startswith('-') else 1
    whole, fraction = text.lstrip('-').split('.')
    return sign * (int(whole) * 10**9 + int(fraction))


def test_parquet_holds_the_csv_rows_typed(bag, tmp_path):
    result = run_bag(
        bag, '--parquet', tmp_path / 'o.parquet', '--csv', tmp_path / 'o.csv', '--covariance'
    )
    assert result.returncode == 0, result.stderr
    assert 'o.parquet (' in result.stdout and 'rows)' in result.stdout
    table = pq.read_table(tmp_path / 'o.parquet')
    rows = read_csv(tmp_path / 'o.csv')
    assert table.num_rows == len(rows) > 0
    assert table.column_names == list(rows[0])
    assert table.schema.field('topic').type == pa.dictionary(pa.int32(), pa.string())
    assert table.schema.field('receive_time').type == pa.timestamp('ns', tz='UTC')
    meta = read_metadata(table.schema)
    assert meta['axes'] == 'sxyz' and meta['units'] == 'radians'
    assert meta['covariance_interpretation'] == 'fixed_axes' and meta['representation'] == 'euler'
    data = table.to_pydict()
    header_ns = table.column('header_stamp').cast(pa.int64()).to_pylist()
    receive_ns = table.column('receive_time').cast(pa.int64()).to_pylist()
    for i, row in enumerate(rows):
        assert data['topic'][i] == row['topic'] and data['frame_id'][i] == row['frame_id']
        assert header_ns[i] == _ns(row['header_stamp'])
        assert receive_ns[i] == _ns(row['receive_time'])
        for name in ('roll', 'pitch', 'yaw', 'roll_std', 'pitch_std', 'yaw_std'):
            np.testing.assert_array_equal(data[name][i], float(row[name]))
        assert int(data['gimbal_lock'][i]) == int(row['gimbal_lock'])
    assert {r['topic'] for r in rows if r['header_stamp'] == ''} == {'/q'}


def test_parquet_values_equal_the_python_api(bag, tmp_path):
    assert run_bag(bag, '--parquet', tmp_path / 'o.parquet', '--degrees').returncode == 0
    table = pq.read_table(tmp_path / 'o.parquet')
    assert read_metadata(table.schema)['units'] == 'degrees'
    topics = np.array(table.column('topic').to_pylist(), dtype=object)
    for key, series in read_orientations(bag, degrees=True).items():
        mine = table.filter(pa.array(topics == series.topic))
        values = np.column_stack([mine.column(c).to_numpy() for c in series.columns])
        np.testing.assert_array_equal(values, series.values)
        assert (
            mine.column('receive_time').cast(pa.int64()).to_pylist() == series.receive_ns.tolist()
        )


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_parquet_is_refused_over_an_input_and_another_output(bag, tmp_path):
    db3 = next(bag.glob('*.db3'))
    before = _sha(db3)
    one_line_error(run_bag(bag, '--parquet', db3), '--parquet', 'refusing')
    one_line_error(run_bag(bag, '--parquet', bag / 'metadata.yaml'), '--parquet', 'inside')
    same = tmp_path / 'x'
    one_line_error(run_bag(bag, '--parquet', same, '--csv', same), 'same file')
    assert _sha(db3) == before and not same.exists()


def test_parquet_left_out_when_another_output_fails(bag, tmp_path):
    result = run_bag(bag, '--parquet', tmp_path / 'o.parquet', '--csv', tmp_path / 'no' / 'o.csv')
    one_line_error(result, 'o.csv')
    assert list(tmp_path.iterdir()) == []
