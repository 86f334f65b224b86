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

"""Euler angles, all 24 conventions, against scipy and at every singularity."""

import math

import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_oracle import (
    angle_difference,
    random_quats,
    rotation_distance,
    ROUND_TRIP_TOLERANCE,
    scipy_euler,
    SCIPY_SEQ,
)
from scipy.spatial.transform import Rotation

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

ALL_AXES = list(rc.AXES_STRINGS)


def singular_middles(axes):
    """Return the middle-angle values at which ``axes`` is in gimbal lock."""
    return (0.0, math.pi) if rc.euler_convention(axes).proper else (math.pi / 2, -math.pi / 2)


def test_there_are_24_conventions_and_each_scipy_spelling_is_an_alias():
    assert len(rc.AXES_STRINGS) == 24
    for name, seq in SCIPY_SEQ.items():
        assert rc.euler_convention(seq) == rc.euler_convention(name)
    assert rc.euler_convention('rpy').name == 'sxyz'


@pytest.mark.parametrize('axes', ALL_AXES)
def test_quat_to_euler_matches_scipy(axes):
    q = random_quats(5000, seed=1)
    ours = rc.quat_to_euler(q, axes)
    assert angle_difference(ours, scipy_euler(q, axes)).max() < 1e-12


@pytest.mark.parametrize('axes', ALL_AXES)
def test_euler_to_quat_matches_scipy(axes):
    angles = np.random.default_rng(2).uniform(-math.pi, math.pi, size=(5000, 3))
    expected = Rotation.from_euler(SCIPY_SEQ[axes], angles).as_quat()
    assert rotation_distance(rc.euler_to_quat(angles, axes), expected).max() < 1e-14
    np.testing.assert_allclose(
        rc.euler_to_matrix(angles, axes),
        Rotation.from_euler(SCIPY_SEQ[axes], angles).as_matrix(),
        atol=2e-15,
    )


@pytest.mark.parametrize('axes', ALL_AXES)
def test_canonical_ranges(axes):
    angles = rc.quat_to_euler(random_quats(5000, seed=3), axes)
    first_third = angles[:, [0, 2]]
    assert (first_third > -math.pi).all() and (first_third <= math.pi).all()
    if rc.euler_convention(axes).proper:
        assert (angles[:, 1] >= 0).all() and (angles[:, 1] <= math.pi).all()
    else:
        assert (angles[:, 1] >= -math.pi / 2).all() and (angles[:, 1] <= math.pi / 2).all()


@pytest.mark.parametrize('axes', ALL_AXES)
def test_round_trip_of_random_rotations_is_exact(axes):
    q = random_quats(5000, seed=4)
    back = rc.euler_to_quat(rc.quat_to_euler(q, axes), axes)
    assert rotation_distance(q, back).max() < ROUND_TRIP_TOLERANCE


@pytest.mark.parametrize('axes', ALL_AXES)
@pytest.mark.parametrize('which', [0, 1])
def test_gimbal_lock_sets_third_angle_to_zero_and_round_trips(axes, which):
    rng = np.random.default_rng(5)
    middle = singular_middles(axes)[which]
    angles = np.column_stack(
        [rng.uniform(-3, 3, 500), np.full(500, middle), rng.uniform(-3, 3, 500)]
    )
    q = rc.euler_to_quat(angles, axes)
    out, locked = rc.quat_to_euler_with_gimbal_lock(q, axes)
    assert locked.all()
    assert (out[:, 2] == 0.0).all()
    assert rotation_distance(q, rc.euler_to_quat(out, axes)).max() < ROUND_TRIP_TOLERANCE
    # the single-item path agrees with the batch path
    for row in range(0, 500, 50):
        single, single_locked = rc.quat_to_euler_with_gimbal_lock(tuple(q[row]), axes)
        assert single_locked is True
        np.testing.assert_allclose(single, out[row], rtol=0, atol=1e-13)


@pytest.mark.parametrize('axes', ALL_AXES)
@pytest.mark.parametrize('offset', [1e-9, -1e-9, 1e-7])
def test_near_gimbal_lock_is_not_locked_and_round_trips(axes, offset):
    rng = np.random.default_rng(6)
    for middle in singular_middles(axes):
        angles = np.column_stack(
            [rng.uniform(-3, 3, 300), np.full(300, middle + offset), rng.uniform(-3, 3, 300)]
        )
        q = rc.euler_to_quat(angles, axes)
        out, locked = rc.quat_to_euler_with_gimbal_lock(q, axes)
        assert not locked.any()
        assert rotation_distance(q, rc.euler_to_quat(out, axes)).max() < ROUND_TRIP_TOLERANCE


def test_gimbal_lock_example_pitch_90():
    # sxyz at pitch +90 deg: only roll - yaw is defined; yaw (third) becomes 0, roll takes it all.
    angles, locked = rc.quat_to_euler_with_gimbal_lock(rc.euler_to_quat((0.1, math.pi / 2, 0.3)))
    assert locked
    np.testing.assert_allclose(angles, (-0.2, math.pi / 2, 0.0), atol=1e-15)
    assert rc.gimbal_lock(rc.euler_to_quat((0.1, 0.2, 0.3))) is False


@pytest.mark.parametrize('axes', ['sxyz', 'rzyx', 'szxz', 'rxyx'])
def test_degrees_are_radians_times_180_over_pi(axes):
    q = random_quats(1000, seed=7)
    np.testing.assert_allclose(
        rc.quat_to_euler(q, axes, degrees=True), np.degrees(rc.quat_to_euler(q, axes)), rtol=1e-15
    )
    deg = rc.quat_to_euler(q, axes, degrees=True)
    assert (
        rotation_distance(q, rc.euler_to_quat(deg, axes, degrees=True)).max()
        < ROUND_TRIP_TOLERANCE
    )
    single = rc.quat_to_euler(tuple(q[0]), axes, degrees=True)
    np.testing.assert_allclose(single, deg[0], rtol=1e-15)


def test_rpy_is_rz_ry_rx():
    roll, pitch, yaw = 0.3, -0.4, 0.7
    rx = Rotation.from_rotvec([roll, 0, 0]).as_matrix()
    ry = Rotation.from_rotvec([0, pitch, 0]).as_matrix()
    rz = Rotation.from_rotvec([0, 0, yaw]).as_matrix()
    np.testing.assert_allclose(rc.euler_to_matrix((roll, pitch, yaw)), rz @ ry @ rx, atol=1e-15)
    np.testing.assert_allclose(
        rc.euler_to_matrix((roll, pitch, yaw), 'rpy'), rz @ ry @ rx, atol=1e-15
    )


def test_errata_second_row_of_the_blog_matrix():
    # The reference's printed entries (2,2) and (2,3) are wrong; the true ones
    # (see shared/reference/README.md).
    m = rc.euler_to_matrix((0.3, -0.4, 0.7))
    assert m[1, 1] == pytest.approx(0.657, abs=5e-4)
    assert m[1, 2] == pytest.approx(-0.466, abs=5e-4)
    x, y, z = 0.3, -0.4, 0.7
    assert m[1, 1] == pytest.approx(
        math.sin(z) * math.sin(y) * math.sin(x) + math.cos(z) * math.cos(x), abs=1e-15
    )
    assert m[1, 2] == pytest.approx(
        math.sin(z) * math.sin(y) * math.cos(x) - math.cos(z) * math.sin(x), abs=1e-15
    )
    # ...and matrix -> Euler inverts it (the reference's formulas return about
    # (-0.417, 0.556, 0.326)).
    np.testing.assert_allclose(rc.matrix_to_euler(m), (0.3, -0.4, 0.7), atol=1e-15)


@pytest.mark.parametrize('axes', ALL_AXES)
def test_single_and_batch_paths_agree(axes):
    q = random_quats(200, seed=8)
    batch = rc.quat_to_euler(q, axes)
    for row in range(200):
        np.testing.assert_allclose(
            rc.quat_to_euler(tuple(q[row]), axes), batch[row], rtol=0, atol=1e-15
        )
        np.testing.assert_allclose(
            rc.quat_to_euler(list(q[row]), axes), batch[row], rtol=0, atol=1e-15
        )
        np.testing.assert_allclose(rc.quat_to_euler(q[row], axes), batch[row], rtol=0, atol=1e-15)
    angles = rc.quat_to_euler(q, axes)
    qb = rc.euler_to_quat(angles, axes)
    for row in range(0, 200, 7):
        np.testing.assert_allclose(
            rc.euler_to_quat(tuple(angles[row]), axes), qb[row], rtol=0, atol=1e-15
        )


def test_euler_to_euler_reexpresses_the_same_rotation():
    angles = np.random.default_rng(9).uniform(-1, 1, size=(100, 3))
    other = rc.euler_to_euler(angles, 'sxyz', 'rzxz')
    assert (
        rotation_distance(rc.euler_to_quat(angles), rc.euler_to_quat(other, 'rzxz')).max()
        < ROUND_TRIP_TOLERANCE
    )
