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

"""``rotation_converter compare``: generated bags with known truth, outputs, errors, real bags."""

import csv
import json
import math
from pathlib import Path
import subprocess
import sys

from bag_helpers import (
    header,
    imu as imu_message,
    listing,
    one_line_error,
    pose,
    require_realbags,
    T,
    write_bag,
)
from conftest import installed_command, REPO_ROOT
import numpy as np
import pyarrow.parquet as pq
from scipy.spatial.transform import Rotation

TOOL = Path(REPO_ROOT) / 'tools' / 'mounted_imu_bag.py'
MOUNT = Rotation.from_euler('z', -90, degrees=True) * Rotation.from_euler('x', 180, degrees=True)
BASE = 1_700_000_000
NS = 1_000_000_000
NOISE_DEG = 0.02


def run_compare(*args, timeout=300):
    return subprocess.run(
        [*installed_command('rotation_converter'), 'compare', *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def make_tool_bag(path, *options):
    result = subprocess.run(
        [sys.executable, str(TOOL), str(path), *options], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    return path


def compare_json(tmp_path, bag, *args):
    out = tmp_path / 'summary.json'
    result = run_compare(bag, *args, '--json', out)
    assert result.returncode == 0, result.stderr
    return json.loads(out.read_text()), result.stdout


def stamped_pose(ns, q, frame='odom'):
    return T['geometry_msgs/msg/PoseStamped'](header=header(*divmod(ns, NS), frame), pose=pose(q))


def imu(ns, q):
    return imu_message(header(*divmod(ns, NS), 'imu_link'), q, types=T)


def tf_message(ns, frames):
    transforms = []
    for child, q in frames.items():
        transforms.append(
            T['geometry_msgs/msg/TransformStamped'](
                header=header(*divmod(ns, NS), 'odom'),
                child_frame_id=child,
                transform=T['geometry_msgs/msg/Transform'](
                    translation=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0),
                    rotation=T['geometry_msgs/msg/Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3]),
                ),
            )
        )
    return T['tf2_msgs/msg/TFMessage'](transforms=transforms)


# --- known truth: the mounting offset, the noise level, the drift, the NEES ----------------------


def test_mounting_offset_is_recovered_to_a_hundredth_of_a_degree(tmp_path):
    """Odometry 30 Hz, IMU 200 Hz, R_imu = R_odom Rz(-90) Rx(180), 0.02 deg noise, interpolated."""
    bag = make_tool_bag(tmp_path / 'mounted', '--drift', '0')
    summary, stdout = compare_json(
        tmp_path, bag, '--reference', '/odom', '--estimate', '/imu', '--interpolate',
        '--max-gap', '0.05', '--degrees', '--nees',
    )
    offset = Rotation.from_quat(summary['offset']['quaternion'])
    assert np.degrees((offset.inv() * MOUNT).magnitude()) < 0.01
    assert abs(abs(summary['offset']['euler']['roll']) - 180.0) < 0.01
    assert abs(summary['offset']['euler']['pitch']) < 0.01
    assert abs(summary['offset']['euler']['yaw'] + 90.0) < 0.01
    noise_rms = NOISE_DEG * math.sqrt(3)
    assert 0.9 * noise_rms < summary['residual']['angle']['rmse'] < 1.1 * noise_rms
    assert math.isclose(summary['offset']['spread'], summary['residual']['angle']['rmse'])
    for name in ('roll', 'pitch', 'yaw'):
        assert 0.9 * NOISE_DEG < summary['residual'][name]['std'] < 1.1 * NOISE_DEG
    # every IMU sample inside the odometry's time range is paired
    assert summary['pairs'] == 23993 and summary['unpaired']['estimate']['outside_overlap'] == 7
    assert summary['unit'] == 'deg' and summary['axes'] == 'sxyz'
    assert summary['reference']['time'] == summary['estimate']['time'] == 'header_stamp'
    # the IMU claims (0.02 deg)^2 per axis, the odometry almost nothing: honest
    assert 2.8 < summary['nees']['mean'] < 3.2
    assert stdout.startswith(
        'estimate = reference rotated by roll 180.00, pitch 0.00, yaw -90.00 deg'
    )


def test_yaw_drift_of_a_planar_run_is_reported_within_two_percent(tmp_path):
    """A planar run of 2 minutes, the IMU's yaw drifting by 0.5 deg/min, nearest pairing."""
    rng = np.random.default_rng(18)
    t_ref = np.arange(0.0, 120.0, 1 / 30)
    t_imu = np.arange(0.0, 120.0, 1 / 200)
    ref_ns = (BASE * NS + np.round(t_ref * NS).astype(np.int64)).tolist()
    imu_ns = (BASE * NS + np.round(t_imu * NS).astype(np.int64)).tolist()
    yaw = lambda t: 1.0 * np.sin(2 * np.pi * t / 30.0)  # noqa: E731
    q_ref = Rotation.from_euler('z', yaw(t_ref)[:, None]).as_quat()
    drift = np.radians(0.5) * t_imu / 60.0
    noise = Rotation.from_rotvec(np.radians(NOISE_DEG) * rng.standard_normal((len(t_imu), 3)))
    q_imu = (noise * Rotation.from_euler('z', (yaw(t_imu) + drift)[:, None]) * MOUNT).as_quat()
    messages = [('/pose', 'geometry_msgs/msg/PoseStamped', ns, stamped_pose(ns, q))
                for ns, q in zip(ref_ns, q_ref.tolist())]
    messages += [('/imu', 'sensor_msgs/msg/Imu', ns, imu(ns, q))
                 for ns, q in zip(imu_ns, q_imu.tolist())]
    messages.sort(key=lambda m: m[2])
    bag = write_bag(tmp_path / 'planar', 'sqlite3', messages)
    summary, stdout = compare_json(
        tmp_path, bag, '--reference', '/pose', '--estimate', '/imu', '--degrees'
    )
    assert math.isclose(summary['drift']['yaw'], 0.5, rel_tol=0.02)
    assert summary['drift_unit'] == 'deg/min'
    assert summary['pairs'] == len(t_ref)
    assert 'yaw drift +0.50 deg/min' in stdout


# --- pairing on hand-made stamps --------------------------------------------------------------


def counts(**nonzero):
    reasons = ('invalid', 'repeated_stamp', 'outside_overlap', 'beyond_max_gap', 'not_used')
    return {reason: nonzero.get(reason, 0) for reason in reasons}


def hand_made_bag(tmp_path):
    """Write /pose at 0, 1, 2, 5 s and /imu at 0.004, 0.5, 1.009, 1.011, 2.02, 3 s."""
    identity = (0.0, 0.0, 0.0, 1.0)
    ref = [0, 1_000_000_000, 2_000_000_000, 5_000_000_000]
    est = [4_000_000, 500_000_000, 1_009_000_000, 1_011_000_000, 2_020_000_000, 3_000_000_000]
    messages = [('/pose', 'geometry_msgs/msg/PoseStamped', BASE * NS + ns,
                 stamped_pose(BASE * NS + ns, identity)) for ns in ref]
    messages += [('/imu', 'sensor_msgs/msg/Imu', BASE * NS + ns, imu(BASE * NS + ns, identity))
                 for ns in est]
    messages.sort(key=lambda m: m[2])
    return write_bag(tmp_path / 'hand_made', 'sqlite3', messages)


def test_nearest_pairing_counts_pairs_and_unpaired_samples_exactly(tmp_path):
    bag = hand_made_bag(tmp_path)
    table = tmp_path / 'pairs.csv'
    summary, _ = compare_json(
        tmp_path, bag, '--reference', '/pose', '--estimate', '/imu', '--csv', table
    )
    assert summary['pairs'] == 2
    assert summary['unpaired'] == {
        'reference': counts(outside_overlap=1, beyond_max_gap=1),
        'estimate': counts(not_used=4),
    }
    with open(table, newline='') as stream:
        rows = list(csv.DictReader(stream))
    assert [(r['reference_stamp'], r['estimate_stamp']) for r in rows] == [
        ('1700000000.000000000', '1700000000.004000000'),
        ('1700000001.000000000', '1700000001.009000000'),
    ]
    assert list(rows[0]) == [
        'reference_stamp', 'estimate_stamp', 'raw_angle', 'residual_roll', 'residual_pitch',
        'residual_yaw', 'residual_angle',
    ]
    wider, _ = compare_json(
        tmp_path, bag, '--reference', '/pose', '--estimate', '/imu', '--max-gap', '0.5'
    )
    assert wider['pairs'] == 3 and wider['unpaired']['reference'] == counts(outside_overlap=1)


def test_a_source_with_empty_headers_is_paired_by_receive_time(tmp_path):
    identity = (0.0, 0.0, 0.0, 1.0)
    messages = []
    for i in range(20):
        ns = BASE * NS + i * 100_000_000
        msg = stamped_pose(0, identity)  # header stamp 0: the driver left it empty
        messages.append(('/pose', 'geometry_msgs/msg/PoseStamped', ns, msg))
        messages.append(('/imu', 'sensor_msgs/msg/Imu', ns + 1_000_000, imu(ns, identity)))
    bag = write_bag(tmp_path / 'empty_headers', 'sqlite3', messages)
    summary, _ = compare_json(tmp_path, bag, '--reference', '/pose', '--estimate', '/imu')
    assert summary['reference']['time'] == 'receive_time'
    assert summary['estimate']['time'] == 'header_stamp'
    assert summary['pairs'] == 20


# --- outputs: CSV, Parquet, plot, against an independent computation -------------------------


def test_tables_hold_one_row_per_pair_checked_against_scipy(tmp_path):
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 10.0, 0.1)
    ns = (BASE * NS + np.round(t * NS).astype(np.int64)).tolist()
    ref = Rotation.random(len(t), random_state=rng)
    est = Rotation.from_rotvec(0.05 * rng.standard_normal((len(t), 3))) * ref * MOUNT
    messages = [('/pose', 'geometry_msgs/msg/PoseStamped', n, stamped_pose(n, q))
                for n, q in zip(ns, ref.as_quat().tolist())]
    messages += [('/imu', 'sensor_msgs/msg/Imu', n + 2_000_000, imu(n + 2_000_000, q))
                 for n, q in zip(ns, est.as_quat().tolist())]
    bag = write_bag(tmp_path / 'random', 'mcap', sorted(messages, key=lambda m: m[2]))
    out = {name: tmp_path / f'pairs.{name}' for name in ('csv', 'parquet', 'png', 'json')}
    result = run_compare(
        bag, '--reference', '/pose', '--estimate', '/imu', '--axes', 'rzyx', '--csv', out['csv'],
        '--parquet', out['parquet'], '--plot', out['png'], '--json', out['json'],
    )
    assert result.returncode == 0, result.stderr
    table = pq.read_table(out['parquet']).to_pydict()
    d = ref.inv() * est
    offset = d.mean()
    residual = est * offset.inv() * ref.inv()
    np.testing.assert_allclose(table['raw_angle'], d.magnitude(), rtol=1e-9)
    np.testing.assert_allclose(table['residual_angle'], residual.magnitude(), rtol=1e-9)
    euler = residual.as_euler('ZYX')
    for column, name in enumerate(('yaw', 'pitch', 'roll')):
        np.testing.assert_allclose(table[f'residual_{name}'], euler[:, column], atol=1e-12)
    stamps = [s.value for s in pq.read_table(out['parquet']).column('estimate_stamp')]
    assert stamps == [n + 2_000_000 for n in ns]
    with open(out['csv'], newline='') as stream:
        rows = list(csv.DictReader(stream))
    assert [float(r['raw_angle']) for r in rows] == table['raw_angle']
    summary = json.loads(out['json'].read_text())
    assert math.isclose(summary['raw']['angle']['rmse'], np.sqrt(np.mean(d.magnitude() ** 2)))
    assert math.isclose(summary['raw']['angle']['std'], np.std(d.magnitude()), rel_tol=1e-9)
    assert set(summary['residual']) == {'yaw', 'pitch', 'roll', 'angle'}
    assert set(summary['residual']['yaw']) == {'rmse', 'mean', 'median', 'max', 'min', 'std'}
    assert out['png'].read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_tf_child_frames_are_sources(tmp_path):
    yaw = np.radians(np.arange(50.0))
    base = Rotation.from_euler('z', yaw[:, None])
    camera = base * Rotation.from_euler('y', 30, degrees=True)
    messages = []
    for i, (qb, qc) in enumerate(zip(base.as_quat().tolist(), camera.as_quat().tolist())):
        ns = BASE * NS + i * 50_000_000
        frames = {'base_link': qb, 'camera': qc}
        messages.append(('/tf', 'tf2_msgs/msg/TFMessage', ns, tf_message(ns, frames)))
        messages.append(('/pose', 'geometry_msgs/msg/PoseStamped', ns, stamped_pose(ns, qb)))
    bag = write_bag(tmp_path / 'tf', 'sqlite3', messages)
    summary, _ = compare_json(
        tmp_path, bag, '--reference', '/tf:base_link', '--estimate', '/tf:camera', '--degrees'
    )
    assert summary['pairs'] == 50
    assert np.allclose(list(summary['offset']['euler'].values()), [0.0, 30.0, 0.0], atol=1e-9)
    assert summary['estimate']['child_frame'] == 'camera'
    same, _ = compare_json(tmp_path, bag, '--reference', '/pose', '--estimate', '/tf:base_link')
    assert same['raw']['angle']['max'] < 1e-12
    result = run_compare(bag, '--reference', '/tf', '--estimate', '/pose')
    one_line_error(result, '--reference /tf', 'choose a child frame as /tf:CHILD', 'base_link')
    result = run_compare(bag, '--reference', '/tf:nope', '--estimate', '/pose')
    one_line_error(result, "no child frame 'nope' on /tf", 'base_link, camera')


# --- bad input: one line, exit status 2, nothing written -------------------------------------


def test_bad_input_is_one_line_and_exit_status_2(tmp_path):
    bag = hand_made_bag(tmp_path)
    out = tmp_path / 'out'
    out.mkdir()
    json_out = out / 'summary.json'
    cases = [
        (('--reference', '/nope', '--estimate', '/imu'), ("no topic '/nope'", '--reference')),
        (('--reference', '/pose', '--estimate', '/imu', '--max-gap', '0.001'),
         ('no pair within --max-gap 0.001 s', 'the closest is 0.004 s')),
        (('--reference', '/pose:pose.position', '--estimate', '/imu'),
         ('--reference /pose:pose.position', "'pose.position' leads to a geometry_msgs/msg/Poi")),
        (('--reference', '/pose', '--estimate', '/imu', '--axes', 'qqq'), ('unknown Euler axes',)),
        (('--reference', '/pose', '--estimate', '/imu', '--max-gap', '-1'), ('--max-gap must',)),
        (('--reference', '/pose', '--estimate', '/imu', '--nees'),
         ('--nees', 'geometry_msgs/msg/PoseStamped', 'no rotational covariance')),
    ]
    for args, needles in cases:
        one_line_error(run_compare(bag, *args, '--json', json_out), *needles)
    assert listing(out) == []
    late = [('/late', 'geometry_msgs/msg/PoseStamped', (BASE + 100) * NS,
             stamped_pose((BASE + 100) * NS, (0.0, 0.0, 0.0, 1.0)))]
    two = write_bag(tmp_path / 'late', 'sqlite3', late + [
        ('/pose', 'geometry_msgs/msg/PoseStamped', BASE * NS,
         stamped_pose(BASE * NS, (0.0, 0.0, 0.0, 1.0)))])
    one_line_error(
        run_compare(two, '--reference', '/pose', '--estimate', '/late'), 'no overlap in time'
    )
    one_line_error(
        run_compare(bag, '--reference', '/pose', '--estimate', '/imu', '--json', bag / 'x.json'),
        '--json',
    )


# --- real bags -------------------------------------------------------------------------------


def real(path):
    return require_realbags() / path


def test_real_odometry_against_its_tf_frame_agrees(tmp_path):
    """walker_bot (Gazebo TurtleBot3, ROS 2 Humble): /odom and /tf:base_footprint are one pose."""
    summary, _ = compare_json(
        tmp_path, real('walker_bot/bag_list'), '--reference', '/odom', '--estimate',
        '/tf:base_footprint', '--degrees',
    )
    assert summary['pairs'] == 590
    assert summary['raw']['angle']['max'] < 1e-6
    assert summary['estimate']['child_frame'] == 'base_footprint'
    imu, _ = compare_json(
        tmp_path, real('walker_bot/bag_list'), '--reference', '/odom', '--estimate', '/imu',
        '--degrees',
    )
    assert imu['offset']['spread'] < 0.015 and imu['offset']['axis_angle']['angle'] < 0.015


def test_real_imu_against_wheel_odometry(tmp_path):
    """robot_localization test1 (a real Husky, ROS 1): the IMU's yaw against the odometry's."""
    summary, stdout = compare_json(
        tmp_path, real('robot_localization/test1.bag'), '--reference',
        '/husky_velocity_controller/odom', '--estimate', '/imu/data', '--degrees',
    )
    assert summary['pairs'] > 1000
    assert math.isfinite(summary['drift']['yaw'])
    assert summary['reference']['type'] == 'nav_msgs/msg/Odometry'
    assert stdout.startswith('estimate = reference rotated by ')
    # no constant rotation explains the difference, and the summary says so
    assert 11.5 < summary['offset']['spread'] < 12.0
    assert 'note: the pairs spread by 11.72 deg around the offset' in stdout
