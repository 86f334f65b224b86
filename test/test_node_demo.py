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
`make demo` runs `python -m rotation_converter demo`.

It must show converted values within seconds.
"""

import math
import re
import subprocess

from conftest import installed_command, REPO_ROOT
from rotation_converter.ros.demo import synthetic_euler

DURATION_S = 4.0
LINE = re.compile(
    r'^\s*(?P<t>[\d.]+) s  pose/euler roll (?P<roll>\S+) pitch (?P<pitch>\S+) yaw (?P<yaw>\S+) rad'
    r' \| pose/axis_angle axis \((?P<axis>[^)]*)\) angle (?P<angle>\S+) rad$'
)
# A printed value is the latest output: at most a source period (50 ms) and the latency behind.
LAG_TOLERANCE_RAD = 0.2


def test_demo_prints_converted_values_within_seconds():
    result = subprocess.run(
        [*installed_command('rotation_converter'), 'demo', '--duration', str(DURATION_S)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    rows = [m.groupdict() for m in map(LINE.match, result.stdout.splitlines()) if m]
    assert len(rows) >= 3, result.stdout + result.stderr
    assert float(rows[0]['t']) < 2.5, f'first values only after {rows[0]["t"]} s'
    for row in rows:
        expected = synthetic_euler(float(row['t']))
        for name, value in zip(('roll', 'pitch', 'yaw'), expected):
            difference = math.remainder(float(row[name]) - value, 2 * math.pi)
            assert abs(difference) < LAG_TOLERANCE_RAD, (row, name, value)
        axis = [float(v) for v in row['axis'].split(',')]
        assert math.isclose(math.hypot(*axis), 1.0, abs_tol=2e-3), row
        assert 0.0 <= float(row['angle']) <= math.pi
    assert len({row['yaw'] for row in rows}) > 1, 'the values do not change'
