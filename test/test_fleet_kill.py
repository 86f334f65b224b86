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
A fleet run killed with SIGKILL at any moment, then rerun, gives an uninterrupted run's dataset.

The run (the command and its local cluster's processes: its whole process
group; or the command alone, whose cluster's processes then end too) is killed
once some bags are finished and others are being written;
the rerun removes the hidden temporaries and the partitions of unfinished
bags, converts those again, and the folder then equals, file for file and
byte for byte, that of a run that was never interrupted.
"""

import os
import signal

from conftest import wait_for
from fleet_helpers import dataset_files, fleet_command, hidden_files, make_large_fleet, run_cli
import pytest

BAGS = 6
MESSAGES = 120_000


@pytest.fixture(scope='module')
def large_fleet(tmp_path_factory):
    return make_large_fleet(tmp_path_factory.mktemp('large_fleet'), BAGS, MESSAGES)


@pytest.fixture(scope='module')
def clean_run(large_fleet, tmp_path_factory):
    out = tmp_path_factory.mktemp('clean') / 'ds'
    result = run_cli('fleet', large_fleet, '--out', out, '--jobs', 2)
    assert result.returncode == 0, result.stderr
    return dataset_files(out)


def _group_alive(pgid):
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def _manifest_records(out):
    folder = out / '_manifest'
    return list(folder.glob('*.json')) if folder.is_dir() else []


@pytest.mark.parametrize(
    'moment, whom',
    [
        ('first bag finished', 'group'),
        ('while the first bags are written', 'group'),
        ('first bag finished', 'command'),  # its cluster's processes must end with it
    ],
)
def test_sigkill_and_rerun_equals_a_clean_run(
    large_fleet, clean_run, tmp_path, start_process, moment, whom
):
    out = tmp_path / 'ds'
    run = start_process(fleet_command(large_fleet, '--out', out, '--jobs', 2), name='fleet')
    if moment == 'first bag finished':
        reached = wait_for(lambda: _manifest_records(out) or run.poll() is not None, 120)
    else:
        reached = wait_for(
            lambda: hidden_files(out) if out.is_dir() else run.poll() is not None, 120, 0.01
        )
    assert reached and run.poll() is None, f'the run ended before it was killed: {run.output()}'
    if whom == 'group':
        os.killpg(run.pid, signal.SIGKILL)  # the command and its cluster's processes
    else:
        os.kill(run.pid, signal.SIGKILL)
    assert run.popen.wait(timeout=30) == -signal.SIGKILL
    assert wait_for(lambda: not _group_alive(run.pid), 30), 'a process of the run survived'
    records = len(_manifest_records(out))
    assert records < BAGS, 'every bag was finished before the kill: make the bags larger'
    rerun = run_cli('fleet', large_fleet, '--out', out, '--jobs', 2)
    assert rerun.returncode == 0, rerun.stderr
    assert f'{records} already complete' in rerun.stdout, rerun.stdout
    assert hidden_files(out) == []
    assert dataset_files(out) == clean_run
