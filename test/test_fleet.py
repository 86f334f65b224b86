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
The fleet command on a generated fleet in mixed storages (sqlite3, mcap, ROS 1), one corrupt.

The dataset must hold, for every readable bag, exactly the rows of the bag
command's --parquet (and --csv) output; the corrupt bag fails alone with
its reason; reruns skip what is complete and redo what changed.
"""

import os
from pathlib import Path

from bag_helpers import one_line_error
from fleet_helpers import (
    assert_tables_equal,
    bag_parquet,
    CORRUPT_BAG,
    dataset_files,
    FLEET_BAGS,
    hidden_files,
    make_fleet,
    plain,
    read_hive,
    rows_of,
    run_cli,
)
import pyarrow.dataset as ds
import pytest
from rotation_converter.bag import Options
from rotation_converter.fleet import convert_fleet, escape, FleetOptions, read_dataset, unescape

TOPICS = ('/imu', '/pose', '/tf')


@pytest.fixture(scope='module')
def fleet(tmp_path_factory):
    return make_fleet(tmp_path_factory.mktemp('fleet'))


@pytest.fixture(scope='module')
def converted(fleet, tmp_path_factory):
    """One fleet run (2 local workers) and its result."""
    out = tmp_path_factory.mktemp('dataset') / 'ds'
    result = run_cli('fleet', fleet, '--out', out, '--jobs', 2)
    return out, result


def test_corrupt_bag_fails_alone_and_exit_status_is_1(converted):
    out, result = converted
    assert result.returncode == 1, result.stderr
    failed = [line for line in result.stdout.splitlines() if line.startswith('failed: ')]
    assert len(failed) == 1 and CORRUPT_BAG in failed[0], result.stdout
    assert 'bag' in failed[0].split(': ', 2)[2]  # the reason, e.g. "not a readable bag (...)"
    assert f'{len(FLEET_BAGS) + 1} bags' in result.stdout and '4 converted' in result.stdout
    assert 'Traceback' not in result.stderr
    assert not (out / '_manifest' / f'{escape(CORRUPT_BAG)}.json').exists()
    assert not any(f'bag={escape(CORRUPT_BAG)}' in p for p in dataset_files(out))
    assert hidden_files(out) == []


def test_layout_is_hive_with_reversible_names(converted):
    out, _result = converted
    parts = [p for p in dataset_files(out) if not p.startswith('_manifest/')]
    assert parts and all(len(p.split('/')) == 3 for p in parts)
    found = set()
    for part in parts:
        topic, bag, name = part.split('/')
        assert topic.startswith('topic=') and bag.startswith('bag=') and name == 'part-0.parquet'
        found.add((unescape(topic[len('topic='):]), unescape(bag[len('bag='):])))
    expected = {('/imu', name) for name in FLEET_BAGS}
    expected |= {(t, n) for n, s in FLEET_BAGS.items() if s != 'ros1' for t in ('/pose', '/tf')}
    assert found == expected
    assert escape('fleet/robot2/drive=2 50%') == 'fleet%2Frobot2%2Fdrive%3D2%2050%25'


def test_values_equal_the_bag_command(converted, fleet, tmp_path):
    out, _result = converted
    dataset = read_hive(out)
    assert set(dataset.column('bag').to_pylist()) == set(FLEET_BAGS)
    for index, name in enumerate(FLEET_BAGS):
        reference = bag_parquet(fleet.parent / name, tmp_path / f'{index}.parquet')
        mine = rows_of(dataset, bag=name)
        for topic in set(reference.column('topic').to_pylist()):
            expected = rows_of(reference, topic=topic)
            got = rows_of(mine, topic=topic)
            assert expected.num_rows > 0
            assert_tables_equal(got.select(expected.schema.names), expected)
        assert mine.num_rows == reference.num_rows


def test_every_reader_sees_one_table(converted):
    out, _result = converted
    total = read_hive(out).num_rows
    bags = set(FLEET_BAGS)

    import dask.dataframe as dd
    import duckdb
    import pandas
    import polars

    frame = pandas.read_parquet(out)
    assert len(frame) == total and set(frame['bag']) == bags
    assert str(frame['header_stamp'].dtype) == 'datetime64[ns, UTC]'
    lazy = polars.scan_parquet(f'{out}/**/*.parquet', hive_partitioning=True)
    assert lazy.select(polars.len()).collect().item() == total
    assert set(lazy.select('bag').unique().collect()['bag']) == bags
    rows = duckdb.sql(
        f"SELECT bag, count(*) FROM read_parquet('{out}/**/*.parquet', hive_partitioning = true) "
        'GROUP BY bag'
    ).fetchall()
    assert {bag for bag, _count in rows} == bags and sum(c for _b, c in rows) == total
    computed = dd.read_parquet(str(out)).compute()
    assert len(computed) == total and set(computed['bag'].astype(str)) == bags
    api = read_dataset(out)
    assert isinstance(api, pandas.DataFrame) and len(api) == total
    assert set(api['topic']) == set(TOPICS)


def test_file_metadata_says_what_the_values_are(converted):
    out, _result = converted
    from rotation_converter.files.tables import read_metadata

    dataset = ds.dataset(str(out), partitioning='hive')
    one = dataset.files[0]
    import pyarrow.parquet as pq

    schema = pq.read_schema(one)
    meta = read_metadata(schema)
    assert meta['axes'] == 'sxyz' and meta['units'] == 'radians' and meta['version']
    assert schema.field('roll').metadata == {b'unit': b'rad'}
    assert (
        str(schema.field('frame_id').type) == 'dictionary<values=string, indices=int32, ordered=0>'
    )


def test_rerun_skips_complete_bags_and_redoes_changed_ones(fleet, tmp_path):
    out = tmp_path / 'ds'
    first = run_cli('fleet', fleet, '--out', out, '--jobs', 1)
    assert first.returncode == 1
    before = dataset_files(out)
    stats = {p: (out / p).stat().st_mtime_ns for p in before}
    again = run_cli('fleet', fleet, '--out', out, '--jobs', 1)
    assert again.returncode == 1 and '0 converted' in again.stdout, again.stdout
    assert '4 already complete' in again.stdout
    assert dataset_files(out) == before
    assert {p: (out / p).stat().st_mtime_ns for p in before} == stats  # not rewritten
    # A bag that changed is converted again, and only that one.
    bag = fleet.parent / 'fleet/robot1/drive.bag'
    os.utime(bag, ns=(bag.stat().st_atime_ns, bag.stat().st_mtime_ns + 10**9))
    changed = run_cli('fleet', fleet, '--out', out, '--jobs', 1)
    assert '1 converted' in changed.stdout and '3 already complete' in changed.stdout
    after = dataset_files(out)
    record = f'_manifest/{escape("fleet/robot1/drive.bag")}.json'
    assert after[record] != before[record]  # the new mtime_ns
    assert {p: h for p, h in after.items() if p != record} == {
        p: h for p, h in before.items() if p != record
    }
    # --force converts everything again: the same dataset.
    forced = run_cli('fleet', fleet, '--out', out, '--jobs', 1, '--force')
    assert '4 converted' in forced.stdout and '0 already complete' in forced.stdout
    assert dataset_files(out) == after
    # Other options: every bag again, and the old partitions of a topic no longer chosen go.
    degrees = run_cli('fleet', fleet, '--out', out, '--jobs', 1, '--degrees', '--topics', '/imu')
    assert degrees.returncode == 1
    assert '4 converted' in degrees.stdout, degrees.stdout
    table = read_hive(out)
    assert set(table.column('topic').to_pylist()) == {'/imu'}
    assert max(abs(v) for v in table.column('yaw').to_pylist() if v == v) > 3.2  # degrees


def test_csv_format_rows_are_the_bag_commands(converted, fleet, tmp_path):
    out = tmp_path / 'csv'
    result = run_cli('fleet', fleet, '--out', out, '--format', 'csv', '--jobs', 2)
    assert result.returncode == 1
    name = 'fleet/robot2/drive=2 50%'
    reference = tmp_path / 'ref.csv'
    assert run_cli('bag', fleet.parent / name, '--csv', reference, '--quiet').returncode == 0
    lines = reference.read_text().splitlines()
    for topic in TOPICS:
        part = out / f'topic={escape(topic)}' / f'bag={escape(name)}' / 'part-0.csv'
        got = part.read_text().splitlines()
        assert got[0] == lines[0].replace('topic,', '', 1)
        plain_prefix, quoted_prefix = f'{topic},', f'"{topic}",'
        expected = [
            line[len(plain_prefix):]
            if line.startswith(plain_prefix)
            else line[len(quoted_prefix):]
            for line in lines[1:]
            if line.startswith((plain_prefix, quoted_prefix))
        ]
        assert expected and got[1:] == expected
    assert any('"map,odom"' in line for line in lines)  # quoted rows were compared too
    frame = read_dataset(out, as_arrow=True)
    assert frame.num_rows == read_hive(converted[0]).num_rows
    assert frame.schema.field('header_stamp').type == 'string'  # exact text, as written


def test_python_api(fleet, tmp_path):
    summary = convert_fleet(
        [fleet / 'robot1'],
        tmp_path / 'api',
        FleetOptions(Options(to='quaternion'), topics=('/imu',)),
        jobs=1,
    )
    assert [bag.status for bag in summary.bags] == ['converted', 'converted']
    assert [bag.name for bag in summary.bags] == ['robot1/drive.bag', 'robot1/drive_sqlite']
    assert summary.failed == [] and summary.messages > 0 and summary.peak_worker_rss > 0
    table = plain(read_dataset(tmp_path / 'api', as_arrow=True))
    assert {'qx', 'qy', 'qz', 'qw', 'topic', 'bag'} <= set(table.column_names)
    assert 'gimbal_lock' not in table.column_names
    again = convert_fleet([fleet / 'robot1'], tmp_path / 'api', Options(to='quaternion'), jobs=1)
    assert [bag.status for bag in again.bags] == ['converted', 'converted']  # topics differ now


def test_usage_errors_exit_2_withone_line_error(fleet, tmp_path):
    out = tmp_path / 'ds'
    one_line_error(run_cli('fleet', tmp_path / 'missing', '--out', out), 'missing', 'no such file')
    one_line_error(run_cli('fleet', fleet, '--out', out, '--jobs', 0), '--jobs')
    one_line_error(
        run_cli('fleet', fleet, '--out', out, '--jobs', 2, '--cluster', 'tcp://x:1'), 'not both'
    )
    one_line_error(run_cli('fleet', fleet, '--out', out, '--axes', 'abc'), '--axes')
    one_line_error(
        run_cli('fleet', fleet, '--out', out, '--cluster', 'tcp://127.0.0.1:9'),
        '--cluster tcp://127.0.0.1:9',
        'cannot reach the scheduler',
    )
    one_line_error(run_cli('fleet', fleet, '--out', out, '--format', 'xml'), '--format')
    one_line_error(run_cli('fleet', fleet, '--out', out, '--field', 'nocolon'), '--field')
    empty = tmp_path / 'empty'
    empty.mkdir()
    one_line_error(run_cli('fleet', empty, '--out', out), 'holds no bag')
    one_line_error(run_cli('fleet', fleet, fleet / 'robot1', '--out', out), 'give each bag once')
    (tmp_path / 'a').mkdir()
    (tmp_path / 'b').mkdir()
    os.symlink(fleet / 'robot1' / 'drive.bag', tmp_path / 'a' / 'x.bag')
    os.symlink(fleet / 'robot2' / 'drive_mcap', tmp_path / 'b' / 'x.bag')
    one_line_error(
        run_cli('fleet', tmp_path / 'a' / 'x.bag', tmp_path / 'b' / 'x.bag', '--out', out),
        'same name',
    )
    a_file = tmp_path / 'file'
    a_file.write_text('x')
    one_line_error(run_cli('fleet', fleet, '--out', a_file), 'is a file')
    other = tmp_path / 'other'
    other.mkdir()
    (other / 'notes.txt').write_text('mine')
    one_line_error(run_cli('fleet', fleet, '--out', other), 'other files than a fleet dataset')
    inside = fleet / 'robot1' / 'drive_sqlite' / 'ds'
    one_line_error(run_cli('fleet', fleet / 'robot1', '--out', inside), 'inside the bag folder')
    assert not inside.exists() and not out.exists()
    assert (other / 'notes.txt').read_text() == 'mine' and sorted(os.listdir(other)) == [
        'notes.txt'
    ]
    assert Path(a_file).read_text() == 'x'
