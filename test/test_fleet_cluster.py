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
The fleet command on a real Dask cluster: a scheduler and two worker processes on 127.0.0.1.

One worker is killed (SIGKILL) while it converts a bag: Dask runs that task
again on the other worker, no partial file is visible, and the dataset
equals, byte for byte, that of the embedded local cluster.
"""

import os
import signal

from conftest import wait_for
from fleet_helpers import (
    dataset_files,
    fleet_command,
    hidden_files,
    make_large_fleet,
    run_cli,
    start_dask_cluster,
    START_SECONDS,
)
import pytest

BAGS = 6
MESSAGES = 120_000


@pytest.fixture(scope='module')
def large_fleet(tmp_path_factory):
    return make_large_fleet(tmp_path_factory.mktemp('cluster_fleet'), BAGS, MESSAGES)


@pytest.fixture
def cluster(tmp_path, start_process):
    """Start a scheduler and two workers on 127.0.0.1; yield (address, {name: process}, client)."""
    address, processes = start_dask_cluster(start_process, tmp_path)
    workers = {name: process for name, process in processes.items() if name != 'scheduler'}
    from distributed import Client

    with Client(address, timeout=START_SECONDS) as client:
        client.wait_for_workers(2, timeout=START_SECONDS)
        yield address, workers, client


def test_cluster_with_a_killed_worker_gives_the_local_dataset(
    large_fleet, tmp_path, start_process, cluster
):
    address, workers, client = cluster
    local = tmp_path / 'local'
    assert run_cli('fleet', large_fleet, '--out', local, '--jobs', 2).returncode == 0
    out = tmp_path / 'remote'
    run = start_process(
        fleet_command(large_fleet, '--out', out, '--cluster', address), name='fleet'
    )

    def busy_worker():
        processing = client.processing()
        for worker_address, keys in processing.items():
            if keys and any(str(key).startswith('rotation_converter-') for key in keys):
                return worker_address
        assert run.poll() is None, run.output()
        return None

    victim = wait_for(busy_worker, 120, 0.02)
    assert victim, 'no worker was converting a bag'
    pid = client.run(os.getpid, workers=[victim])[victim]
    assert pid in {process.pid for process in workers.values()}
    os.kill(pid, signal.SIGKILL)
    assert wait_for(lambda: run.poll() is not None, 300), 'the run did not finish'
    output = run.output()
    assert run.poll() == 0, output
    assert f'{BAGS} converted' in output and '0 failed' in output, output
    assert hidden_files(out) == []
    assert dataset_files(out) == dataset_files(local)
    survivors = [p for p in workers.values() if p.poll() is None]
    assert len(survivors) == 1  # the other worker took over the killed one's task
