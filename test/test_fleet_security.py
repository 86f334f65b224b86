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
Who can send the fleet's workers code: no one on the local engine, only TLS peers on a cluster.

The local engine is seen from outside while it converts: neither the command
nor any of its worker processes holds a socket (so none listens, and no
client of any user can connect to submit work).  A TLS scheduler and worker
on 127.0.0.1, with certificates made here by openssl, give the local run's
dataset with the --tls-* options and with Dask's own configuration; every
wrong certificate, a missing one and a scheduler of the other protocol are
refused in one line, with nothing written.  A plain tcp:// address beyond
loopback warns in one line and the run goes on.
"""

import os
import subprocess
import sys
import time

from bag_helpers import one_line_error
from conftest import ManagedProcess
from fleet_helpers import (
    converted_files,
    dataset_files,
    fleet_command,
    make_certificates,
    make_large_fleet,
    run_cli,
    start_dask_cluster,
    START_SECONDS,
)
import pytest

LISTENING_TCP = '0A'
UNCONNECTED_UDP = '07'
UNIX_ACCEPTING = 0x10000  # __SO_ACCEPTCON in /proc/net/unix's flags
LISTENER = """
import socket, sys, time
tcp = socket.create_server(('127.0.0.1', 0))
unix = socket.socket(socket.AF_UNIX)
unix.bind(sys.argv[1])
unix.listen()
print('ready', flush=True)
time.sleep(60)
"""


def _tree(pid):
    """Return pid and the pids of all its descendants (from /proc/PID/task/*/children)."""
    found, index = [pid], 0
    while index < len(found):
        try:
            for task in os.listdir(f'/proc/{found[index]}/task'):
                with open(f'/proc/{found[index]}/task/{task}/children') as f:
                    found.extend(int(child) for child in f.read().split())
        except OSError:
            pass  # ended meanwhile
        index += 1
    return found


def _sockets(pids):
    """Return {socket inode: pid} of every socket the processes hold open."""
    inodes = {}
    for pid in pids:
        try:
            fds = os.listdir(f'/proc/{pid}/fd')
        except OSError:
            continue
        for fd in fds:
            try:
                target = os.readlink(f'/proc/{pid}/fd/{fd}')
            except OSError:
                continue
            if target.startswith('socket:['):
                inodes[int(target[len('socket:['):-1])] = pid
    return inodes


def _listening(inodes):
    """Return the sockets among ``inodes`` that accept connections or datagrams."""
    found = []
    for table, state in (('tcp', LISTENING_TCP), ('tcp6', LISTENING_TCP),
                         ('udp', UNCONNECTED_UDP), ('udp6', UNCONNECTED_UDP)):
        with open(f'/proc/net/{table}') as f:
            for line in f.readlines()[1:]:
                fields = line.split()
                if fields[3] == state and int(fields[9]) in inodes:
                    found.append(f'{table} {fields[1]}')
    with open('/proc/net/unix') as f:
        for line in f.readlines()[1:]:
            fields = line.split()
            if int(fields[3], 16) & UNIX_ACCEPTING and int(fields[6]) in inodes:
                found.append(f'unix {fields[7] if len(fields) > 7 else "(unnamed)"}')
    return found


def test_the_socket_probe_sees_a_listener(tmp_path):
    process = subprocess.Popen(
        [sys.executable, '-c', LISTENER, str(tmp_path / 'listener.sock')],
        stdout=subprocess.PIPE, text=True,
    )
    try:
        assert process.stdout.readline() == 'ready\n'
        found = _listening(_sockets(_tree(process.pid)))
    finally:
        process.kill()
        process.wait()
    assert sorted(kind.split()[0] for kind in found) == ['tcp', 'unix'], found
    assert any(str(tmp_path / 'listener.sock') in kind for kind in found), found


def test_the_local_engine_holds_no_socket(tmp_path):
    fleet = make_large_fleet(tmp_path, 4, 60_000)
    run = ManagedProcess(fleet_command(fleet, '--out', tmp_path / 'ds', '--jobs', 2), name='fleet')
    processes, sockets, listening, samples = set(), {}, [], 0
    try:
        while run.poll() is None:
            tree = _tree(run.pid)
            processes.update(tree)
            held = _sockets(tree)
            sockets.update(held)
            listening.extend(_listening(held))
            samples += 1
            time.sleep(0.02)
    finally:
        status = run.stop()
    output = run.output()
    assert status == 0 and '4 converted' in output, output
    assert len(processes) >= 3, f'the workers were never seen ({samples} samples)'
    assert listening == [] and sockets == {}, (listening, sockets)


@pytest.fixture(scope='module')
def certificates(tmp_path_factory):
    return make_certificates(tmp_path_factory.mktemp('tls'))


def _tls_options(certificates, ca='ca', cert='cert', key='key'):
    return ['--tls-ca-file', certificates[ca], '--tls-cert', certificates[cert],
            '--tls-key', certificates[key]]


@pytest.fixture(scope='module')
def small_fleet(tmp_path_factory):
    return make_large_fleet(tmp_path_factory.mktemp('tls_fleet'), 3, 3000)


def _cluster(folder, tls=()):
    """Start a scheduler and one worker on 127.0.0.1 until the module ends; yield its address."""
    processes = []

    def start(args, name):
        processes.append(ManagedProcess(args, name=name))
        return processes[-1]

    try:
        address, _ = start_dask_cluster(start, folder, ('w1',), tls)
        yield address
    finally:
        for process in processes:
            process.close()


@pytest.fixture(scope='module')
def tls_cluster(tmp_path_factory, certificates):
    """Start a TLS scheduler and one worker on 127.0.0.1; yield its address."""
    yield from _cluster(tmp_path_factory.mktemp('tls_cluster'), _tls_options(certificates))


@pytest.fixture(scope='module')
def tcp_cluster(tmp_path_factory):
    """Start a plain scheduler and one worker on 127.0.0.1; yield its address."""
    yield from _cluster(tmp_path_factory.mktemp('tcp_cluster'))


@pytest.fixture(scope='module')
def local_dataset(small_fleet, tmp_path_factory):
    return converted_files(small_fleet, tmp_path_factory.mktemp('local') / 'ds', '--jobs', 2)


def test_tls_cluster_with_the_options_gives_the_local_dataset(
    tls_cluster, certificates, small_fleet, local_dataset, tmp_path
):
    out = tmp_path / 'ds'
    result = run_cli('fleet', small_fleet, '--out', out, '--cluster', tls_cluster,
                     *_tls_options(certificates), timeout=START_SECONDS * 5)
    assert result.returncode == 0, result.stderr
    assert result.stderr == '' and '3 converted' in result.stdout, result.stdout
    assert dataset_files(out) == local_dataset


def test_tls_cluster_with_dasks_configuration(
    tls_cluster, certificates, small_fleet, local_dataset, tmp_path
):
    env = dict(os.environ)
    env.update({
        'DASK_DISTRIBUTED__COMM__TLS__CA_FILE': str(certificates['ca']),
        'DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT': str(certificates['cert']),
        'DASK_DISTRIBUTED__COMM__TLS__CLIENT__KEY': str(certificates['key']),
    })
    out = tmp_path / 'ds'
    result = subprocess.run(
        fleet_command(small_fleet, '--out', out, '--cluster', tls_cluster),
        capture_output=True, text=True, env=env, timeout=START_SECONDS * 5,
    )
    assert result.returncode == 0, result.stderr
    assert dataset_files(out) == local_dataset


def test_tls_refusals_are_one_line_and_write_nothing(
    tls_cluster, tcp_cluster, certificates, small_fleet, tmp_path
):
    out = tmp_path / 'ds'
    where = f'--cluster {tls_cluster}'
    cases = [
        (_tls_options(certificates, ca='other_ca'), [where, 'not signed by the CA']),
        (_tls_options(certificates, cert='other_cert', key='other_key'),
         [where, "refused this client's certificate"]),
        ([], [where, 'needs a certificate', '--tls-cert']),
        (['--tls-ca-file', certificates['ca']], [where, 'needs a certificate']),
        (_tls_options(certificates, cert='garbage'),
         ['--tls-cert', 'not a usable certificate or key']),
        (['--tls-ca-file', tmp_path / 'missing.pem', '--tls-cert', certificates['cert']],
         ['--tls-ca-file', 'missing.pem', 'no such file']),
    ]
    for options, needles in cases:
        one_line_error(
            run_cli('fleet', small_fleet, '--out', out, '--cluster', tls_cluster, *options),
            *needles,
        )
    tcp_as_tls = tcp_cluster.replace('tcp://', 'tls://')
    one_line_error(
        run_cli('fleet', small_fleet, '--out', out, '--cluster', tcp_as_tls,
                *_tls_options(certificates)),
        f'--cluster {tcp_as_tls}', 'speak TLS',
    )
    tls_as_tcp = tls_cluster.replace('tls://', 'tcp://')
    one_line_error(
        run_cli('fleet', small_fleet, '--out', out, '--cluster', tls_as_tcp),
        f'--cluster {tls_as_tcp}', 'give tls://',
    )
    one_line_error(
        run_cli('fleet', small_fleet, '--out', out, '--cluster', tls_as_tcp,
                *_tls_options(certificates)),
        'need a tls:// address',
    )
    one_line_error(
        run_cli('fleet', small_fleet, '--out', out, *_tls_options(certificates)),
        'need --cluster tls://',
    )
    assert not out.exists()


def test_plain_tcp_beyond_loopback_warns_once_and_goes_on(tcp_cluster, small_fleet, tmp_path):
    # 0.0.0.0 is no loopback address, yet Linux connects it to this machine: nothing leaves it.
    port = tcp_cluster.rsplit(':', 1)[1]
    address = f'tcp://0.0.0.0:{port}'
    result = run_cli('fleet', small_fleet, '--out', tmp_path / 'ds', '--cluster', address)
    assert result.returncode == 0, result.stderr
    assert '3 converted' in result.stdout, result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith('rotation_converter fleet: warning: ' + address), lines
    assert 'neither encrypted nor authenticated' in lines[0]
    assert 'docs/fleet.md#security' in lines[0]
    loopback = run_cli('fleet', small_fleet, '--out', tmp_path / 'ds2', '--cluster', tcp_cluster)
    assert loopback.returncode == 0 and loopback.stderr == '', loopback.stderr
