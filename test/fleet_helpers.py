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
Shared by the fleet tests: a small fleet of generated bags in mixed storages, commands.

A fleet folder ``fleet/`` holds, per robot, bags in sqlite3, mcap and ROS 1
storage (names that need escaping among them) and one corrupt bag; each bag
has Imu, PoseStamped and TF topics with stamps that a float would lose.
"""

import hashlib
import json
from pathlib import Path
import shutil
import subprocess
import sys

from bag_helpers import header, imu, pose, quat, STORE, T, vec, write_bag
from conftest import installed_command, run_installed, wait_for
import numpy as np
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq
from rosbags.rosbag1 import Writer as Writer1
from rosbags.typesys import get_typestore, Stores

BASE_SEC = 1_700_000_000
ROS1_STORE = get_typestore(Stores.ROS1_NOETIC)
# bag name (relative to the fleet folder's parent) -> storage
FLEET_BAGS = {
    'fleet/robot1/drive_sqlite': 'sqlite3',
    'fleet/robot1/drive.bag': 'ros1',
    'fleet/robot2/drive=2 50%': 'mcap',
    'fleet/robot2/drive_mcap': 'mcap',
}
CORRUPT_BAG = 'fleet/robot2/broken'
DASK = str(Path(sys.executable).parent / 'dask')
START_SECONDS = 60


def quaternions(count, seed):
    """Return unit quaternions in x, y, z, w order, with a NaN and a zero one (bad samples)."""
    q = np.random.default_rng(seed).normal(size=(count, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    if count > 3:
        q[1] = np.nan
        q[2] = 0.0
    return q


def ros2_messages(count, seed):
    """(topic, type, receive ns, message) of one generated ROS 2 bag."""
    out = []
    qs = quaternions(count, seed)
    for i, q in enumerate(qs):
        receive = (BASE_SEC + i) * 10**9 + 123_456_789
        stamp = header(BASE_SEC + i, 5 + i % 7, 'imu_link')
        out.append(('/imu', 'sensor_msgs/msg/Imu', receive, imu(stamp, q, types=T)))
        frame = 'map,odom' if i % 3 == 0 else 'map'  # a comma: a quoted CSV field
        out.append(
            (
                '/pose',
                'geometry_msgs/msg/PoseStamped',
                receive + 1,
                T['geometry_msgs/msg/PoseStamped'](
                    header=header(BASE_SEC + i, 7, frame), pose=pose(q)
                ),
            )
        )
        if i % 2 == 0:
            transform = T['geometry_msgs/msg/TransformStamped'](
                header=header(BASE_SEC + i, 9, 'odom'),
                child_frame_id='base_link',
                transform=T['geometry_msgs/msg/Transform'](
                    translation=vec((1.0, 2.0, 3.0)), rotation=quat(qs[(i + 1) % len(qs)])
                ),
            )
            out.append(
                (
                    '/tf',
                    'tf2_msgs/msg/TFMessage',
                    receive + 2,
                    T['tf2_msgs/msg/TFMessage'](transforms=[transform]),
                )
            )
    return out


def write_ros1_bag(path, count, seed):
    """Write a ROS 1 bag with one Imu topic."""
    types = ROS1_STORE.types
    with Writer1(path) as writer:
        conn = writer.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=ROS1_STORE)
        for i, q in enumerate(quaternions(count, seed)):
            stamp = types['std_msgs/msg/Header'](
                seq=i,
                stamp=types['builtin_interfaces/msg/Time'](sec=BASE_SEC + i, nanosec=3),
                frame_id='imu',
            )
            raw = ROS1_STORE.serialize_ros1(imu(stamp, q, types=types), 'sensor_msgs/msg/Imu')
            writer.write(conn, (BASE_SEC + i) * 10**9 + 1, bytes(raw))
    return path


def write_large_imu_bag(path, messages, storage='sqlite3', seed=0):
    """Write a ROS 2 bag of ``messages`` Imu messages (1000 distinct ones, cycled)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    qs = quaternions(1000, seed)
    raws = [
        bytes(
            STORE.serialize_cdr(
                imu(header(BASE_SEC, i, 'imu_link'), q, types=T), 'sensor_msgs/msg/Imu'
            )
        )
        for i, q in enumerate(qs)
    ]
    with Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()]) as writer:
        conn = writer.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=STORE)
        for i in range(messages):
            writer.write(conn, BASE_SEC * 10**9 + i * 1000, raws[i % len(raws)])
    return path


def make_large_fleet(root, bags, messages):
    """``root/fleet``: ``bags`` Imu bags of ``messages`` messages, sqlite3 and mcap, two robots."""
    fleet = root / 'fleet'
    for index in range(bags):
        folder = fleet / f'robot{index % 2}'
        folder.mkdir(parents=True, exist_ok=True)
        storage = 'mcap' if index % 2 else 'sqlite3'
        write_large_imu_bag(folder / f'drive_{index}', messages, storage, seed=index)
    return fleet


def make_fleet(root, count=40):
    """Write the fleet folder ``root/fleet`` (FLEET_BAGS and CORRUPT_BAG); return it."""
    for index, (name, storage) in enumerate(FLEET_BAGS.items()):
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if storage == 'ros1':
            write_ros1_bag(path, count, seed=index)
        else:
            write_bag(path, storage, ros2_messages(count, seed=index))
    broken = write_bag(root / CORRUPT_BAG, 'mcap', ros2_messages(count, seed=99))
    data = next(broken.glob('*.mcap'))
    data.write_bytes(data.read_bytes()[: data.stat().st_size // 2])
    return root / 'fleet'


def run_cli(*args, timeout=300):
    """``rotation_converter ARGS`` (the installed executable) as a subprocess."""
    return run_installed('rotation_converter', *args, timeout=timeout)


def fleet_command(*args):
    """Return the argv of ``rotation_converter fleet ARGS``."""
    return [*installed_command('rotation_converter'), 'fleet', *map(str, args)]


def converted_files(fleet, out, *options):
    """Run the fleet command on ``fleet`` (must exit 0); return dataset_files of its dataset."""
    result = run_cli('fleet', fleet, '--out', out, *options)
    assert result.returncode == 0, result.stderr
    return dataset_files(out)


def dataset_files(out):
    """Return {relative path: sha256} of every file of a dataset folder (hidden ones too)."""
    found = {}
    for path in sorted(Path(out).rglob('*')):
        if path.is_file():
            relative = path.relative_to(out).as_posix()
            found[relative] = hashlib.sha256(path.read_bytes()).hexdigest()
    return found


def hidden_files(out):
    """Names starting with '.' anywhere in the dataset folder (temporaries)."""
    return list(Path(out).rglob('.*'))


def read_hive(out):
    """Read the dataset as pyarrow does (partitioning='hive'), dictionaries as plain strings."""
    table = ds.dataset(str(out), partitioning='hive', format='parquet').to_table()
    return plain(table)


def plain(table):
    """Cast dictionary columns to strings (dictionaries differ from file to file)."""
    columns = {}
    for name in table.column_names:
        column = table.column(name)
        if pa.types.is_dictionary(column.type):
            column = column.cast(pa.string())
        columns[name] = column
    return pa.table(columns)


def bag_parquet(bag, out_file, *options):
    """Return the ``bag`` command's --parquet table of one bag (dictionaries as strings)."""
    result = run_cli('bag', bag, '--parquet', out_file, '--quiet', *options)
    assert result.returncode == 0, result.stderr
    return plain(pq.read_table(out_file))


def rows_of(table, **equal):
    """Return the rows whose columns equal the given values, in order, without those columns."""
    mask = None
    for name, value in equal.items():
        this = np.asarray(table.column(name).to_pylist(), dtype=object) == value
        mask = this if mask is None else mask & this
    return table.filter(pa.array(mask)).drop_columns(list(equal))


def assert_tables_equal(a, b):
    """Assert the same columns, types and values (NaN equal to NaN), in the same order."""
    assert a.schema.names == b.schema.names
    assert a.num_rows == b.num_rows
    for name in a.schema.names:
        x, y = a.column(name), b.column(name)
        assert x.type == y.type, name
        if pa.types.is_floating(x.type):
            np.testing.assert_array_equal(x.to_numpy(), y.to_numpy(), err_msg=name)
        else:
            assert x.to_pylist() == y.to_pylist(), name


def start_dask_cluster(start, folder, workers=('w1', 'w2'), tls=()):
    """
    Start a scheduler and single-thread workers on 127.0.0.1; return (address, {name: process}).

    ``start``: start_process (or ManagedProcess); ``tls``: the --tls-* options of
    ``dask scheduler`` and ``dask worker``, which make it a TLS cluster.
    """
    scheduler_file = Path(folder) / 'scheduler.json'
    protocol = ['--protocol', 'tls'] if tls else []
    scheduler = start(
        [DASK, 'scheduler', *protocol, '--host', '127.0.0.1', '--port', '0', '--no-dashboard',
         '--scheduler-file', str(scheduler_file), *tls],
        name='dask-scheduler',
    )
    assert wait_for(scheduler_file.is_file, START_SECONDS), scheduler.output()
    address = json.loads(scheduler_file.read_text())['address']
    assert address.startswith(('tcp://127.0.0.1:', 'tls://127.0.0.1:')), address
    processes = {'scheduler': scheduler}
    for name in workers:
        processes[name] = start(
            [DASK, 'worker', '--scheduler-file', str(scheduler_file), '--host', '127.0.0.1',
             '--nthreads', '1', '--no-nanny', '--no-dashboard', '--name', name, *tls],
            name=f'dask-worker-{name}',
        )
    return address, processes


def make_certificates(folder):
    """
    Make, with the openssl command, the PEM files of a TLS cluster and of an unrelated one.

    Returns {name: path}: ``ca`` (the CA's certificate), ``cert`` and ``key``
    (signed by it), ``other_ca``, ``other_cert`` and ``other_key`` (another CA's),
    ``garbage`` (a file that is not PEM).
    """
    openssl = shutil.which('openssl')
    assert openssl, 'the TLS tests make their certificates with openssl: install it (apt)'
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    ec = ['-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:prime256v1', '-nodes']

    def run(*args):
        subprocess.run([openssl, *args], cwd=folder, check=True, capture_output=True)

    for prefix in ('', 'other_'):
        run('req', '-x509', *ec, '-days', '2', '-subj', f'/CN={prefix}test-ca',
            '-keyout', f'{prefix}ca.key', '-out', f'{prefix}ca.pem')
        run('req', *ec, '-subj', f'/CN={prefix}test-node', '-keyout', f'{prefix}node.key',
            '-out', f'{prefix}node.csr')
        run('x509', '-req', '-in', f'{prefix}node.csr', '-CA', f'{prefix}ca.pem', '-CAkey',
            f'{prefix}ca.key', '-CAcreateserial', '-days', '2', '-out', f'{prefix}node.pem')
    (folder / 'garbage.pem').write_text('not a certificate\n')
    names = {'ca': 'ca.pem', 'cert': 'node.pem', 'key': 'node.key', 'other_ca': 'other_ca.pem',
             'other_cert': 'other_node.pem', 'other_key': 'other_node.key',
             'garbage': 'garbage.pem'}
    return {name: folder / file for name, file in names.items()}
