"""Both packages build with colcon, as the README says, and the install space works.

A temporary workspace gets a copy of the repository's files (tracked, or new
and not ignored) in src/rotation_converter; colcon builds it against the ROS
prefix, which is .venv here (on a real install: /opt/ros/jazzy, which
sourcing its setup.bash puts into AMENT_PREFIX_PATH and CMAKE_PREFIX_PATH).
"""

import math
import os
import shlex
import shutil
import subprocess
import sys

import pytest

from conftest import REPO_ROOT, wait_for

# The command of README.md ("Real ROS 2 Jazzy install"), run in the workspace.
COLCON_BUILD = [
    'colcon',
    'build',
    '--base-paths',
    'src/rotation_converter',
    'src/rotation_converter/rotation_converter_interfaces',
]

INSTALLED_NODE = os.path.join(
    'install', 'rotation_converter', 'lib', 'rotation_converter', 'rotation_converter_node'
)


def _ros_prefix_env(tmp_root):
    """os.environ plus what sourcing the ROS setup.bash would give (prefix = .venv)."""
    env = dict(os.environ)
    prefix = sys.prefix
    env['AMENT_PREFIX_PATH'] = prefix
    env['CMAKE_PREFIX_PATH'] = prefix
    env['PATH'] = os.pathsep.join([os.path.join(prefix, 'bin'), env.get('PATH', '')])
    env['COLCON_HOME'] = str(tmp_root / 'colcon_home')  # no user colcon settings
    env.pop('PYTHONPATH', None)
    return env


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
    result = subprocess.run(
        COLCON_BUILD, cwd=ws, env=env, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, (
        f'{shlex.join(COLCON_BUILD)} failed:\n{result.stdout}\n{result.stderr}'
    )
    return ws, env


def test_base_paths_src_alone_misses_the_nested_package(workspace):
    """Why the README names both folders: colcon does not crawl into a package."""
    ws, env = workspace

    def listed(*base_paths):
        out = subprocess.run(
            ['colcon', 'list', '--names-only', '--base-paths', *base_paths],
            cwd=ws,
            env=env,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        return sorted(out.split())

    assert listed('src') == ['rotation_converter']
    assert listed(*COLCON_BUILD[3:]) == ['rotation_converter', 'rotation_converter_interfaces']


def test_rosdep_crawl_needs_both_paths_too(workspace):
    """rosdep's --from-paths crawls with catkin_pkg.packages.find_packages, which
    does not descend into a package either: the README names both folders."""
    from catkin_pkg.packages import find_packages

    ws, _ = workspace
    assert sorted(p.name for p in find_packages(str(ws / 'src')).values()) == [
        'rotation_converter'
    ]
    names = [p.name for path in COLCON_BUILD[3:] for p in find_packages(str(ws / path)).values()]
    assert sorted(names) == ['rotation_converter', 'rotation_converter_interfaces']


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
        f'exec {shlex.quote(sys.executable)} -c {shlex.quote(IMPORT_FROM_INSTALL)}'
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
    """Start the colcon-installed node (after sourcing install/setup.bash) and call Convert.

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
    """The README's `ros2 service call` example, answered by the node of the colcon install space."""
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
