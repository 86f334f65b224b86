"""Shared test setup: DDS isolation and helpers for integration tests.

At import time (before any test, so every subprocess inherits it):

* ``FASTDDS_BUILTIN_TRANSPORTS=SHM``: Fast DDS uses shared memory only and
  opens no UDP socket, so nothing leaves this machine.
* ``ROS_DOMAIN_ID``: random in 20..99 per pytest session, so test runs that
  happen at the same time do not talk to each other; set
  ``ROTATION_CONVERTER_TEST_DOMAIN_ID`` to choose it.
* ``ROS_LOG_DIR``: a temporary folder, removed at exit.
* ``AMENT_PREFIX_PATH``: the interpreter's prefix when unset (as in .venv,
  where the ROS wheels live), so that ament_index finds the packages there.

This file imports nothing from ROS at import time: the numpy-1.26 venv runs
the core tests with it and has no ROS.
"""

import atexit
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import pytest

os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
ROS_DOMAIN_ID = os.environ.get('ROTATION_CONVERTER_TEST_DOMAIN_ID') or str(
    random.SystemRandom().randint(20, 99)
)
os.environ['ROS_DOMAIN_ID'] = ROS_DOMAIN_ID
_ros_log_dir = tempfile.mkdtemp(prefix='rotation_converter_test_ros_log_')
os.environ['ROS_LOG_DIR'] = _ros_log_dir
atexit.register(shutil.rmtree, _ros_log_dir, ignore_errors=True)
os.environ.setdefault('AMENT_PREFIX_PATH', sys.prefix)

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def pytest_report_header(config):
    return (
        f'DDS: FASTDDS_BUILTIN_TRANSPORTS={os.environ["FASTDDS_BUILTIN_TRANSPORTS"]} '
        f'ROS_DOMAIN_ID={ROS_DOMAIN_ID}'
    )


class ManagedProcess:
    """A subprocess whose output goes to a file and that ``stop()`` always ends.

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
    """Start subprocesses that are terminated at teardown, whatever happens.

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
    """rclpy, initialised once for the test process (try_shutdown at the end).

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
