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
The fleet command on the real recordings of ../shared/realbags/ (skipped when absent).

Given as one folder, every readable bag converts, the two talker bags (no
orientation) convert to no partition, and the gazebo_tutorials folder fails
alone with its reason: its metadata.yaml names a .db3 file that is not there
(see that folder's README), so it is also given as its .db3 file, which reads.
Every bag's rows equal the bag command's --parquet output.
"""

from bag_helpers import REALBAGS
from fleet_helpers import assert_tables_equal, bag_parquet, read_hive, rows_of, run_cli
import pytest

GAZEBO_DB3 = REALBAGS / 'gazebo_tutorials' / 'my_bag.db3'

pytestmark = pytest.mark.skipif(
    not REALBAGS.is_dir(),
    reason=f'no real bags at {REALBAGS} (shared/ beside the checkout; a plain clone has none)',
)

CONVERTED = {
    'realbags/robot_localization/test1.bag',
    'realbags/robot_localization/test2.bag',
    'realbags/walker_bot/bag_list',
    'realbags/roomba/rosbag_recording',
    'realbags/rosbag2/talker_mcap',
    'realbags/rosbag2/talker_sqlite3',
    'my_bag.db3',
}
NO_ORIENTATION = {'realbags/rosbag2/talker_mcap', 'realbags/rosbag2/talker_sqlite3'}


def test_real_fleet(tmp_path):
    out = tmp_path / 'ds'
    result = run_cli('fleet', REALBAGS, GAZEBO_DB3, '--out', out, '--jobs', 2, '--covariance')
    assert result.returncode == 1, result.stderr
    failed = [line for line in result.stdout.splitlines() if line.startswith('failed: ')]
    assert len(failed) == 1 and 'realbags/gazebo_tutorials ' in failed[0], result.stdout
    assert 'rosbag2_2024_11_24-17_59_42_0.db3' in failed[0]  # the file its metadata names
    assert f'{len(CONVERTED)} converted' in result.stdout
    dataset = read_hive(out)
    assert set(dataset.column('bag').to_pylist()) == CONVERTED - NO_ORIENTATION
    for index, name in enumerate(sorted(CONVERTED - NO_ORIENTATION)):
        path = GAZEBO_DB3 if name == 'my_bag.db3' else REALBAGS.parent / name
        reference = bag_parquet(path, tmp_path / f'{index}.parquet', '--covariance')
        mine = rows_of(dataset, bag=name)
        assert mine.num_rows == reference.num_rows > 0
        for topic in set(reference.column('topic').to_pylist()):
            expected = rows_of(reference, topic=topic)
            assert_tables_equal(rows_of(mine, topic=topic).select(expected.schema.names), expected)
