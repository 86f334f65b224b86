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
Shared test setup: DDS isolation and helpers for integration tests.

At import time (before any test, so every subprocess inherits it):

* ``FASTDDS_BUILTIN_TRANSPORTS=SHM``: Fast DDS uses shared memory only and
  opens no UDP socket, so nothing leaves this machine.
* ``ROS_DOMAIN_ID``: one of 20..99 per pytest session, claimed with an
  exclusive lock (a file under /tmp, held until the session ends), so test
  runs that happen at the same time on one machine never share a domain; set
  ``ROTATION_CONVERTER_TEST_DOMAIN_ID`` to choose it.
* ``ROS_LOG_DIR``: a temporary folder, removed at exit.
* ``AMENT_PREFIX_PATH``: the interpreter's prefix when unset (as in .venv,
  where the ROS wheels live), so that ament_index finds the packages there.

This file imports nothing from ROS at import time: the numpy-1.26 venv runs
the core tests with it and has no ROS.
"""

import atexit
import fcntl
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import pytest

TEST_DOMAIN_IDS = range(20, 100)
DOMAIN_LOCK_DIR = os.path.join(tempfile.gettempdir(), 'rotation_converter_test_domains')


def claim_domain_id(lock_dir=DOMAIN_LOCK_DIR, candidates=TEST_DOMAIN_IDS):
    """
    Return a domain id no other test session on this machine holds, and its lock's file.

    The lock (fcntl.flock on ``<lock_dir>/<id>.lock``) lasts as long as the
    returned file stays open: the session's life.  Raises RuntimeError when
    every candidate is taken.
    """
    os.makedirs(lock_dir, exist_ok=True)
    order = list(candidates)
    random.SystemRandom().shuffle(order)
    for domain_id in order:
        lock = open(os.path.join(lock_dir, f'{domain_id}.lock'), 'a')
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        return domain_id, lock
    raise RuntimeError(f'every test domain id {candidates} is held by another test session')


os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
ROS_DOMAIN_ID = os.environ.get('ROTATION_CONVERTER_TEST_DOMAIN_ID')
if not ROS_DOMAIN_ID:
    _domain_id, _domain_lock = claim_domain_id()
    ROS_DOMAIN_ID = str(_domain_id)
os.environ['ROS_DOMAIN_ID'] = ROS_DOMAIN_ID
_ros_log_dir = tempfile.mkdtemp(prefix='rotation_converter_test_ros_log_')
os.environ['ROS_LOG_DIR'] = _ros_log_dir
atexit.register(shutil.rmtree, _ros_log_dir, ignore_errors=True)
os.environ.setdefault('AMENT_PREFIX_PATH', sys.prefix)

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# What the linter tests (test_flake8, test_pep257, test_copyright) check: the package's own
# Python files, not the virtual environments or build folders beside them.
LINTED_PATHS = [
    os.path.join(REPO_ROOT, name)
    for name in ('rotation_converter', 'test', 'bench', 'tools', 'launch', 'setup.py')
    if os.path.exists(os.path.join(REPO_ROOT, name))
]
LINTER_MARKERS = ('linter', 'flake8', 'pep257', 'copyright')
# The colcon test inside test/test_workspace.py's fresh workspace runs these modules only (what
# proves the clean prefix, the plain commands and the installed executables), unless this
# variable says 'full' (make test-workspace-full).  A user's own colcon test runs everything.
WORKSPACE_SUITE_ENV = 'ROTATION_CONVERTER_WORKSPACE_SUITE'
REPRESENTATIVE_MODULES = (
    'test_copyright',
    'test_flake8',
    'test_pep257',
    'test_layers',
    'test_cli_convert',
    'test_bag_parquet',
    'test_node_service',
    'test_node_topics',
)


def pytest_configure(config):
    for marker in LINTER_MARKERS:
        config.addinivalue_line('markers', f'{marker}: one of the ROS linter tests')
    config.addinivalue_line(
        'markers', 'np126: needs neither ROS nor rosbags; make test-np126 runs it on numpy 1.26'
    )


def pytest_collection_modifyitems(config, items):
    if os.environ.get(WORKSPACE_SUITE_ENV) != 'representative':
        return
    keep, drop = [], []
    for item in items:
        module = os.path.splitext(os.path.basename(item.nodeid.split('::')[0]))[0]
        (keep if module in REPRESENTATIVE_MODULES else drop).append(item)
    config.hook.pytest_deselected(items=drop)
    items[:] = keep


def pytest_report_header(config):
    return (
        f'DDS: FASTDDS_BUILTIN_TRANSPORTS={os.environ["FASTDDS_BUILTIN_TRANSPORTS"]} '
        f'ROS_DOMAIN_ID={ROS_DOMAIN_ID}'
    )


class ManagedProcess:
    """
    A subprocess whose output goes to a file and that ``stop()`` always ends.

    ``stop()`` sends SIGINT to the process group (rclpy shuts down cleanly on
    it), waits, then SIGKILLs the group.
    """

    def __init__(self, args, *, env=None, cwd=None, name=None):
        self.args = list(args)
        self.name = name or os.path.basename(str(self.args[0]))
        self._log = tempfile.NamedTemporaryFile(
            prefix=f'rotation_converter_{self.name}_', suffix='.log', delete=False
        )
        full_env = dict(os.environ)
        if env:
            full_env.update(env)
        self.popen = subprocess.Popen(
            self.args,
            env=full_env,
            cwd=cwd,
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    @property
    def pid(self):
        return self.popen.pid

    def poll(self):
        return self.popen.poll()

    def output(self):
        """Everything the process printed so far (stdout and stderr)."""
        self._log.flush()
        with open(self._log.name, 'r', errors='replace') as f:
            return f.read()

    def _signal_group(self, sig):
        try:
            os.killpg(self.popen.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    def stop(self, timeout=5.0):
        """End the process (SIGINT, then SIGKILL); return its exit code."""
        if self.popen.poll() is None:
            self._signal_group(signal.SIGINT)
            try:
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                pass
        # Also reap anything left in the group (children of the process).
        self._signal_group(signal.SIGKILL)
        if self.popen.poll() is None:
            self.popen.wait(timeout=timeout)
        return self.popen.returncode

    def close(self):
        self.stop()
        self._log.close()
        try:
            os.unlink(self._log.name)
        except OSError:
            pass


# This package's executables and the ``python -m rotation_converter`` arguments that do the same
# from a source tree.
_MODULE_ARGS = {
    'rotation_converter': (),
    'rotation_converter_bag': ('bag',),
    'rotation_converter_node': ('node',),
}


def installed_command(executable):
    """
    Return the argv prefix that runs one of this package's executables, as ``ros2 run`` finds it.

    With ROS (ament_index_python importable): ``<prefix>/lib/rotation_converter/<executable>``,
    where ``<prefix>`` is the package's prefix in the ament index, i.e. the install space of a
    sourced colcon workspace, or .venv after ``make setup``.  Without ROS (the numpy-1.26 venv,
    which tests the source tree on purpose): ``python -m rotation_converter ...``.
    """
    try:
        from ament_index_python.packages import get_package_prefix
    except ImportError:
        return [sys.executable, '-m', 'rotation_converter', *_MODULE_ARGS[executable]]
    path = os.path.join(get_package_prefix('rotation_converter'), 'lib', 'rotation_converter',
                        executable)
    if not os.access(path, os.X_OK):
        pytest.fail(f'{path} is not an executable: build and source the workspace, or make setup')
    return [path]


def run_installed(executable, *args, timeout=120):
    """Run one of this package's executables with ``args`` as a user does; capture its output."""
    return subprocess.run(
        [*installed_command(executable), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def in_development_environment():
    """
    Whether the tests run in the development .venv of ``make setup``, not an install space.

    There the ament index has rotation_converter in the interpreter's own prefix (.venv, where the
    Makefile installed it editable); in a colcon workspace its prefix is
    install/rotation_converter.
    """
    try:
        from ament_index_python.packages import get_package_prefix
    except ImportError:
        return False
    return os.path.realpath(get_package_prefix('rotation_converter')) == os.path.realpath(
        sys.prefix)


def wait_for(predicate, timeout, interval=0.05):
    """Call ``predicate`` until it returns a true value or ``timeout`` passes."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value or time.monotonic() >= deadline:
            return value
        time.sleep(interval)


@pytest.fixture
def start_process():
    """
    Start subprocesses that are terminated at teardown, whatever happens.

    ``start_process(args, env=None, cwd=None, name=None) -> ManagedProcess``;
    the environment is os.environ (with the DDS isolation above) plus ``env``.
    """
    processes = []

    def start(args, **kwargs):
        process = ManagedProcess(args, **kwargs)
        processes.append(process)
        return process

    yield start
    for process in processes:
        process.close()


@pytest.fixture(scope='session')
def rclpy():
    """
    rclpy, initialised once for the test process (try_shutdown at the end).

    A missing rclpy fails the test (with a hint) rather than skipping it: in
    .venv it is always there, so a skip would only hide a broken setup.
    """
    try:
        import rclpy as rclpy_module
    except ModuleNotFoundError as error:
        if error.name != 'rclpy':
            raise
        pytest.fail('rclpy is not installed: run the tests in .venv (make test)')
    rclpy_module.init()
    yield rclpy_module
    rclpy_module.try_shutdown()
