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
A fleet run stopped by SIGKILL, Ctrl-C or SIGTERM, then rerun, gives a clean run's dataset.

The run (the command and its worker processes: its whole process group; or
the command alone, whose workers then end too) is stopped once some bags are
finished and others are being written; the rerun removes the hidden
temporaries and the partitions of unfinished bags, converts those again, and
the folder then equals, file for file and byte for byte, that of a run that
was never interrupted.  A worker process killed during a run costs only one
attempt of its bag; a bag that ends three workers fails alone.
"""

import os
import signal

from conftest import wait_for
from fleet_helpers import (
    converted_files,
    dataset_files,
    fleet_command,
    hidden_files,
    make_large_fleet,
    run_cli,
)
import pytest

STOPPED = {
    'ctrl-c': (signal.SIGINT, 130, 'interrupted'),
    'sigterm': (signal.SIGTERM, 143, 'terminated'),
}

BAGS = 6
MESSAGES = 120_000


@pytest.fixture(scope='module')
def large_fleet(tmp_path_factory):
    return make_large_fleet(tmp_path_factory.mktemp('large_fleet'), BAGS, MESSAGES)


@pytest.fixture(scope='module')
def clean_run(large_fleet, tmp_path_factory):
    return converted_files(large_fleet, tmp_path_factory.mktemp('clean') / 'ds', '--jobs', 2)


def _group_alive(pgid):
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def _cmdline(pid):
    with open(f'/proc/{pid}/cmdline', 'rb') as f:
        return f.read()


def _workers(pid):
    """Return the pids of the run's worker processes: its children, forks of it (same cmdline)."""
    try:
        with open(f'/proc/{pid}/task/{pid}/children') as f:
            children = [int(child) for child in f.read().split()]
        command = _cmdline(pid)
    except OSError:
        return []
    found = []
    for child in children:
        try:
            if _cmdline(child) == command:
                found.append(child)
        except OSError:
            pass  # ended meanwhile
    return found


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


@pytest.mark.parametrize('how', sorted(STOPPED))
def test_ctrl_c_and_sigterm_stop_the_workers_and_a_rerun_goes_on(
    large_fleet, clean_run, tmp_path, start_process, how
):
    sig, status, word = STOPPED[how]
    out = tmp_path / 'ds'
    run = start_process(fleet_command(large_fleet, '--out', out, '--jobs', 2), name='fleet')
    reached = wait_for(lambda: _manifest_records(out) or run.poll() is not None, 120)
    assert reached and run.poll() is None, f'the run ended before it was stopped: {run.output()}'
    if how == 'ctrl-c':
        os.killpg(run.pid, sig)  # what a terminal sends: the whole foreground group
    else:
        os.kill(run.pid, sig)  # a service manager or kill: the command alone
    assert run.popen.wait(timeout=60) == status, run.output()
    output = run.output()
    assert 'Traceback' not in output and output.strip().splitlines()[-1] == (
        f'rotation_converter fleet: {word}; finished bags are kept, a rerun goes on'
    ), output
    assert wait_for(lambda: not _group_alive(run.pid), 30), 'a process of the run survived'
    rerun = run_cli('fleet', large_fleet, '--out', out, '--jobs', 2)
    assert rerun.returncode == 0, rerun.stderr
    assert hidden_files(out) == [] and dataset_files(out) == clean_run


def test_a_killed_worker_costs_only_one_attempt_of_its_bag(
    large_fleet, clean_run, tmp_path, start_process
):
    out = tmp_path / 'ds'
    run = start_process(fleet_command(large_fleet, '--out', out, '--jobs', 2), name='fleet')
    assert wait_for(lambda: hidden_files(out) if out.is_dir() else run.poll() is not None, 120)
    workers = _workers(run.pid)
    assert run.poll() is None and len(workers) == 2, run.output()
    os.kill(workers[0], signal.SIGKILL)  # as the out-of-memory killer would
    assert run.popen.wait(timeout=300) == 0, run.output()
    assert f'{BAGS} converted' in run.output() and '0 failed' in run.output(), run.output()
    assert hidden_files(out) == [] and dataset_files(out) == clean_run


def test_a_bag_that_ends_three_workers_fails_alone(large_fleet, tmp_path, start_process):
    out = tmp_path / 'ds'
    first, second = sorted(large_fleet.glob('robot*/drive_*'))[:2]
    run = start_process(
        fleet_command(first, second, '--out', out, '--jobs', 1, '--quiet'), name='fleet'
    )
    killed = set()
    while len(killed) < 3:  # the first three workers: each was given the first bag
        new = wait_for(lambda: [p for p in _workers(run.pid) if p not in killed], 60, 0.01)
        assert new, run.output()
        os.kill(new[0], signal.SIGKILL)
        killed.add(new[0])
    assert run.popen.wait(timeout=300) == 1, run.output()
    lines = run.output().strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f'rotation_converter fleet: failed: {first.name}'), lines
    assert 'its worker process ended 3 times while converting it (killed by SIGKILL)' in lines[0]
    assert [p.name for p in (out / '_manifest').iterdir()] == [f'{second.name}.json']
