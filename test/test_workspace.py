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
A fresh colcon workspace, built and tested exactly as docs/install.md says, from a clean prefix.

The ROS prefix is .venv-ros (``make setup-ros-prefix``): the pinned ROS 2 Jazzy wheels and the
build and test tools, but nothing of this project, as /opt/ros/jazzy on a real install.  A
temporary workspace gets a copy of the repository's files (tracked, or new and not ignored) in
src/rotation_converter plus the one extra step of the docs (a link that makes the nested
interface package visible), then ``colcon build``, ``colcon test`` and ``colcon test-result``
run there with the environment sourcing the prefix's setup.bash would give.

These tests check the development checkout: in an install space (``colcon test`` of a user's
workspace, including the one built here) they are skipped, or they would build workspaces inside
workspaces.
"""

import math
import os
import shlex
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

from conftest import (
    in_development_environment,
    REPO_ROOT,
    REPRESENTATIVE_MODULES,
    wait_for,
    WORKSPACE_SUITE_ENV,
)
import pytest

pytestmark = pytest.mark.skipif(
    not in_development_environment(),
    reason='checks the development checkout; this run tests an installed build',
)

ROS_PREFIX = os.environ.get('ROTATION_CONVERTER_TEST_ROS_PREFIX') or os.path.join(
    REPO_ROOT, '.venv-ros')
# docs/install.md: clone into src/, link the nested package, then the plain commands.
LINK_NESTED_PACKAGE = (
    'ln -s rotation_converter/rotation_converter_interfaces src/rotation_converter_interfaces')
COLCON_BUILD = ['colcon', 'build']
COLCON_TEST = ['colcon', 'test']
COLCON_TEST_RESULT = ['colcon', 'test-result', '--verbose']
WORKSPACE_TIMEOUT_S = 1800

INSTALLED_NODE = os.path.join(
    'install', 'rotation_converter', 'lib', 'rotation_converter', 'rotation_converter_node'
)
# Why a test may be skipped in the workspace: it checks the development checkout itself, it
# needs the real recordings in ../shared/realbags beside the checkout (not beside the
# workspace's copy, as in a plain clone), or tf2_msgs, which the prefix has no wheel of (the
# development environment builds a test-only one; a real ROS install has it).
ALLOWED_SKIPS = (
    'this run tests an installed build',
    'no real bags at',
    'tf2_msgs is not installed in this ROS prefix',
)


def _ros_prefix_env(tmp_root):
    """os.environ plus what sourcing the ROS prefix's setup.bash would give."""
    if not os.path.isfile(os.path.join(ROS_PREFIX, 'bin', 'python')):
        pytest.fail(f'no ROS prefix at {ROS_PREFIX}: run make setup-ros-prefix (make test does)')
    env = dict(os.environ)
    env['AMENT_PREFIX_PATH'] = ROS_PREFIX
    env['CMAKE_PREFIX_PATH'] = ROS_PREFIX
    env['PATH'] = os.pathsep.join([os.path.join(ROS_PREFIX, 'bin'), env.get('PATH', '')])
    env['COLCON_HOME'] = str(tmp_root / 'colcon_home')  # no user colcon settings
    for name in ('PYTHONPATH', 'VIRTUAL_ENV', 'ROTATION_CONVERTER_TEST_DOMAIN_ID'):
        env.pop(name, None)
    # The colcon test there runs a representative part of the suite (conftest.py) unless
    # make test-workspace-full asks for all of it.
    env[WORKSPACE_SUITE_ENV] = _workspace_suite()
    return env


def _workspace_suite():
    return 'full' if os.environ.get(WORKSPACE_SUITE_ENV) == 'full' else 'representative'


def _repository_files():
    out = subprocess.run(
        ['git', 'ls-files', '-z', '--cached', '--others', '--exclude-standard'],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
    ).stdout
    return [
        f for f in out.decode().split('\0') if f and os.path.isfile(os.path.join(REPO_ROOT, f))
    ]


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    if shutil.which('git') is None:
        pytest.fail('git is needed to list the repository files')
    tmp_root = tmp_path_factory.mktemp('colcon')
    ws = tmp_root / 'ws'
    src = ws / 'src' / 'rotation_converter'
    for name in _repository_files():
        target = src / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(os.path.join(REPO_ROOT, name), target)
    env = _ros_prefix_env(tmp_root)
    subprocess.run(['bash', '-c', LINK_NESTED_PACKAGE], cwd=ws, env=env, check=True)
    result = subprocess.run(
        COLCON_BUILD, cwd=ws, env=env, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, (
        f'{shlex.join(COLCON_BUILD)} failed:\n{result.stdout}\n{result.stderr}'
    )
    return ws, env


def test_docs_give_the_commands_tested_here():
    """docs/install.md shows the commands this file runs, word for word."""
    with open(os.path.join(REPO_ROOT, 'docs', 'install.md'), encoding='utf-8') as f:
        lines = {line.strip() for line in f}
    for command in (LINK_NESTED_PACKAGE, COLCON_BUILD, COLCON_TEST, COLCON_TEST_RESULT,
                    'rosdep install --from-paths src --ignore-src -y'):
        text = command if isinstance(command, str) else shlex.join(command)
        assert text in lines, f'docs/install.md does not show {text!r}'


def test_the_plain_commands_find_both_packages_after_the_link(workspace):
    """
    Find both packages as colcon and rosdep do.

    colcon and rosdep crawl src/ but not into a package: the link makes the nested one visible.
    """
    from catkin_pkg.packages import find_packages

    ws, env = workspace

    def colcon_list():
        out = subprocess.run(['colcon', 'list', '--names-only'], cwd=ws, env=env, check=True,
                             capture_output=True, text=True).stdout
        return sorted(out.split())

    both = ['rotation_converter', 'rotation_converter_interfaces']
    assert colcon_list() == both
    assert sorted(p.name for p in find_packages(str(ws / 'src')).values()) == both
    link = ws / 'src' / 'rotation_converter_interfaces'
    target = os.readlink(link)
    link.unlink()
    try:
        assert colcon_list() == ['rotation_converter']
        assert [p.name for p in find_packages(str(ws / 'src')).values()] == ['rotation_converter']
    finally:
        link.symlink_to(target)


# rosdep keys of package.xml that are not ROS packages: each checked against rosdistro's
# rosdep/base.yaml and python.yaml for Ubuntu noble.
SYSTEM_KEYS = {'python3-numpy', 'python3-pytest', 'python3-scipy', 'python3-hypothesis',
               'python3-matplotlib'}
# ROS packages of Jazzy that no wheel provides here.
ROS_PACKAGES_WITHOUT_WHEEL = {'tf2_msgs', 'ament_copyright', 'launch', 'launch_ros'}


def test_rosdep_keys_are_ros_packages_or_known_system_keys(workspace):
    """Every dependency of both package.xml files is a ROS package or a checked system key."""
    from catkin_pkg.packages import find_packages

    ws, _ = workspace
    ament_index = os.path.join(ROS_PREFIX, 'share', 'ament_index', 'resource_index', 'packages')
    ours = {'rotation_converter', 'rotation_converter_interfaces'}
    for package in find_packages(str(ws / 'src')).values():
        keys = {d.name for d in (package.build_depends + package.buildtool_depends
                                 + package.exec_depends + package.test_depends)}
        unknown = sorted(
            key for key in keys
            if key not in SYSTEM_KEYS | ROS_PACKAGES_WITHOUT_WHEEL | ours
            and not os.path.exists(os.path.join(ament_index, key)))
        assert not unknown, f'{package.name}: neither a ROS package nor a checked key: {unknown}'


def test_colcon_test_passes_in_the_workspace(workspace):
    """
    Run colcon test and colcon test-result, as the docs say: every test green.

    The prefix has nothing of this project, so every executable the tests start comes from the
    workspace's install space (the tests find them through the ament index, as ros2 run does).
    """
    ws, env = workspace
    result = subprocess.run(COLCON_TEST, cwd=ws, env=env, capture_output=True, text=True,
                            timeout=WORKSPACE_TIMEOUT_S)
    assert result.returncode == 0, (
        f'colcon test failed:\n{result.stdout[-20000:]}\n{result.stderr}')
    summary = subprocess.run(COLCON_TEST_RESULT, cwd=ws, env=env, capture_output=True, text=True)
    assert summary.returncode == 0, (
        f'colcon test-result:\n{summary.stdout[-20000:]}\n{summary.stderr}\n'
        f'colcon test output:\n{result.stdout[-20000:]}')
    suite = ElementTree.parse(ws / 'build' / 'rotation_converter' / 'pytest.xml').getroot()
    if suite.tag == 'testsuites':
        suite = suite[0]
    cases = suite.findall('testcase')
    skips = [(case, case.find('skipped')) for case in cases]
    skipped = {f"{case.get('classname')}.{case.get('name')}: {skip.get('message')} {skip.text}"
               for case, skip in skips if skip is not None}
    assert int(suite.get('failures')) == 0 and int(suite.get('errors')) == 0, summary.stdout
    full = _workspace_suite() == 'full'
    assert len(cases) > (300 if full else 60), f'only {len(cases)} tests ran'
    assert all(any(reason in c for reason in ALLOWED_SKIPS) for c in skipped), skipped
    ran = {(case.get('classname') or '').split('.')[-1] for case in cases
           if case.find('skipped') is None}
    modules = ('test_node_topics', 'test_node_service', 'test_bag', 'test_cli_convert')
    for module in modules if full else REPRESENTATIVE_MODULES:
        assert module in ran, f'no {module} test ran'
    if not full:
        assert ran <= set(REPRESENTATIVE_MODULES), sorted(ran - set(REPRESENTATIVE_MODULES))


def test_installed_executables(workspace):
    ws, _ = workspace
    for name in ('rotation_converter_node', 'rotation_converter', 'rotation_converter_bag'):
        path = ws / 'install' / 'rotation_converter' / 'lib' / 'rotation_converter' / name
        assert path.is_file() and os.access(path, os.X_OK), path
    assert (
        ws
        / 'install'
        / 'rotation_converter'
        / 'share'
        / 'ament_index'
        / 'resource_index'
        / 'packages'
        / 'rotation_converter'
    ).is_file()
    assert (
        ws / 'install' / 'rotation_converter' / 'share' / 'rotation_converter' / 'package.xml'
    ).is_file()
    share = ws / 'install' / 'rotation_converter' / 'share' / 'rotation_converter'
    assert (share / 'launch' / 'rotation_converter.launch.py').is_file()
    assert (share / 'config' / 'rotation_converter.yaml').is_file()


def test_install_space_has_every_subpackage(workspace):
    """setup.py's packages must list every package folder of the source tree."""
    ws, _ = workspace
    site = (
        ws
        / 'install'
        / 'rotation_converter'
        / 'lib'
        / f'python{sys.version_info[0]}.{sys.version_info[1]}'
        / 'site-packages'
    )
    source_root = os.path.join(REPO_ROOT, 'rotation_converter')
    packages = [
        os.path.relpath(folder, REPO_ROOT)
        for folder, _, files in os.walk(source_root)
        if '__init__.py' in files
    ]
    assert packages
    missing = [p for p in packages if not (site / p / '__init__.py').is_file()]
    assert not missing, f'not installed by colcon (setup.py packages=): {missing}'


IMPORT_FROM_INSTALL = """
import rclpy
import rotation_converter_interfaces.srv as srv
from rotation_converter_interfaces.msg import AxisAngleStamped
import rotation_converter
# A publisher and a client load the C type support libraries.
rclpy.init()
node = rclpy.create_node('colcon_test_import')
node.create_publisher(AxisAngleStamped, 'colcon_test_import', 1)
node.create_client(srv.Convert, 'colcon_test_import')
libs = sorted({line.split()[-1] for line in open('/proc/self/maps')
               if 'librotation_converter_interfaces__' in line})
print(srv.__file__)
print(rotation_converter.__file__)
print(*libs, sep='\\n')
node.destroy_node()
rclpy.try_shutdown()
"""


def test_install_space_is_used_after_sourcing(workspace):
    ws, env = workspace
    script = (
        f'source install/setup.bash && '
        f'exec python -c {shlex.quote(IMPORT_FROM_INSTALL)}'
    )
    result = subprocess.run(
        ['bash', '-c', script], cwd=ws, env=env, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stdout + result.stderr
    srv_file, package_file, *libs = result.stdout.split()
    install = str(ws / 'install') + os.sep
    assert srv_file.startswith(install + 'rotation_converter_interfaces' + os.sep), srv_file
    assert package_file.startswith(install + 'rotation_converter' + os.sep), package_file
    assert libs and all(lib.startswith(install) for lib in libs), libs


def start_installed_node_and_call_convert(
    ws,
    start_process,
    rclpy,
    request,
    *,
    service='/rotation_converter/convert',
    ros_args=(),
    timeout=30.0,
):
    """
    Start the colcon-installed node (after sourcing install/setup.bash) and call Convert.

    Returns ``(response, node_process)``; the process is stopped at teardown by
    the ``start_process`` fixture.  ``ros_args`` are appended after --ros-args.
    """
    from rotation_converter_interfaces.srv import Convert

    command = f'source install/setup.bash && exec {shlex.quote(INSTALLED_NODE)}'
    if ros_args:
        command += ' --ros-args ' + ' '.join(shlex.quote(a) for a in ros_args)
    node_process = start_process(['bash', '-c', command], cwd=ws, name='installed_node')
    client_node = rclpy.create_node('colcon_test_client')
    try:
        client = client_node.create_client(Convert, service)

        def ready():
            assert node_process.poll() is None, (
                f'the node exited ({node_process.poll()}):\n{node_process.output()}'
            )
            return client.wait_for_service(timeout_sec=0.2)

        assert wait_for(ready, timeout, interval=0), (
            f'{service} did not appear; node output:\n{node_process.output()}'
        )
        future = client.call_async(request)
        rclpy.spin_until_future_complete(client_node, future, timeout_sec=timeout)
        assert future.done(), f'no answer from {service}; node output:\n{node_process.output()}'
        return future.result(), node_process
    finally:
        client_node.destroy_node()


def test_installed_node_serves_convert(workspace, start_process, rclpy):
    """Answer the README's `ros2 service call` example with the node of the install space."""
    from rotation_converter_interfaces.srv import Convert

    ws, _ = workspace
    request = Convert.Request(representation='quaternion', degrees=True)
    request.quaternion.z, request.quaternion.w = 0.7071068, 0.7071068
    response, _ = start_installed_node_and_call_convert(ws, start_process, rclpy, request)
    assert response.success, response.message
    assert math.isclose(response.euler.z, 90.0, abs_tol=1e-5), response
    assert math.isclose(response.angle, 90.0, abs_tol=1e-5), response
    yaw_90 = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    assert all(math.isclose(a, b, abs_tol=1e-6) for a, b in zip(response.matrix, yaw_90))
