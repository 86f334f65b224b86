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

"""Shapes, input types, bad input and the batch policy of the core."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_oracle import random_quats

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = [pytest.mark.np126, pytest.mark.filterwarnings('error')]

NAN, INF = float('nan'), float('inf')


@pytest.mark.parametrize(
    'shape_in, shape_out',
    [((4,), (3,)), ((1, 4), (1, 3)), ((7, 4), (7, 3)), ((2, 3, 4), (2, 3, 3)), ((0, 4), (0, 3))],
)
def test_output_shape_follows_input_shape(shape_in, shape_out):
    q = random_quats(int(np.prod(shape_in[:-1])), seed=30).reshape(shape_in)
    assert rc.quat_to_euler(q).shape == shape_out
    assert rc.quat_to_rotation_vector(q).shape == shape_out
    assert rc.quat_to_matrix(q).shape == shape_in[:-1] + (3, 3)
    assert rc.matrix_to_quat(rc.quat_to_matrix(q)).shape == shape_in
    assert rc.euler_to_quat(rc.quat_to_euler(q)).shape == shape_in
    axis, angle = rc.quat_to_axis_angle(q)
    assert axis.shape == shape_out and np.shape(angle) == shape_in[:-1]


def test_lists_and_tuples_are_accepted():
    expected = rc.quat_to_euler(np.array([0.0, 0.0, 0.3826834, 0.9238795]))
    np.testing.assert_array_equal(rc.quat_to_euler([0, 0, 0.3826834, 0.9238795]), expected)
    np.testing.assert_array_equal(rc.quat_to_euler((0, 0, 0.3826834, 0.9238795)), expected)
    np.testing.assert_array_equal(rc.quat_to_euler([[0, 0, 0.3826834, 0.9238795]])[0], expected)
    assert rc.euler_to_quat([0, 0, 1]).shape == (4,)
    assert rc.quat_to_euler(np.array([0, 0, 0, 1], dtype=np.int64)).tolist() == [0.0, 0.0, 0.0]


def test_the_callers_array_is_never_modified():
    q = random_quats(50, seed=31)
    q[3] = (0, 0, 0, 0)
    original = q.copy()
    rc.quat_to_euler(q, invalid='nan')
    rc.quat_to_axis_angle(q, invalid='nan')
    rc.quat_canonical(q, invalid='nan')
    rc.quat_normalize(q, invalid='nan')
    np.testing.assert_array_equal(q, original)
    m = rc.quat_to_matrix(random_quats(5, seed=32))
    m[1] = np.diag([1.0, 1.0, -1.0])
    m_original = m.copy()
    rc.matrix_to_quat(m, invalid='nan')
    np.testing.assert_array_equal(m, m_original)


def test_conversion_error_is_a_value_error():
    assert issubclass(rc.ConversionError, ValueError)


@pytest.mark.parametrize(
    'quat, words',
    [
        ((NAN, 0, 0, 1), ['nan', 'NaN or Inf']),
        ((0, INF, 0, 1), ['inf', 'NaN or Inf']),
        ((0, 0, 0, 0), ['(0, 0, 0, 0)', 'norm 0']),
        ((0, 0, 1e-12, 0), ['1e-12', 'not a rotation']),
        ((0, 0, 0, 1.5), ['1.5', 'normalize=True']),
        ((1e200, 0, 0, 1), ['1e+200', 'normalize=True']),
    ],
)
def test_bad_quaternions_name_the_value(quat, words):
    for value in (quat, np.array(quat, dtype=float), [quat]):
        with pytest.raises(rc.ConversionError) as info:
            rc.quat_to_euler(value)
        for word in words:
            assert word in str(info.value)
    if 'normalize=True' not in words[-1]:
        with pytest.raises(rc.ConversionError):
            rc.quat_to_euler(quat, normalize=True)  # zero, NaN and Inf stay errors


def test_unknown_axes_lists_the_valid_ones():
    with pytest.raises(rc.ConversionError) as info:
        rc.quat_to_euler((0, 0, 0, 1), axes='xyzz')
    message = str(info.value)
    assert "'xyzz'" in message and all(name in message for name in rc.AXES_STRINGS)
    with pytest.raises(rc.ConversionError):
        rc.euler_to_quat((0, 0, 0), axes='sxxy')
    with pytest.raises(rc.ConversionError):
        rc.euler_convention(None)


@pytest.mark.parametrize(
    'call, words',
    [
        (lambda: rc.quat_to_euler([1, 2, 3]), ['shape (4,)', '(3,)']),
        (lambda: rc.quat_to_euler(np.zeros((3, 5))), ['(3, 5)']),
        (lambda: rc.quat_to_euler(['a', 'b', 'c', 'd']), ['not numeric']),
        (lambda: rc.matrix_to_quat(np.eye(4)), ['shape (3, 3)']),
        (lambda: rc.matrix_to_quat(np.diag([1.0, 1.0, -1.0])), ['reflection', '-1']),
        (lambda: rc.matrix_to_quat(np.eye(3) * 1.1), ['not a rotation', '1.1']),
        (lambda: rc.matrix_to_quat(np.full((3, 3), NAN)), ['NaN or Inf']),
        (lambda: rc.axis_angle_to_quat((0, 0, 0), 1.0), ['axis (0, 0, 0)', 'angle 1']),
        (lambda: rc.axis_angle_to_quat([(0, 0, 0)], [1.0]), ['axis (0, 0, 0)']),
        (lambda: rc.axis_angle_to_quat((0, 0, 1), NAN), ['NaN or Inf']),
        (lambda: rc.euler_to_quat((0, NAN, 0)), ['NaN or Inf']),
        (lambda: rc.rotation_vector_to_quat((INF, 0, 0)), ['NaN or Inf']),
        (lambda: rc.quat_to_euler((0, 0, 0, 1), invalid='ignore'), ["'ignore'"]),
        (lambda: rc.convert('quaternions', [0, 0, 0, 1]), ["'quaternions'", 'rotation_vector']),
        (lambda: rc.convert('euler', [0, 0]), ['3 numbers', '2']),
    ],
)
def test_bad_input_is_a_conversion_error_naming_the_problem(call, words):
    with pytest.raises(rc.ConversionError) as info:
        call()
    for word in words:
        assert word in str(info.value)


def test_batch_policy_raise_names_the_first_bad_row_and_the_count():
    q = random_quats(10, seed=33)
    q[4] = (0, 0, 0, 0)
    q[7] = (NAN, 0, 0, 1)
    with pytest.raises(
        rc.ConversionError, match=r'2 of 10 quaternions are invalid; the first, at index 4'
    ):
        rc.quat_to_euler(q)


def test_batch_policy_nan_keeps_good_rows_exact():
    q = random_quats(10, seed=34)
    bad = q.copy()
    bad[4] = (0, 0, 0, 0)
    bad[7] = (NAN, 0, 0, 1)
    good = np.ones(10, dtype=bool)
    good[[4, 7]] = False
    for function in (
        rc.quat_to_euler, rc.quat_to_rotation_vector, rc.quat_canonical, rc.quat_to_matrix
    ):
        out = function(bad, invalid='nan')
        expected = function(q)
        np.testing.assert_array_equal(out[good], expected[good])
        assert np.isnan(out[~good]).all()
    angles, locked = rc.quat_to_euler_with_gimbal_lock(bad, invalid='nan')
    assert not locked[~good].any()
    m = rc.quat_to_matrix(q)
    m[2] = np.diag([1.0, -1.0, -1.0]) * 2
    out = rc.matrix_to_quat(m, invalid='nan')
    assert np.isnan(out[2]).all() and not np.isnan(np.delete(out, 2, axis=0)).any()
    e = rc.quat_to_euler(q)
    e[1] = (INF, 0, 0)
    out = rc.euler_to_quat(e, invalid='nan')
    assert np.isnan(out[1]).all() and not np.isnan(np.delete(out, 1, axis=0)).any()
    assert np.isnan(rc.quat_to_euler((NAN, 0, 0, 1), invalid='nan')).all()


def test_core_imports_without_ros():
    # rclpy, the message packages and rosbags are made unimportable; the core must not care.
    script = textwrap.dedent(
        """
        import sys
        BLOCKED = ('rclpy', 'rosbags', 'geometry_msgs', 'rotation_converter_interfaces')
        class Block:
            def find_spec(self, name, path=None, target=None):
                if name.split('.')[0] in BLOCKED:
                    raise ImportError('blocked for this test: ' + name)
        sys.meta_path.insert(0, Block())
        import rotation_converter.core as rc
        import rotation_converter.cli
        print(rc.quat_to_euler((0, 0, 0, 1)).tolist())
        assert not [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosbags')]
        """
    )
    done = subprocess.run(
        [sys.executable, '-c', script], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == '[0.0, 0.0, 0.0]'
