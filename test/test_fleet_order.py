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
The fleet command converts the largest bags first, so that a long bag never starts last.

With one worker the bags are converted one after the other: the order in
which their manifest records appear is the order they went out in.
"""

from fleet_helpers import run_cli, write_large_imu_bag
from rotation_converter.fleet import unescape

# name: messages; the names sort in another order than the sizes.
BAGS = {'a_small': 300, 'b_large': 6000, 'c_middle': 1500, 'd_tiny': 50}


def test_bags_go_out_largest_first(tmp_path):
    fleet = tmp_path / 'fleet'
    fleet.mkdir()
    for name, messages in BAGS.items():
        write_large_imu_bag(fleet / name, messages, 'mcap')
    out = tmp_path / 'ds'
    result = run_cli('fleet', fleet, '--out', out, '--jobs', 1)
    assert result.returncode == 0, result.stderr
    records = sorted((out / '_manifest').glob('*.json'), key=lambda p: p.stat().st_mtime_ns)
    order = [unescape(record.stem).rsplit('/', 1)[-1] for record in records]
    assert order == sorted(BAGS, key=BAGS.get, reverse=True), order
