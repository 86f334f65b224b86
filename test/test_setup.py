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
The development environment works: interfaces, DDS across processes, ROS-free import.

Real checks, no mocks: they run in .venv (make test) and need the ROS wheels
and rotation_converter_interfaces installed there.
"""

import os
import subprocess
import sys
import textwrap
import uuid

from conftest import in_development_environment, REPO_ROOT, wait_for
import pytest


def _udp_sockets_of(pid):
    """Return the UDP sockets (IPv4 and IPv6) that process ``pid`` holds open."""
    inodes = set()
    for table in ('/proc/net/udp', '/proc/net/udp6'):
        try:
            with open(table) as f:
                next(f)
                inodes.update(line.split()[9] for line in f)
        except FileNotFoundError:
            pass
    held = set()
    for fd in os.listdir(f'/proc/{pid}/fd'):
        try:
            target = os.readlink(f'/proc/{pid}/fd/{fd}')
        except OSError:
            continue
        if target.startswith('socket:['):
            held.add(target[len('socket:['):-1])
    return held & inodes


def test_ament_index_finds_both_packages():
    from ament_index_python.packages import get_package_share_directory

    for package in ('rotation_converter', 'rotation_converter_interfaces'):
        share = get_package_share_directory(package)
        assert os.path.isfile(os.path.join(share, 'package.xml')), share


@pytest.mark.skipif(
    not in_development_environment(),
    reason="checks make setup's editable install; this run tests an installed build",
)
def test_console_scripts_in_the_environment_bin():
    """
    Find the entry points of the editable install in <venv>/bin.

    pip install -e . (PEP 660, thanks to pyproject.toml) puts them there, not in setup.cfg's
    lib/rotation_converter (colcon's place).
    """
    import importlib.metadata
    import sysconfig

    site_packages = sysconfig.get_path('purelib')
    found = [
        d
        for d in importlib.metadata.distributions(path=[site_packages])
        if (d.metadata['Name'] or '').lower().replace('_', '-') == 'rotation-converter'
    ]
    assert found, (
        f'rotation_converter is not pip-installed in {site_packages} (make setup installs it)'
    )
    distribution = found[0]
    scripts = [e.name for e in distribution.entry_points if e.group == 'console_scripts']
    assert sorted(scripts) == [
        'rotation_converter',
        'rotation_converter_bag',
        'rotation_converter_node',
    ]
    bin_dir = sysconfig.get_path('scripts')
    for name in scripts:
        assert os.access(os.path.join(bin_dir, name), os.X_OK), (bin_dir, name)


def test_interfaces_import_and_defaults():
    from rotation_converter_interfaces.msg import AxisAngleStamped, EulerWithCovarianceStamped
    from rotation_converter_interfaces.srv import Convert

    request = Convert.Request()
    assert request.euler_axes == 'sxyz'
    assert request.representation == ''
    assert request.degrees is False
    assert len(request.matrix) == 9
    response = Convert.Response()
    assert response.success is False and response.gimbal_lock is False
    assert response.message == ''
    assert len(response.matrix) == 9

    axis_angle = AxisAngleStamped()
    assert (axis_angle.axis.x, axis_angle.axis.y, axis_angle.axis.z, axis_angle.angle) == (
        0,
        0,
        0,
        0,
    )
    euler = EulerWithCovarianceStamped()
    assert euler.axes == '' and euler.degrees is False
    assert len(euler.covariance) == 9


PUBLISHER = textwrap.dedent("""
    import sys
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import String

    topic, token = sys.argv[1], sys.argv[2]
    rclpy.init()
    node = rclpy.create_node('setup_test_publisher')
    publisher = node.create_publisher(String, topic, 10)
    node.create_timer(0.05, lambda: publisher.publish(String(data=token)))
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
""")


def test_pub_sub_across_processes_over_shm(rclpy, start_process):
    from std_msgs.msg import String

    assert os.environ['FASTDDS_BUILTIN_TRANSPORTS'] == 'SHM'
    token = uuid.uuid4().hex
    topic = f'/setup_test_{token[:8]}'
    publisher = start_process([sys.executable, '-c', PUBLISHER, topic, token], name='publisher')

    node = rclpy.create_node(f'setup_test_subscriber_{token[:8]}')
    received = []
    node.create_subscription(String, topic, lambda msg: received.append(msg.data), 10)
    try:

        def got_token():
            rclpy.spin_once(node, timeout_sec=0.1)
            assert publisher.poll() is None, publisher.output()
            return token in received

        assert wait_for(got_token, timeout=30, interval=0), (
            f'no message from the publisher process; its output:\n{publisher.output()}'
        )
        # Shared memory only: neither process has a UDP socket open.
        assert _udp_sockets_of(publisher.pid) == set()
        assert _udp_sockets_of(os.getpid()) == set()
    finally:
        node.destroy_node()
    # SIGINT ends the publisher cleanly.
    assert publisher.stop() == 0, publisher.output()


BLOCK_RCLPY = textwrap.dedent("""
    import sys

    class BlockROS:
        blocked = ('rclpy', 'rosidl_runtime_py', 'rotation_converter_interfaces')

        def find_spec(self, name, path=None, target=None):
            if name.split('.')[0] in self.blocked:
                raise ModuleNotFoundError(f'{name} is blocked by this test', name=name)
            return None

    sys.meta_path.insert(0, BlockROS())
    try:
        import rclpy
    except ModuleNotFoundError:
        pass
    else:
        raise SystemExit('the blocker did not block rclpy')

    import rotation_converter
    loaded = sorted(m for m in sys.modules if m.split('.')[0] in BlockROS.blocked)
    assert not loaded, loaded
    print('OK', rotation_converter.__file__)
""")


def test_import_without_rclpy():
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(filter(None, [REPO_ROOT, env.get('PYTHONPATH')]))
    result = subprocess.run(
        [sys.executable, '-c', BLOCK_RCLPY],
        env=env,
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith('OK '), result.stdout
    assert os.path.dirname(result.stdout.split(None, 1)[1].strip()) == os.path.join(
        REPO_ROOT, 'rotation_converter'
    )
