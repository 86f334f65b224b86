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

"""Progress bars (tqdm) of the bag and fleet commands: on a terminal, never in pipes and logs."""

import fcntl
import os
import pty
import struct
import subprocess
import termios

from conftest import installed_command
from fleet_helpers import fleet_command, make_fleet, write_large_imu_bag
import pytest

CONTROL = ('\r', '\x1b')


@pytest.fixture(scope='module')
def fleet(tmp_path_factory):
    return make_fleet(tmp_path_factory.mktemp('progress'), count=20)


def _on_terminal(args):
    """Run ``args`` with stderr on a pseudo-terminal; return (status, stdout, stderr)."""
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 120, 0, 0))
    try:
        process = subprocess.Popen(
            args, stdout=subprocess.PIPE, stderr=follower, stdin=subprocess.DEVNULL, text=True
        )
        os.close(follower)
        chunks = []
        while True:
            try:
                data = os.read(leader, 4096)
            except OSError:  # the terminal closed: the process has ended
                break
            if not data:
                break
            chunks.append(data)
        stdout = process.stdout.read()
        status = process.wait(timeout=120)
    finally:
        os.close(leader)
    return status, stdout, b''.join(chunks).decode(errors='replace')


def test_bag_progress_on_a_terminal_only(tmp_path):
    bag = write_large_imu_bag(tmp_path / 'big', 200_000)
    args = [*installed_command('rotation_converter_bag'), str(bag), '--parquet']
    status, stdout, stderr = _on_terminal([*args, str(tmp_path / 'a.parquet')])
    assert status == 0, stderr
    assert '200k/200k' in stderr and 'msg/s' in stderr, stderr  # done/total, rate
    assert '100%' in stderr
    piped = subprocess.run([*args, str(tmp_path / 'b.parquet')], capture_output=True, text=True)
    assert piped.returncode == 0 and piped.stderr == '', piped.stderr
    assert not any(c in piped.stdout for c in CONTROL)


def test_fleet_progress_on_a_terminal_only(fleet, tmp_path):
    status, stdout, stderr = _on_terminal(
        fleet_command(fleet, '--out', tmp_path / 'a', '--jobs', 1)
    )
    assert status == 1, stderr  # the corrupt bag
    assert '5/5' in stderr and 'bag' in stderr and 'messages' in stderr and 'msg/s' in stderr
    assert 'failed: ' in stdout
    piped = subprocess.run(
        fleet_command(fleet, '--out', tmp_path / 'b', '--jobs', 1), capture_output=True, text=True
    )
    assert piped.returncode == 1 and piped.stderr == '', piped.stderr
