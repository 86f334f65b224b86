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

"""Regression tests for edge cases of the core; each test's name states the behaviour it checks."""

import math

import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_oracle import random_quats, rotation_distance
from scipy.spatial.transform import Rotation

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = [pytest.mark.np126, pytest.mark.filterwarnings('error')]


def test_first_and_third_angles_are_never_minus_pi():
    assert rc.euler_to_euler([0, 0, -180], 'sxyz', 'sxyz', degrees=True).tolist() == [
        0.0,
        0.0,
        180.0,
    ]
    assert rc.convert('euler', [0, 0, -180], degrees=True).euler == (0.0, 0.0, 180.0)
    assert rc.quat_to_euler((0.0, 0.0, 1.0, -1e-20))[2] == math.pi
    round_angles = np.radians(
        np.array(np.meshgrid(*[np.arange(-180, 181, 45)] * 3)).reshape(3, -1).T
    )
    for axes in rc.AXES_STRINGS:
        batch = rc.quat_to_euler(rc.euler_to_quat(round_angles, axes), axes)
        assert (batch[:, [0, 2]] > -math.pi).all()
        for row in range(0, len(round_angles), 37):
            single = rc.quat_to_euler(
                tuple(rc.euler_to_quat(round_angles[row], axes).tolist()), axes
            )
            assert single[0] > -math.pi and single[2] > -math.pi


def test_zeroing_at_the_lock_boundary_stays_below_1e_12():
    for axes in rc.AXES_STRINGS:
        proper = rc.euler_convention(axes).proper
        for middle in (
            (0.999 * rc.GIMBAL_LOCK_TOLERANCE, math.pi - 0.999 * rc.GIMBAL_LOCK_TOLERANCE)
            if proper
            else (
                math.pi / 2 - 0.999 * rc.GIMBAL_LOCK_TOLERANCE,
                -math.pi / 2 + 0.999 * rc.GIMBAL_LOCK_TOLERANCE,
            )
        ):
            q = rc.euler_to_quat((0.5, middle, 3.14), axes)
            angles, locked = rc.quat_to_euler_with_gimbal_lock(q, axes)
            assert rotation_distance(q, rc.euler_to_quat(angles, axes)) < 1e-12


def test_numpy_scalars_in_lists_are_converted_exactly():
    q32 = np.array([0.1, 0.7, -0.3, 0.64031242], np.float32)
    np.testing.assert_allclose(
        rc.quat_to_euler(list(q32)), rc.quat_to_euler(q32), rtol=0, atol=1e-15
    )  # was 4e-8 off
    with pytest.raises(rc.ConversionError, match='normalize=True'):
        rc.quat_to_euler([np.int64(0), np.int64(0), np.int64(2**32), np.int64(1)])
    np.testing.assert_allclose(
        rc.quat_to_euler([np.int64(0)] * 2 + [np.int64(4_000_000_000)] * 2, normalize=True),
        (0, 0, math.pi / 2),
    )
    with pytest.raises(
        rc.ConversionError
    ):  # four (4,) arrays are a batch of four quaternions, here of norm 2
        rc.quat_to_euler([np.array([0, 0, 0, 2.0])] * 4)
    assert rc.quat_to_euler([np.array([0, 0, 0, 1.0])] * 4).shape == (4, 3)
    assert rc.quat_to_euler([0, 0, 0, 1]).tolist() == [0.0, 0.0, 0.0]
    _, locked = rc.quat_to_euler_with_gimbal_lock(np.array([0, 0, 0, 1]))
    assert locked is False


@pytest.mark.parametrize(
    'call',
    [
        lambda: rc.rotation_vector_to_quat([1e155, 0.0, 0.0]),
        lambda: rc.rotation_vector_to_quat(np.array([[1e160, 0.0, 0.0]])),
    ],
)
def test_rotation_vectors_whose_norm_overflows_are_errors(call):
    with pytest.raises(rc.ConversionError, match='too long'):
        call()
    assert np.isnan(
        rc.rotation_vector_to_quat(np.array([[1e160, 0, 0], [0, 0, 1.0]]), invalid='nan')[0]
    ).all()


def test_huge_but_finite_axes_are_normalized():
    np.testing.assert_allclose(
        rc.axis_angle_to_quat([1e200, 0.0, 0.0], 1.0), rc.axis_angle_to_quat([1.0, 0.0, 0.0], 1.0)
    )
    np.testing.assert_allclose(
        rc.axis_angle_to_quat([[1e200, 0, 0]], [1.0]),
        [rc.axis_angle_to_quat([1.0, 0.0, 0.0], 1.0)],
    )
    with pytest.raises(rc.ConversionError, match='too large to normalize'):
        rc.quat_normalize([1e200, 0.0, 0.0, 0.0])


@pytest.mark.parametrize(
    'call',
    [
        lambda: rc.euler_covariance([0.0, 0, 0, 1], 'abc'),
        lambda: rc.euler_covariance([0.0, 0, 0, 1], {}),
        lambda: rc.euler_covariance([0.0, 0, 0, 1], [[1, 0], [0]]),
        lambda: rc.covariance_available({}),
        lambda: rc.convert('axis_angle', [1, 0, 0, 'x']),
        lambda: rc.convert('axis_angle', [1, 0, 0, None]),
        lambda: rc.convert('matrix', ['a'] * 9),
        lambda: rc.convert('matrix', [[1, 2]] * 9),
        lambda: rc.convert('quaternion', 5),
        lambda: rc.convert('quaternion', None),
        lambda: rc.convert(['quaternion'], [0, 0, 0, 1]),
        lambda: rc.all_representations(np.array([[0, 0, 0, 1.0]])),
        lambda: rc.quat_multiply(np.zeros((2, 4)), np.zeros((3, 4))),
        lambda: rc.quat_to_euler([10**400, 0, 0, 0]),
        lambda: rc.euler_to_quat([10**400, 0, 0]),
        lambda: rc.quat_canonical([10**400, 0, 0, 0]),
        lambda: rc.quat_to_euler(np.array([0, 0, 0, 1 + 1j])),
        lambda: rc.quat_to_euler(['0', '0', '0', '1']),
        lambda: rc.quat_to_euler(np.array([False, False, False, True])),
        lambda: rc.quat_to_euler(np.ma.masked_array([0, 0, 0, 1.0], mask=[1, 0, 0, 0])),
        lambda: rc.quat_to_euler([None] * 4),
        lambda: rc.euler_covariance([0.0, 0, 0, 1], [[1e-4, 5e-4, 0], [0, 1e-4, 0], [0, 0, 1e-4]]),
        lambda: rc.euler_covariance(
            [0.0, 0, 0, 1], [[1e-4, 5e-4, 0], [5e-4, 1e-4, 0], [0, 0, 1e-4]]
        ),
    ],
)
def test_bad_input_is_always_a_conversion_error(call):
    with pytest.raises(rc.ConversionError):
        call()


def test_no_negative_zero_at_gimbal_lock():
    for axes in ('szyz', 'sxyz', 'rzxz'):
        for q in ((0.0, 0.0, 0.0, -1.0), (0.0, 0.0, 0.0, 1.0)):
            angles = rc.quat_to_euler(q, axes)
            assert all(math.copysign(1.0, a) == 1.0 for a in angles if a == 0.0), angles
        batch = rc.quat_to_euler(np.array([(0.0, 0.0, 0.0, -1.0)]), 'szyz')
        assert all(math.copysign(1.0, a) == 1.0 for a in batch.ravel() if a == 0.0)


def test_subnormal_vector_parts_still_give_a_unit_axis():
    for q in ((3e-162, 2.1e-162, 0.0, 1.0), np.array([[3e-162, 2.1e-162, 0.0, 1.0]])):
        axis, angle = rc.quat_to_axis_angle(q)
        np.testing.assert_allclose(
            np.linalg.norm(np.reshape(axis, (-1, 3)), axis=1), 1.0, rtol=1e-15
        )
        np.testing.assert_allclose(angle, 2 * math.hypot(3e-162, 2.1e-162), rtol=1e-15)
    axis, _ = rc.matrix_to_axis_angle([[1, 0, 0], [0, 1, -1e-160], [0, 1e-160, 1]])
    np.testing.assert_allclose(axis, (1.0, 0.0, 0.0), rtol=1e-15)


def test_nan_covariance_is_not_available_rather_than_an_error():
    _, cov = rc.euler_covariance((0.0, 0.0, 0.0, 1.0), [math.nan] * 9)
    assert np.isnan(cov).all()


def test_many_180_degree_rotations_stay_vectorized():
    q = np.zeros((200_000, 4))
    q[:, 1] = -1.0
    canonical = rc.quat_canonical(q)
    assert (canonical[:, 1] == 1.0).all()
    axis, angle = rc.quat_to_axis_angle(q)
    assert (axis[:, 1] == 1.0).all() and (angle == math.pi).all()


def test_single_and_batch_agree_on_random_and_round_inputs():
    q = random_quats(2000, seed=50)
    for function in (rc.quat_to_rotation_vector, rc.quat_canonical, rc.quat_to_matrix):
        batch = function(q)
        for row in range(0, 2000, 97):
            np.testing.assert_allclose(
                function(tuple(q[row].tolist())), batch[row], rtol=0, atol=1e-15
            )
    expected = Rotation.from_quat(q).as_rotvec()
    np.testing.assert_allclose(rc.quat_to_rotation_vector(q), expected, atol=2e-15)
