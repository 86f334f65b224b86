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

"""Orientation covariance to Euler covariance: finite differences, Monte Carlo, gimbal lock."""

import math

import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_converter.core.covariance import _jacobian
from rotation_oracle import angle_difference
from scipy.spatial.transform import Rotation

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = [pytest.mark.np126, pytest.mark.filterwarnings('error')]
ATTITUDES = [(0.2, 0.3, 0.4), (-2.5, 1.2, 3.0), (1.0, -1.4, -0.3), (0.0, 0.0, 0.0)]
CONVENTIONS = ['sxyz', 'rzyx', 'szxz', 'rxyx', 'syzx', 'rzxz']
SIGMA = np.array([[4e-6, 1e-6, 0.0], [1e-6, 9e-6, -2e-6], [0.0, -2e-6, 2.5e-5]])


def perturbed(q, rotvecs, body=False):
    """Quaternions exp([d]x) R (fixed axes) or R exp([d]x) (body axes) for many d."""
    base, delta = Rotation.from_quat(q), Rotation.from_rotvec(rotvecs)
    return (base * delta if body else delta * base).as_quat()


def numeric_jacobian(q, axes, body=False, step=1e-6):
    columns = []
    for n in range(3):
        d = np.zeros(3)
        d[n] = step
        plus = rc.quat_to_euler(perturbed(q, d[None], body)[0], axes)
        minus = rc.quat_to_euler(perturbed(q, -d[None], body)[0], axes)
        columns.append(np.angle(np.exp(1j * (plus - minus))) / (2 * step))
    return np.stack(columns, axis=-1)


# The identity is a gimbal lock of every proper Euler convention: the gimbal test has those.
REGULAR = [
    (axes, attitude)
    for axes in CONVENTIONS
    for attitude in ATTITUDES
    if not (rc.euler_convention(axes).proper and attitude == (0.0, 0.0, 0.0))
]


@pytest.mark.parametrize('axes, attitude', REGULAR)
def test_jacobian_matches_finite_differences(axes, attitude):
    q = rc.euler_to_quat(attitude, 'sxyz')
    analytic, singular = _jacobian(rc.quat_to_euler(q, axes), rc.euler_convention(axes))
    assert not singular
    np.testing.assert_allclose(analytic, numeric_jacobian(q, axes), atol=1e-7)
    for body in (False, True):
        expected = numeric_jacobian(q, axes, body) @ SIGMA @ numeric_jacobian(q, axes, body).T
        _, cov = rc.euler_covariance(
            q, SIGMA, axes, interpretation='body_axes' if body else 'fixed_axes'
        )
        np.testing.assert_allclose(cov, expected, rtol=1e-6, atol=1e-15)


@pytest.mark.parametrize('axes', ['sxyz', 'rzyx', 'szxz'])
@pytest.mark.parametrize('attitude', ATTITUDES[:3])
def test_monte_carlo_variances_within_two_percent(axes, attitude):
    q = rc.euler_to_quat(attitude, 'sxyz')
    samples = np.random.default_rng(40).multivariate_normal(np.zeros(3), SIGMA, size=100_000)
    errors = angle_difference(
        rc.quat_to_euler(perturbed(q, samples), axes), rc.quat_to_euler(q, axes)
    )
    signed = np.angle(
        np.exp(1j * (rc.quat_to_euler(perturbed(q, samples), axes) - rc.quat_to_euler(q, axes)))
    )
    _, cov = rc.euler_covariance(q, SIGMA, axes)
    np.testing.assert_allclose((errors**2).mean(axis=0), np.diag(cov), rtol=0.02)
    np.testing.assert_allclose(np.cov(signed.T), cov, rtol=0.05, atol=0.02 * np.diag(cov).max())


def test_degrees_scale_by_180_over_pi_squared():
    q = rc.euler_to_quat((0.2, 0.3, 0.4))
    angles_rad, rad = rc.euler_covariance(q, SIGMA)
    angles_deg, deg = rc.euler_covariance(q, SIGMA, degrees=True)
    np.testing.assert_allclose(deg, rad * (180 / math.pi) ** 2, rtol=1e-15)
    np.testing.assert_allclose(angles_deg, np.degrees(angles_rad), rtol=1e-15)


def test_rpy_interpretation_is_identity_for_sxyz_and_re_expresses_otherwise():
    q = rc.euler_to_quat((0.2, 0.3, 0.4))
    _, same = rc.euler_covariance(q, SIGMA, 'sxyz', interpretation='rpy')
    np.testing.assert_allclose(same, SIGMA, atol=1e-18)
    # re-expressed in rzyx (yaw, pitch, roll): the same three angles in reverse order
    _, reversed_cov = rc.euler_covariance(q, SIGMA, 'rzyx', interpretation='rpy')
    np.testing.assert_allclose(reversed_cov, SIGMA[::-1, ::-1], atol=1e-18)
    # Monte Carlo in rpy space, measured in szxz
    samples = np.random.default_rng(41).multivariate_normal(np.zeros(3), SIGMA, size=100_000)
    moved = rc.euler_to_quat(np.array([0.2, 0.3, 0.4]) + samples)
    signed = np.angle(np.exp(1j * (rc.quat_to_euler(moved, 'szxz') - rc.quat_to_euler(q, 'szxz'))))
    _, cov = rc.euler_covariance(q, SIGMA, 'szxz', interpretation='rpy')
    np.testing.assert_allclose((signed**2).mean(axis=0), np.diag(cov), rtol=0.02)


@pytest.mark.parametrize('axes', rc.AXES_STRINGS)
def test_gimbal_lock_gives_inf_not_a_huge_number(axes):
    middle = 0.0 if rc.euler_convention(axes).proper else math.pi / 2
    for offset in (0.0, 1e-9, 1e-7):
        q = rc.euler_to_quat((0.3, middle + offset, 0.5), axes)
        _, cov, locked = rc.euler_covariance_with_gimbal_lock(q, SIGMA, axes)
        assert locked is True
        assert cov[0, 0] == math.inf and cov[2, 2] == math.inf
        assert np.isfinite(cov[1, 1]) and cov[1, 1] > 0
        assert np.isnan(cov[0, 1]) and np.isnan(cov[1, 2])
    q = rc.euler_to_quat((0.3, middle + 1e-3, 0.5), axes)
    _, cov, locked = rc.euler_covariance_with_gimbal_lock(q, SIGMA, axes)
    assert locked is False and np.isfinite(cov).all()


def test_ros_not_available_markers_are_passed_through_as_nan():
    q = rc.euler_to_quat((0.2, 0.3, 0.4))
    for marker in ([-1.0] + [0.0] * 8, [0.0] * 9, [math.nan] * 9):
        _, cov = rc.euler_covariance(q, marker)
        assert np.isnan(cov).all()
    assert rc.covariance_available(
        [[-1.0] + [0.0] * 8, [0.0] * 9, list(SIGMA.ravel())]
    ).tolist() == [False, False, True]


def test_batches_broadcast_and_keep_bad_rows_apart():
    q = rc.euler_to_quat(np.random.default_rng(42).uniform(-1, 1, size=(50, 3)))
    angles, cov = rc.euler_covariance(q, SIGMA)
    assert angles.shape == (50, 3) and cov.shape == (50, 3, 3)
    for row in (0, 17, 49):
        np.testing.assert_allclose(rc.euler_covariance(q[row], SIGMA)[1], cov[row], rtol=1e-14)
    bad = q.copy()
    bad[3] = 0.0
    _, cov_nan = rc.euler_covariance(bad, SIGMA, invalid='nan')
    assert np.isnan(cov_nan[3]).all() and np.isfinite(np.delete(cov_nan, 3, axis=0)).all()
    covs = np.broadcast_to(SIGMA.ravel(), (50, 9))
    np.testing.assert_allclose(rc.euler_covariance(q, covs)[1], cov, rtol=1e-15)


def test_bad_covariance_input():
    q = (0.0, 0.0, 0.0, 1.0)
    with pytest.raises(rc.ConversionError, match='negative variance'):
        rc.euler_covariance(q, np.diag([1e-4, -1e-4, 1e-4]))
    with pytest.raises(rc.ConversionError, match='interpretation'):
        rc.euler_covariance(q, SIGMA, interpretation='sideways')
    with pytest.raises(rc.ConversionError, match='shape'):
        rc.euler_covariance(q, np.zeros((2, 2)))
