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

"""Combining rotations (relative, slerp, mean) and compare_orientations, checked against scipy."""

import json
import math

import numpy as np
import pytest
import rotation_converter.core as rc
from scipy.spatial.transform import Rotation, Slerp

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

RNG_SEED = 18
NOISE_DEG = 0.02
MOUNT = Rotation.from_euler('z', -90, degrees=True) * Rotation.from_euler('x', 180, degrees=True)


def random_quats(rng, n):
    return Rotation.random(n, random_state=rng).as_quat()


def angle_deg(q_a, q_b):
    """Angle between rotations, by scipy."""
    return np.degrees((Rotation.from_quat(q_a).inv() * Rotation.from_quat(q_b)).magnitude())


def weave(t):
    """Return a reference turning about every axis: roll, pitch, yaw (rad) over t (s)."""
    return np.column_stack(
        (0.3 * np.sin(0.5 * t), 0.2 * np.sin(0.37 * t + 1.0), 1.5 * np.sin(0.11 * t))
    )


def noisy(rng, rotations, std_deg):
    """Rotations with a random world-frame error of std_deg per axis."""
    noise = Rotation.from_rotvec(np.radians(std_deg) * rng.standard_normal((len(rotations), 3)))
    return noise * rotations


# --- relative, slerp, mean -------------------------------------------------------------------


def test_quat_relative_matches_scipy_and_broadcasts():
    rng = np.random.default_rng(RNG_SEED)
    a, b = random_quats(rng, 50), random_quats(rng, 50)
    d = rc.quat_relative(a, b)
    expected = (Rotation.from_quat(a).inv() * Rotation.from_quat(b)).as_quat()
    assert np.allclose(np.abs(np.einsum('ij,ij->i', d, expected)), 1.0, atol=1e-15)
    assert (d[:, 3] >= 0).all()
    one = rc.quat_relative(a[0], b)
    assert one.shape == (50, 4)
    assert np.allclose(rc.quat_relative(tuple(a[3]), list(b[3])), d[3], atol=0)


def test_quat_angle_is_exact_for_small_and_180_degree_rotations():
    assert rc.quat_angle((0.0, 0.0, 0.0, 1.0)) == 0.0
    assert rc.quat_angle((1.0, 0.0, 0.0, 0.0), degrees=True) == 180.0
    tiny = rc.rotation_vector_to_quat((1e-12, 0.0, 0.0))
    assert math.isclose(rc.quat_angle(tiny), 1e-12, rel_tol=1e-12)
    rng = np.random.default_rng(RNG_SEED)
    q = random_quats(rng, 100)
    assert np.allclose(rc.quat_angle(q), Rotation.from_quat(q).magnitude(), atol=1e-14)


def test_quat_slerp_matches_scipy_on_the_shorter_arc():
    rng = np.random.default_rng(RNG_SEED)
    q0, q1 = random_quats(rng, 200), random_quats(rng, 200)
    f = rng.uniform(0, 1, 200)
    got = rc.quat_slerp(q0, -q1, f)  # -q1: the same rotation; the shorter arc is still taken
    for i in range(200):
        slerp = Slerp([0.0, 1.0], Rotation.from_quat([q0[i], q1[i]]))
        assert angle_deg(got[i], slerp([f[i]]).as_quat()[0]) < 1e-9
    assert np.allclose(rc.quat_slerp(q0, q1, 0.0), rc.quat_canonical(q0), atol=1e-15)
    assert np.allclose(rc.quat_slerp(q0, q1, 1.0), rc.quat_canonical(q1), atol=1e-15)


def test_quat_slerp_of_nearly_equal_rotations_is_exact():
    q0 = rc.rotation_vector_to_quat((0.0, 0.0, 0.0))
    q1 = rc.rotation_vector_to_quat((0.0, 0.0, 1e-10))
    half = rc.quat_slerp(q0, q1, 0.5)
    assert math.isclose(rc.quat_to_rotation_vector(half)[2], 0.5e-10, rel_tol=1e-12)


def test_quat_slerp_at_matches_scipy_over_unsorted_stamps():
    rng = np.random.default_rng(RNG_SEED)
    stamps = np.sort(rng.uniform(0, 10, 40))
    q = random_quats(rng, 40)
    at = rng.uniform(stamps[0], stamps[-1], 300)
    order = rng.permutation(40)
    got = rc.quat_slerp_at(stamps[order], q[order], at)
    expected = Slerp(stamps, Rotation.from_quat(q))(at).as_quat()
    assert max(angle_deg(g, e) for g, e in zip(got, expected)) < 1e-9
    edges = rc.quat_slerp_at(stamps, q, [stamps[0], stamps[-1], stamps[0] - 1e-9, 11.0])
    assert np.allclose(edges[:2], rc.quat_canonical(q[[0, -1]]), atol=1e-15)
    assert np.isnan(edges[2:]).all()
    assert rc.quat_slerp_at(stamps, q, 5.0).shape == (4,)


def test_quat_mean_matches_scipy_with_and_without_weights():
    rng = np.random.default_rng(RNG_SEED)
    center = Rotation.random(random_state=rng)
    spread = Rotation.from_rotvec(0.3 * rng.standard_normal((500, 3)))
    q = (center * spread).as_quat()
    q[::3] *= -1.0  # q and -q count the same
    w = rng.uniform(0, 2, 500)
    assert angle_deg(rc.quat_mean(q), Rotation.from_quat(q).mean().as_quat()) < 1e-9
    assert angle_deg(rc.quat_mean(q, w), Rotation.from_quat(q).mean(w).as_quat()) < 1e-9
    batch = rc.quat_mean(np.stack((q, q[::-1])))
    assert batch.shape == (2, 4)
    assert angle_deg(batch[0], batch[1]) < 1e-9


@pytest.mark.parametrize(
    'weights, needle',
    [([1.0, -1.0], 'non-negative'), ([0.0, 0.0], 'all zero'), ([1.0], 'shape')],
)
def test_quat_mean_rejects_bad_weights(weights, needle):
    with pytest.raises(rc.ConversionError, match=needle):
        rc.quat_mean([(0, 0, 0, 1.0), (0, 0, 1.0, 0)], weights)


def test_combining_never_modifies_the_inputs():
    rng = np.random.default_rng(RNG_SEED)
    q = random_quats(rng, 10)
    stamps = np.arange(10.0)
    keep_q, keep_t = q.copy(), stamps.copy()
    rc.quat_relative(q, q[::-1])
    rc.quat_slerp(q, q[::-1], 0.3)
    rc.quat_slerp_at(stamps, q, [2.5])
    rc.quat_mean(q)
    rc.compare_orientations(stamps, q, stamps, q)
    assert np.array_equal(q, keep_q) and np.array_equal(stamps, keep_t)


# --- compare_orientations: the statistics against an independent computation ------------------


def scipy_comparison(t_ref, q_ref, t_est, q_est, degrees, seq='xyz'):
    """Return what compare_orientations should say for paired samples, by scipy and numpy."""
    r_ref, r_est = Rotation.from_quat(q_ref), Rotation.from_quat(q_est)
    d = r_ref.inv() * r_est
    raw = d.magnitude()
    offset = d.mean()
    residual = r_est * offset.inv() * r_ref.inv()
    euler = residual.as_euler(seq)
    angle = residual.magnitude()
    if degrees:
        raw, euler, angle = np.degrees(raw), np.degrees(euler), np.degrees(angle)
    drift = [np.polyfit(t_est, euler[:, i], 1)[0] * 60.0 for i in range(3)]
    return raw, offset, euler, angle, drift


def check_statistics(stats, values):
    assert math.isclose(stats.rmse, np.sqrt(np.mean(values**2)), rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(stats.mean, np.mean(values), rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(stats.median, np.median(values), rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(stats.max, np.max(values), rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(stats.min, np.min(values), rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(stats.std, np.std(values), rel_tol=1e-7, abs_tol=1e-12)


@pytest.mark.parametrize('degrees', [False, True])
def test_statistics_match_scipy_for_paired_samples(degrees):
    rng = np.random.default_rng(RNG_SEED)
    t = np.arange(0.0, 30.0, 0.05)
    ref = Rotation.from_euler('xyz', weave(t))
    est = noisy(rng, ref * MOUNT, 0.5)
    q_ref, q_est = ref.as_quat(), est.as_quat()
    c = rc.compare_orientations(t, q_ref, t, q_est, degrees=degrees)
    raw, offset, euler, angle, drift = scipy_comparison(t, q_ref, t, q_est, degrees)
    assert c.pairs == len(t)
    assert c.unit == ('deg' if degrees else 'rad')
    np.testing.assert_allclose(c.raw_angle, raw, rtol=1e-9, atol=1e-12)
    check_statistics(c.raw, raw)
    assert angle_deg(c.offset.quaternion, offset.as_quat()) < 1e-9
    assert np.allclose(
        c.offset.euler, offset.as_euler('xyz', degrees=degrees), atol=1e-9
    ) or np.allclose(  # roll +-180 are the same angle
        np.abs(c.offset.euler), np.abs(offset.as_euler('xyz', degrees=degrees)), atol=1e-9
    )
    rotvec = offset.as_rotvec(degrees=degrees)
    assert np.allclose(c.offset.axis * c.offset.angle, rotvec, atol=1e-9)
    np.testing.assert_allclose(c.residual_euler, euler, atol=1e-12)
    np.testing.assert_allclose(c.residual_angle, angle, rtol=1e-9, atol=1e-12)
    for column, name in enumerate(('roll', 'pitch', 'yaw')):
        check_statistics(c.residual[name], euler[:, column])
        assert math.isclose(c.drift[name], drift[column], rel_tol=1e-6, abs_tol=1e-12)
    check_statistics(c.residual['angle'], angle)
    assert math.isclose(c.offset.spread, np.sqrt(np.mean(angle**2)), rel_tol=1e-9)


def test_other_axes_name_the_angles_and_convert_with_them():
    rng = np.random.default_rng(RNG_SEED)
    t = np.arange(0.0, 10.0, 0.1)
    ref = Rotation.from_euler('xyz', weave(t))
    est = noisy(rng, ref * MOUNT, 1.0)
    c = rc.compare_orientations(t, ref.as_quat(), t, est.as_quat(), axes='rzyx')
    _raw, _offset, euler, _angle, _drift = scipy_comparison(
        t, ref.as_quat(), t, est.as_quat(), False, 'ZYX'
    )
    assert c.angle_names == ('yaw', 'pitch', 'roll') and c.axes == 'rzyx'
    np.testing.assert_allclose(c.residual_euler, euler, atol=1e-12)
    assert set(c.as_dict()['residual']) == {'yaw', 'pitch', 'roll', 'angle'}


# --- known truth --------------------------------------------------------------------------------


def test_interpolated_mounting_offset_is_recovered_to_a_hundredth_of_a_degree():
    """Ref 30 Hz, IMU 200 Hz: R_imu = R_ref R_off, R_off = Rz(-90) Rx(180), noise 0.02 deg."""
    rng = np.random.default_rng(RNG_SEED)
    t_ref = np.arange(0.0, 60.0, 1 / 30)
    t_imu = np.arange(0.0025, 60.0, 1 / 200)
    ref = Rotation.from_euler('xyz', weave(t_ref))
    truth = Rotation.from_euler('xyz', weave(t_imu))
    imu = noisy(rng, truth * MOUNT, NOISE_DEG)
    c = rc.compare_orientations(
        t_ref, ref.as_quat(), t_imu, imu.as_quat(), interpolate=True, max_gap=0.05, degrees=True
    )
    assert angle_deg(c.offset.quaternion, MOUNT.as_quat()) < 0.01
    assert np.allclose(np.abs(c.offset.euler), (180.0, 0.0, 90.0), atol=0.01)
    noise_rms = NOISE_DEG * math.sqrt(3)  # three axes of NOISE_DEG each
    # slerp between 30 Hz samples of a smooth motion adds far less than the noise
    assert 0.9 * noise_rms < c.residual['angle'].rmse < 1.1 * noise_rms
    assert math.isclose(c.raw.mean, 180.0, abs_tol=0.1)  # Rz(-90) Rx(180) is a half turn


def test_yaw_drift_is_reported_within_two_percent():
    """A planar run, the estimate's yaw drifting 0.5 deg/min over 2 minutes, with noise."""
    rng = np.random.default_rng(RNG_SEED)
    t = np.arange(0.0, 120.0, 0.02)
    yaw = 2.0 * np.sin(0.05 * t)
    drift = np.radians(0.5 / 60.0) * t
    ref = Rotation.from_euler('z', yaw[:, None])
    est = noisy(rng, Rotation.from_euler('z', (yaw + drift)[:, None]) * MOUNT, NOISE_DEG)
    c = rc.compare_orientations(t, ref.as_quat(), t + 0.001, est.as_quat(), degrees=True)
    assert c.pairs == len(t)
    assert math.isclose(c.drift['yaw'], 0.5, rel_tol=0.02)
    assert abs(c.drift['roll']) < 0.01 and abs(c.drift['pitch']) < 0.01


def test_nees_is_three_for_honest_covariances_and_scales_with_them():
    rng = np.random.default_rng(RNG_SEED)
    t = np.arange(0.0, 200.0, 0.01)
    truth = Rotation.from_euler('xyz', weave(t))
    std_ref, std_est = np.radians([0.2, 0.2, 0.5]), np.radians([0.1, 0.3, 1.0])
    ref = Rotation.from_rotvec(std_ref * rng.standard_normal((len(t), 3))) * truth
    est = Rotation.from_rotvec(std_est * rng.standard_normal((len(t), 3))) * truth * MOUNT
    cov_ref = np.broadcast_to(np.diag(std_ref**2), (len(t), 3, 3))
    cov_est = np.broadcast_to(np.diag(std_est**2).reshape(9), (len(t), 9))
    c = rc.compare_orientations(
        t, ref.as_quat(), t, est.as_quat(), cov_ref=cov_ref, cov_est=cov_est
    )
    assert 2.9 < c.nees_stats.mean < 3.1
    assert c.as_dict()['nees']['pairs'] == len(t)
    inflated = rc.compare_orientations(
        t, ref.as_quat(), t, est.as_quat(), cov_ref=4 * cov_ref, cov_est=4 * cov_est
    )
    assert math.isclose(inflated.nees_stats.mean, c.nees_stats.mean / 4, rel_tol=1e-9)
    marked = np.array(cov_est)
    marked[::2, 0] = -1.0  # "no estimate": left out
    half = rc.compare_orientations(
        t, ref.as_quat(), t, est.as_quat(), cov_ref=cov_ref, cov_est=marked
    )
    assert np.isnan(half.nees[::2]).all() and np.isfinite(half.nees[1::2]).all()
    assert rc.compare_orientations(t, ref.as_quat(), t, est.as_quat()).nees is None


# --- pairing: exact counts on hand-made stamps ----------------------------------------------


IDENTITY = (0.0, 0.0, 0.0, 1.0)


def counts(**nonzero):
    """Return unpaired counts: every reason, zero unless given."""
    return {reason: nonzero.get(reason, 0) for reason in rc.UNPAIRED_REASONS}


def quats(n):
    return np.tile(IDENTITY, (n, 1))


def test_nearest_pairing_counts_are_exact():
    # reference (fewer samples) leads: 0.0 pairs with 0.004, 1.0 with 1.009 (1.011 is further),
    # 2.0 has its nearest 2.02 beyond 0.01 s, 5.0 is after the estimate ends.
    t_ref = np.array([0.0, 1.0, 2.0, 5.0])
    t_est = np.array([0.004, 0.5, 1.009, 1.011, 2.02, 3.0])
    c = rc.compare_orientations(t_ref, quats(4), t_est, quats(6), max_gap=0.01)
    assert c.pairs == 2
    assert c.t_ref.tolist() == [0.0, 1.0] and c.t_est.tolist() == [0.004, 1.009]
    assert c.unpaired == {
        'reference': counts(outside_overlap=1, beyond_max_gap=1),
        'estimate': counts(not_used=4),
    }


def test_nearest_pairing_lets_the_source_with_fewer_samples_lead_and_drops_nan_rows():
    t_ref = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    t_est = np.array([0.101, 0.305, 0.199])  # unsorted
    q_est = quats(3)
    q_est[1] = np.nan  # an invalid sample
    c = rc.compare_orientations(t_ref, quats(5), t_est, q_est, max_gap=0.002)
    assert c.pairs == 2
    assert c.t_est.tolist() == [0.101, 0.199] and c.t_ref.tolist() == [0.1, 0.2]
    assert c.unpaired['estimate'] == counts(invalid=1)
    assert c.unpaired['reference']['not_used'] == 3


def test_nearest_pairing_takes_the_earlier_on_a_tie_and_may_reuse_a_sample():
    c = rc.compare_orientations([1.0], quats(1), [0.5, 1.5], quats(2), max_gap=1.0)
    assert c.t_est.tolist() == [0.5]
    reused = rc.compare_orientations([0.0, 0.002], quats(2), [0.001, 5.0], quats(2))
    assert reused.t_est.tolist() == [0.001, 0.001]
    assert reused.unpaired['estimate'] == counts(not_used=1)


def test_interpolated_pairing_counts_are_exact():
    # reference at 0, 0.1, 0.2, then a dropout to 0.5; estimates before, inside, in the gap,
    # on a sample, after.
    t_ref = np.array([0.0, 0.1, 0.2, 0.5, 0.6])
    yaw = np.radians([0.0, 10.0, 20.0, 50.0, 60.0])
    q_ref = rc.euler_to_quat(np.column_stack((0 * yaw, 0 * yaw, yaw)))
    t_est = np.array([-0.05, 0.05, 0.15, 0.3, 0.5, 0.7])
    q_est = rc.euler_to_quat(np.column_stack((0 * t_est, 0 * t_est, np.radians(100 * t_est))))
    c = rc.compare_orientations(t_ref, q_ref, t_est, q_est, interpolate=True, max_gap=0.15)
    assert c.pairs == 3
    assert c.t_est.tolist() == [0.05, 0.15, 0.5] and c.t_ref.tolist() == c.t_est.tolist()
    assert np.allclose(c.raw_angle, 0.0, atol=1e-12)  # yaw is linear in time: slerp is exact
    assert c.unpaired == {
        'reference': counts(not_used=1),
        'estimate': counts(outside_overlap=2, beyond_max_gap=1),
    }


@pytest.mark.parametrize(
    't_est, interpolate, needle',
    [
        ([10.0, 11.0], False, 'no overlap in time'),
        ([0.5, 0.55], False, r'no pair within max_gap 0.01 s \(the closest is 0.45 s\)'),
        ([0.5, 0.55], True, r'at most max_gap 0.01 s apart \(.* are 1 s apart or more\)'),
    ],
)
def test_no_pair_is_a_clear_error(t_est, interpolate, needle):
    with pytest.raises(rc.ConversionError, match=needle):
        rc.compare_orientations(
            [0.0, 1.0], quats(2), t_est, quats(2), interpolate=interpolate, max_gap=0.01
        )


@pytest.mark.parametrize(
    'kwargs, needle',
    [
        ({'t_ref': [0.0, math.nan]}, 'must be finite'),
        ({'q_ref': quats(3)}, r'shape \(N, 4\) with N = 2'),
        ({'q_ref': [IDENTITY, (0, 0, 0, 2.0)]}, 'not within'),
        ({'max_gap': -1.0}, 'max_gap must be'),
        ({'axes': 'abc'}, 'unknown Euler axes'),
        ({'q_ref': np.full((2, 4), np.nan)}, 'reference has no valid sample'),
    ],
)
def test_bad_input_names_the_problem(kwargs, needle):
    args = {'t_ref': [0.0, 1.0], 'q_ref': quats(2), 't_est': [0.0, 1.0], 'q_est': quats(2)}
    args.update(kwargs)
    options = {key: args.pop(key) for key in ('max_gap', 'axes') if key in args}
    with pytest.raises(rc.ConversionError, match=needle):
        rc.compare_orientations(**args, **options)


def test_repeated_stamps_keep_the_first_sample_and_are_counted():
    t_ref = np.array([0.0, 0.1, 0.1, 0.2])
    q_ref = rc.euler_to_quat([(0, 0, 0), (0, 0, 0), (0, 0, 3.0), (0, 0, 0)])
    c = rc.compare_orientations(t_ref, q_ref, [0.1, 0.2], quats(2))
    assert c.pairs == 2 and np.allclose(c.raw_angle, 0.0)
    assert c.unpaired['reference']['repeated_stamp'] == 1


def test_reports_are_python_numbers_and_numpy_arrays():
    """The types of a Comparison: floats, ints, str, dicts of them, float64 arrays per pair."""
    t = [0.0, 1.0, 2.0]
    c = rc.compare_orientations(t, quats(3), t, quats(3))
    assert type(c.pairs) is int and type(c.max_gap) is float and type(c.offset.angle) is float
    assert all(type(v) is float for v in (*c.raw, c.offset.spread, *c.drift.values()))
    assert all(type(n) is int for side in c.unpaired.values() for n in side.values())
    for array in (c.t_ref, c.t_est, c.raw_angle, c.residual_euler, c.offset.quaternion):
        assert type(array) is np.ndarray and array.dtype == np.float64
    assert c.residual_euler.shape == (3, 3) and c.offset.euler.shape == (3,)
    assert all(type(v) is float for v in rc.statistics(np.arange(4)))
    assert json.loads(json.dumps(c.as_dict()))['pairs'] == 3
