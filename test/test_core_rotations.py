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

"""Quaternions, matrices, axis-angle, rotation vectors: against scipy, at 0 and 180 degrees."""

import math

import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_oracle import random_quats, rotation_distance, ROUND_TRIP_TOLERANCE, unit
from scipy.spatial.transform import Rotation

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

AXES_180 = {
    'x': (1.0, 0.0, 0.0),
    'y': (0.0, 1.0, 0.0),
    'z': (0.0, 0.0, 1.0),
    'xy': (1.0, 1.0, 0.0),
    'oblique': (1.0, -2.0, 3.0),
    'negative_oblique': (-0.3, -0.5, 0.8),
}
NEAR_PI = [math.pi, math.pi - 1e-6, math.pi - 1e-9, math.pi - 1e-12]
TINY = [1e-12, 1e-9, 1e-6]


def test_quat_to_matrix_matches_scipy():
    q = random_quats(5000, seed=11)
    np.testing.assert_allclose(rc.quat_to_matrix(q), Rotation.from_quat(q).as_matrix(), atol=1e-15)


def test_matrix_to_quat_round_trips_random_rotations():
    q = random_quats(5000, seed=12)
    back = rc.matrix_to_quat(Rotation.from_quat(q).as_matrix())
    assert rotation_distance(q, back).max() < 1e-15
    assert (back[:, 3] >= 0).all()
    np.testing.assert_allclose(np.linalg.norm(back, axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize('name', AXES_180)
@pytest.mark.parametrize('angle', NEAR_PI)
def test_matrix_to_quat_is_exact_near_180_degrees(name, angle):
    u = unit(AXES_180[name])
    matrix = Rotation.from_rotvec(u * angle).as_matrix()
    expected = Rotation.from_rotvec(u * angle).as_quat()
    assert rotation_distance(rc.matrix_to_quat(matrix), expected) < 1e-15
    axis, theta = rc.matrix_to_axis_angle(matrix)
    assert abs(theta - angle) < 1e-15
    assert np.allclose(axis, u, atol=1e-15) or (
        angle == math.pi and np.allclose(axis, -u, atol=1e-15)
    )


@pytest.mark.parametrize('name', AXES_180)
@pytest.mark.parametrize('angle', TINY)
def test_small_angles_keep_full_precision(name, angle):
    u = unit(AXES_180[name])
    rotvec = u * angle
    q = rc.rotation_vector_to_quat(rotvec)
    np.testing.assert_allclose(rc.quat_to_rotation_vector(q), rotvec, rtol=1e-14, atol=0)
    axis, theta = rc.quat_to_axis_angle(q)
    assert theta == pytest.approx(angle, rel=1e-14)
    np.testing.assert_allclose(axis, u, atol=1e-14)
    axis_m, theta_m = rc.matrix_to_axis_angle(rc.rotation_vector_to_matrix(rotvec))
    assert theta_m == pytest.approx(
        angle, rel=1e-4
    )  # a matrix stores 1 - cos(theta) ~ theta^2 / 2 in O(1) entries
    np.testing.assert_allclose(
        rc.quat_to_rotation_vector(q[np.newaxis]), rotvec[np.newaxis], rtol=1e-14, atol=0
    )


def test_axis_angle_conventions():
    axis, angle = rc.quat_to_axis_angle((0.0, 0.0, 0.0, 1.0))
    assert angle == 0.0 and tuple(axis) == (1.0, 0.0, 0.0)
    axis, angle = rc.quat_to_axis_angle((0.0, 0.0, -math.sin(2.0), -math.cos(2.0)))  # negative w
    assert 0 <= angle <= math.pi
    q = random_quats(3000, seed=13)
    axes, angles = rc.quat_to_axis_angle(q)
    assert ((angles >= 0) & (angles <= math.pi)).all()
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(
        axes * angles[:, None], Rotation.from_quat(q).as_rotvec(), atol=2e-15
    )
    np.testing.assert_allclose(
        rc.quat_to_rotation_vector(q), Rotation.from_quat(q).as_rotvec(), atol=2e-15
    )


def test_q_and_minus_q_are_the_same_rotation():
    q = random_quats(1000, seed=14)
    np.testing.assert_array_equal(rc.quat_to_euler(q), rc.quat_to_euler(-q))
    np.testing.assert_array_equal(rc.quat_to_rotation_vector(q), rc.quat_to_rotation_vector(-q))
    np.testing.assert_allclose(rc.quat_canonical(-q), rc.quat_canonical(q), atol=0)


def test_canonical_quaternion_sign_rule_at_w_zero():
    # w == 0: q and -q both have w == 0; the first non-zero of x, y, z is made positive.
    cases = [
        ((0.0, -1.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0)),
        ((-0.6, 0.8, 0.0, 0.0), (0.6, -0.8, 0.0, 0.0)),
        ((0.0, 0.0, -1.0, -0.0), (0.0, 0.0, 1.0, 0.0)),
    ]
    for given, expected in cases:
        assert tuple(rc.quat_canonical(given)) == expected
        assert tuple(rc.quat_canonical(np.array([given]))[0]) == expected
    m = rc.quat_to_matrix((0.0, -1.0, 0.0, 0.0))
    assert tuple(rc.matrix_to_quat(m)) == (0.0, 1.0, 0.0, 0.0)
    axis, angle = rc.quat_to_axis_angle((0.0, -1.0, 0.0, 0.0))
    assert tuple(axis) == (0.0, 1.0, 0.0) and angle == math.pi


def test_non_unit_quaternions():
    q = random_quats(100, seed=15)
    within = q * (1 + rc.QUAT_NORM_TOLERANCE / 2)
    np.testing.assert_allclose(rc.quat_to_euler(within), rc.quat_to_euler(q), atol=1e-15)
    np.testing.assert_allclose(rc.quat_to_matrix(within), rc.quat_to_matrix(q), atol=1e-15)
    far = q * 3.0
    with pytest.raises(rc.ConversionError, match='normalize=True'):
        rc.quat_to_euler(far)
    with pytest.raises(rc.ConversionError, match='norm 3'):
        rc.quat_to_euler(tuple(far[0]))
    np.testing.assert_allclose(
        rc.quat_to_euler(far, normalize=True), rc.quat_to_euler(q), atol=1e-15
    )
    np.testing.assert_allclose(rc.quat_normalize(far), q, atol=1e-15)
    np.testing.assert_allclose(
        rc.quat_to_matrix(far, normalize=True), rc.quat_to_matrix(q), atol=1e-15
    )


def test_near_orthonormal_matrices_are_accepted():
    q = random_quats(200, seed=16)
    m = rc.quat_to_matrix(q)
    noisy = m + np.random.default_rng(17).uniform(-1e-8, 1e-8, size=m.shape)
    assert rotation_distance(rc.matrix_to_quat(noisy), q).max() < 1e-7
    printed = np.round(m, 7)  # matrices copied from a screen
    assert rotation_distance(rc.matrix_to_quat(printed), q).max() < 1e-6


def test_quaternion_algebra():
    a, b = random_quats(500, seed=18), random_quats(500, seed=19)
    expected = (Rotation.from_quat(a) * Rotation.from_quat(b)).as_quat()
    assert rotation_distance(rc.quat_multiply(a, b), expected).max() < 1e-15
    np.testing.assert_allclose(rc.quat_multiply(a, rc.quat_inverse(a))[:, :3], 0.0, atol=1e-15)
    np.testing.assert_allclose(rc.quat_conjugate(a), rc.quat_inverse(a), atol=1e-15)
    np.testing.assert_allclose(rc.quat_inverse(2 * a), rc.quat_conjugate(a) / 2, atol=1e-15)
    # broadcasting one quaternion against a batch
    assert rc.quat_multiply(a[0], b).shape == (500, 4)


def test_axis_angle_to_quat_normalizes_the_axis_and_accepts_zero_with_zero_angle():
    np.testing.assert_allclose(
        rc.axis_angle_to_quat((0, 0, 2), math.pi / 2), (0, 0, math.sqrt(0.5), math.sqrt(0.5))
    )
    assert tuple(rc.axis_angle_to_quat((0, 0, 0), 0.0)) == (0.0, 0.0, 0.0, 1.0)
    batch = rc.axis_angle_to_quat([(0, 0, 0), (0, 0, 5)], [0.0, math.pi])
    np.testing.assert_allclose(batch, [(0, 0, 0, 1), (0, 0, 1, 0)], atol=1e-16)
    np.testing.assert_allclose(
        rc.axis_angle_to_quat((1, 0, 0), 90.0, degrees=True),
        rc.axis_angle_to_quat((1, 0, 0), math.pi / 2),
    )


def test_rotation_vectors_beyond_pi_wrap_to_canonical():
    q = rc.rotation_vector_to_quat((0.0, 0.0, 1.5 * math.pi))
    assert q[3] >= 0
    np.testing.assert_allclose(
        rc.quat_to_rotation_vector(q), (0.0, 0.0, -0.5 * math.pi), atol=1e-15
    )


@pytest.mark.parametrize('axes', ['sxyz', 'rzyx', 'szyz'])
def test_compositions_agree_with_scipy(axes):
    q = random_quats(300, seed=20)
    seq = axes[1:] if axes[0] == 's' else axes[1:].upper()
    e = rc.quat_to_euler(q, axes)
    axis, angle = rc.euler_to_axis_angle(e, axes)
    np.testing.assert_allclose(
        axis * angle[:, None], Rotation.from_euler(seq, e).as_rotvec(), atol=1e-14
    )
    np.testing.assert_allclose(
        rc.euler_to_rotation_vector(e, axes), axis * angle[:, None], atol=1e-15
    )
    back = rc.axis_angle_to_euler(axis, angle, axes)
    assert rotation_distance(rc.euler_to_quat(back, axes), q).max() < ROUND_TRIP_TOLERANCE
    back = rc.rotation_vector_to_euler(axis * angle[:, None], axes)
    assert rotation_distance(rc.euler_to_quat(back, axes), q).max() < ROUND_TRIP_TOLERANCE
    m = rc.quat_to_matrix(q)
    assert (
        rotation_distance(rc.euler_to_quat(rc.matrix_to_euler(m, axes), axes), q).max()
        < ROUND_TRIP_TOLERANCE
    )
    np.testing.assert_allclose(
        rc.matrix_to_rotation_vector(m), rc.quat_to_rotation_vector(q), atol=2e-15
    )
    np.testing.assert_allclose(rc.axis_angle_to_matrix(axis, angle), m, atol=2e-15)


def test_all_representations_of_the_service_example():
    result = rc.convert('quaternion', [0.0, 0.0, 0.7071068, 0.7071068], degrees=True)
    np.testing.assert_allclose(result.euler, (0.0, 0.0, 90.0), atol=1e-12)
    assert result.axes == 'sxyz' and result.degrees and not result.gimbal_lock
    np.testing.assert_allclose(result.axis, (0, 0, 1))
    assert result.angle == pytest.approx(90.0)
    np.testing.assert_allclose(result.rotation_vector, (0, 0, 90.0), atol=1e-12)
    np.testing.assert_allclose(result.matrix, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-7)
    for representation, values in [
        ('euler', result.euler),
        ('axis_angle', list(result.axis) + [result.angle]),
        ('rotation_vector', result.rotation_vector),
        ('matrix', np.ravel(result.matrix)),
    ]:
        again = rc.convert(representation, values, degrees=True)
        assert rotation_distance(again.quaternion, result.quaternion) < 1e-12
