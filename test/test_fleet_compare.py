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

"""``fleet --compare``: one comparison row per bag beside the dataset, read in one query."""

import json
from pathlib import Path
import subprocess
import sys

from bag_helpers import one_line_error
from conftest import REPO_ROOT
from fleet_helpers import run_cli
import numpy as np
import pandas
import pytest

TOOL = Path(REPO_ROOT) / 'tools' / 'mounted_imu_bag.py'


def make_bag(path, *options):
    result = subprocess.run(
        [sys.executable, str(TOOL), str(path), '--seconds', '20', *options],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr


@pytest.fixture(scope='module')
def fleet(tmp_path_factory):
    root = tmp_path_factory.mktemp('compare_fleet')
    make_bag(root / 'fleet' / 'robot1', '--drift', '0')  # mounted Rz(-90) Rx(180)
    make_bag(root / 'fleet' / 'robot2', '--mount', '0', '0', '0', '--drift', '2')
    make_bag(root / 'fleet' / 'robot3', '--mount', '0', '0', '3', '--drift', '0')
    # a bag without the reference topic: its row says why it has no numbers
    imu_only = Path(REPO_ROOT) / 'tools' / 'synthetic_imu_bag.py'
    made = subprocess.run(
        [sys.executable, str(imu_only), str(root / 'other' / 'imu_only'), '--seconds', '5'],
        capture_output=True,
        text=True,
    )
    assert made.returncode == 0, made.stderr
    return root


def run_fleet(fleet, out, *extra):
    return run_cli(
        'fleet', fleet / 'fleet', '--out', out, '--jobs', '2', '--degrees', *extra
    )


def test_one_row_per_bag_answers_which_imu_is_mounted_wrong(fleet, tmp_path):
    out = tmp_path / 'orientations'
    result = run_fleet(
        fleet, out, '--compare', '/odom', '/imu', '--interpolate', '--max-gap', '0.05'
    )
    assert result.returncode == 0, result.stderr
    assert f'Comparisons: 3 rows in {out}_compare.' in result.stdout
    rows = pandas.read_parquet(f'{out}_compare').sort_values('bag').reset_index(drop=True)
    assert list(rows['bag'].astype(str)) == ['fleet/robot1', 'fleet/robot2', 'fleet/robot3']
    assert rows['problem'].isna().all()
    assert (rows['unit'] == 'deg').all() and (rows['axes'] == 'sxyz').all()
    assert (rows['reference'] == '/odom').all() and (rows['estimate'] == '/imu').all()
    robot1, robot2, robot3 = (rows.iloc[i] for i in range(3))
    assert abs(abs(robot1['offset_roll']) - 180.0) < 0.01
    assert abs(robot1['offset_yaw'] + 90.0) < 0.01
    assert abs(robot3['offset_yaw'] - 3.0) < 0.01 and abs(robot3['offset_roll']) < 0.01
    assert abs(robot2['drift_yaw'] - 2.0) < 0.04
    # 200 Hz for 20 s, but the 7 IMU stamps after the odometry's last (19.967 s) are outside
    assert robot1['pairs'] == robot3['pairs'] == 20 * 200 - 7
    assert np.isclose(robot1['offset_spread'], robot1['residual_angle_rmse'])
    # the dataset itself is only orientations: a glob over it does not meet the comparison rows
    import duckdb

    wrong = duckdb.sql(
        f"SELECT bag FROM read_parquet('{out}_compare/*/*.parquet', hive_partitioning = true) "
        'WHERE offset_angle > 1 ORDER BY bag'
    ).fetchall()
    assert wrong == [('fleet/robot1',), ('fleet/robot3',)]  # robot2 is mounted right, drifts
    topics = duckdb.sql(
        f"SELECT DISTINCT topic FROM read_parquet('{out}/**/*.parquet', hive_partitioning = true)"
    ).fetchall()
    assert sorted(topics) == [('/imu',), ('/odom',)]


def test_rows_follow_the_bags_through_reruns(fleet, tmp_path):
    out = tmp_path / 'orientations'
    compare = ('--compare', '/odom', '/imu')
    assert run_fleet(fleet, out, *compare).returncode == 0
    first = {p: p.read_bytes() for p in Path(f'{out}_compare').rglob('*.parquet')}
    again = run_fleet(fleet, out, *compare)
    assert '0 converted' in again.stdout and '3 already complete' in again.stdout
    assert {p: p.read_bytes() for p in Path(f'{out}_compare').rglob('*.parquet')} == first
    # without --compare the bags are converted again, and their rows go
    plain = run_fleet(fleet, out)
    assert plain.returncode == 0 and '3 converted' in plain.stdout
    assert list(Path(f'{out}_compare').rglob('*.parquet')) == []
    record = json.loads(next((out / '_manifest').glob('*robot1.json')).read_text())
    assert 'compare' not in record['options']


def test_a_bag_without_a_source_gets_a_row_with_its_problem(fleet, tmp_path):
    out = tmp_path / 'orientations'
    result = run_cli(
        'fleet', fleet / 'other', '--out', out, '--compare', '/odom', '/imu', '--jobs', '1'
    )
    assert result.returncode == 0, result.stderr
    assert '1 with a problem' in result.stdout
    rows = pandas.read_parquet(f'{out}_compare')
    assert len(rows) == 1 and np.isnan(rows['pairs'].iloc[0])
    assert "--reference /odom: no topic '/odom' in the bag" in rows['problem'].iloc[0]


def test_bad_compare_options_are_one_line(fleet, tmp_path):
    out = tmp_path / 'orientations'
    one_line_error(
        run_fleet(fleet, out, '--compare', '/odom', '/imu', '--max-gap', '-1'), '--max-gap'
    )
    taken = Path(f'{out}_compare')
    taken.mkdir()
    (taken / 'notes.txt').write_text('mine')
    one_line_error(
        run_fleet(fleet, out, '--compare', '/odom', '/imu'), 'holds other files', 'notes.txt'
    )
    assert not out.exists()
