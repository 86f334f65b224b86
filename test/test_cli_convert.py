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

"""`python -m rotation_converter convert`, run as a user would: a subprocess, no ROS needed."""

import json
import math
import subprocess

from conftest import installed_command, run_installed
import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_oracle import rotation_distance

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

JSON_KEYS = {
    'quaternion',
    'matrix',
    'euler',
    'axes',
    'degrees',
    'axis',
    'angle',
    'rotation_vector',
    'gimbal_lock',
}


def run(*args):
    return run_installed('rotation_converter', 'convert', *args, timeout=60)


def run_json(*args):
    done = run(*args, '--json')
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_the_readme_example_prints_yaw_45_degrees():
    done = run('--from', 'quaternion', 0, 0, 0.3826834, 0.9238795, '--to', 'euler', '--degrees')
    assert done.returncode == 0 and done.stderr == ''
    assert 'roll, pitch, yaw' in done.stdout and '[deg]' in done.stdout
    values = [float(v) for v in done.stdout.split(':')[1].split()]
    np.testing.assert_allclose(values, [0.0, 0.0, 45.0], atol=1e-5)


def test_json_holds_every_representation():
    out = run_json('--from', 'quaternion', 0, 0, 0.3826834, 0.9238795, '--degrees')
    assert set(out) == JSON_KEYS
    expected = rc.convert('quaternion', [0, 0, 0.3826834, 0.9238795], degrees=True).as_dict()
    assert out == expected  # the CLI adds no math of its own
    assert out['axes'] == 'sxyz' and out['degrees'] is True and out['gimbal_lock'] is False
    assert len(out['matrix']) == 3 and all(len(row) == 3 for row in out['matrix'])


@pytest.mark.parametrize(
    'source, values',
    [
        ('quaternion', [0.1, -0.2, 0.3, 0.9273618]),
        ('euler', [0.3, -0.4, 0.7]),
        ('axis_angle', [1, 2, 3, 2.5]),
        ('rotation_vector', [0.3, -0.4, 0.7]),
        ('matrix', list(np.ravel(rc.euler_to_matrix((0.3, -0.4, 0.7))))),
    ],
)
def test_every_input_representation(source, values):
    out = run_json('--from', source, *values)
    expected = rc.quat_from_representation(source, values)
    assert rotation_distance(out['quaternion'], expected) < 1e-12
    q = out['quaternion']
    assert rotation_distance(rc.euler_to_quat(out['euler']), q) < 1e-12
    assert rotation_distance(rc.rotation_vector_to_quat(out['rotation_vector']), q) < 1e-12
    assert rotation_distance(rc.matrix_to_quat(out['matrix']), q) < 1e-12


def test_axes_apply_to_input_and_output():
    out = run_json('--from', 'euler', 10, 20, 30, '--axes', 'rzyx', '--degrees')
    assert out['axes'] == 'rzyx'
    np.testing.assert_allclose(out['euler'], [10, 20, 30], atol=1e-9)
    assert (
        rotation_distance(out['quaternion'], rc.euler_to_quat((10, 20, 30), 'rzyx', degrees=True))
        < 1e-12
    )


def test_gimbal_lock_is_reported():
    out = run_json('--from', 'euler', 0.1, math.pi / 2, 0.3)
    assert out['gimbal_lock'] is True and out['euler'][2] == 0.0
    done = run('--from', 'euler', 0.1, math.pi / 2, 0.3, '--to', 'euler')
    assert 'gimbal lock' in done.stdout


def test_normalize_flag_accepts_a_far_from_unit_quaternion():
    assert run('--from', 'quaternion', 0, 0, 0, 2).returncode == 2
    out = run_json('--from', 'quaternion', 0, 0, 0, 2, '--normalize')
    assert out['quaternion'] == [0.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize(
    'args, words',
    [
        (['--from', 'quaternion', 0, 0, 0, 0], ['(0, 0, 0, 0)', 'norm 0']),
        (['--from', 'quaternion', 'nan', 0, 0, 1], ['nan']),
        (['--from', 'matrix', 1, 2, 3], ['9 numbers', 'got 3']),
        (['--from', 'matrix', 1, 0, 0, 0, 1, 0, 0, 0, -1], ['reflection']),
        (['--from', 'axis_angle', 0, 0, 0, 1], ['axis (0, 0, 0)']),
        (['--from', 'quat', 0, 0, 0, 1], ['invalid choice', "'quat'"]),
        (['--from', 'euler', 1, 2, 'x'], ['invalid float value', "'x'"]),
        (['--from', 'euler', 1, 2, 3, '--axes', 'foo'], ["'foo'", 'sxyz']),
        (['--from', 'euler', 1, 2, 3, '--to', 'quaternions'], ['invalid choice']),
        ([], ['--from']),
    ],
)
def test_bad_input_one_line_on_stderr_and_status_2(args, words):
    done = run(*args)
    assert done.returncode == 2
    assert done.stdout == ''
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert 'Traceback' not in done.stderr
    for word in words:
        assert word in lines[0]


def test_unknown_command_and_help():
    done = subprocess.run(
        [*installed_command('rotation_converter'), 'frobnicate'],
        capture_output=True,
        text=True,
    )
    assert (
        done.returncode == 2
        and len(done.stderr.splitlines()) == 1
        and "'frobnicate'" in done.stderr
    )
    done = subprocess.run(
        [*installed_command('rotation_converter'), '--help'],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0 and 'convert' in done.stdout
