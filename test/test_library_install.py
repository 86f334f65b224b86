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
The library alone: ``pip install .`` into a virtual environment that has nothing else.

The core, ``rotation_converter convert`` and the library API work with numpy only; the front
ends that need ROS or rosbags say in one line what is missing (exit status 2), no traceback.
"""

import os
import subprocess
import sys

from conftest import in_development_environment, REPO_ROOT
import pytest

pytestmark = pytest.mark.skipif(
    not in_development_environment(),
    reason='installs the development checkout; this run tests an installed build',
)
PIP_TIMEOUT_S = 600
LIBRARY_SNIPPET = """
import rotation_converter.core as rc
roll, pitch, yaw = rc.quat_to_euler((0.0, 0.0, 0.7071067811865476, 0.7071067811865476), 'sxyz',
                                    degrees=True)
print(float(roll), float(pitch), float(yaw))
"""


@pytest.fixture(scope='module')
def library_venv(tmp_path_factory):
    venv = tmp_path_factory.mktemp('library') / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True)
    result = subprocess.run(
        [str(venv / 'bin' / 'python'), '-m', 'pip', 'install', '-q', REPO_ROOT],
        capture_output=True, text=True, timeout=PIP_TIMEOUT_S)
    assert result.returncode == 0, result.stdout + result.stderr
    return venv


def _run(venv, *args):
    env = {k: v for k, v in os.environ.items()
           if k not in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'LD_LIBRARY_PATH')}
    return subprocess.run([str(venv / 'bin' / args[0]), *args[1:]], capture_output=True,
                          text=True, timeout=60, env=env, cwd=venv)


def test_only_numpy_comes_with_it(library_venv):
    listed = _run(library_venv, 'python', '-m', 'pip', 'list', '--format=freeze').stdout
    names = {line.split('==')[0].lower().replace('_', '-') for line in listed.split()}
    assert 'numpy' in names and 'rotation-converter' in names
    assert not names & {'rclpy', 'rosbags', 'matplotlib', 'scipy'}, names


def test_the_library_and_the_convert_command_work(library_venv):
    result = _run(library_venv, 'python', '-c', LIBRARY_SNIPPET)
    assert result.returncode == 0, result.stderr
    roll, pitch, yaw = (float(v) for v in result.stdout.split())
    assert abs(yaw - 90.0) < 1e-9 and abs(roll) < 1e-9 and abs(pitch) < 1e-9, result.stdout
    result = _run(library_venv, 'rotation_converter', 'convert', '--from', 'euler', '0', '0',
                  '90', '--degrees', '--to', 'quaternion')
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[-4:] == ['0', '0', '0.7071067812', '0.7071067812'], result.stdout


ROS_FIX = 'source your ROS 2 Jazzy setup'
ROSBAGS_FIX = "pip install 'rosbags=="


@pytest.mark.parametrize('command, fix', [
    (('rotation_converter', 'node'), ROS_FIX),
    (('rotation_converter_node',), ROS_FIX),
    (('rotation_converter', 'bag', 'some.bag'), ROSBAGS_FIX),
    (('rotation_converter_bag', 'some.bag'), ROSBAGS_FIX),
    (('rotation_converter', 'demo'), ROS_FIX),
])
def test_front_ends_name_what_is_missing(library_venv, command, fix):
    result = _run(library_venv, *command)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and 'needs the Python module' in lines[0] and fix in lines[0], lines


@pytest.fixture(scope='module')
def bag_venv(tmp_path_factory):
    """Return a venv with the library and the bag tool's needs (dev.txt pins), no matplotlib."""
    venv = tmp_path_factory.mktemp('bag') / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True)
    with open(os.path.join(REPO_ROOT, 'requirements', 'dev.txt'), encoding='utf-8') as f:
        pins = [line.strip() for line in f
                if line.split('==')[0].strip().lower() in BAG_TOOL_PACKAGES]
    assert len(pins) == len(BAG_TOOL_PACKAGES), pins
    result = subprocess.run(
        [str(venv / 'bin' / 'python'), '-m', 'pip', 'install', '-q', REPO_ROOT, *pins],
        capture_output=True, text=True, timeout=PIP_TIMEOUT_S)
    assert result.returncode == 0, result.stdout + result.stderr
    return venv


BAG_TOOL_PACKAGES = ('rosbags', 'pyarrow', 'tqdm')


def test_plot_without_matplotlib_is_refused_before_reading(bag_venv, tmp_path):
    csv = tmp_path / 'out.csv'
    result = _run(bag_venv, 'rotation_converter_bag', str(tmp_path / 'no_such_bag'), '--csv',
                  str(csv), '--plot', str(tmp_path / 'out.png'))
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "'matplotlib'" in lines[0] and 'install' in lines[0], lines
    assert not csv.exists()


def test_the_ros_install_list_has_the_pins_of_the_development_environment():
    def pins(name):
        with open(os.path.join(REPO_ROOT, 'requirements', name), encoding='utf-8') as f:
            return dict(line.strip().split('==') for line in f
                        if line.strip() and not line.startswith('#'))

    ros_install, dev = pins('ros-install.txt'), pins('dev.txt')
    assert ros_install and all(
        dev.get(name) == version for name, version in ros_install.items()
    ), {name: (version, dev.get(name)) for name, version in ros_install.items()}
