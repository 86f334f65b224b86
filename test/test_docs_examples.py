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
Every code block of README.md and docs/ runs as pasted.

Each block runs in a fresh copy of the repository (its tracked files and new ones that git does
not ignore), with the development environments of ``make setup`` linked in and the environment
of ``make shell``: .venv on PATH, DDS on shared memory in this session's private domain.  The
word after a block's language says how it is run (docs/development.md, "Tests"):

* none: run; must exit 0.
* ``until-interrupted``: run, then SIGINT after a few seconds; must have printed something and
  ended cleanly.
* ``ros``: needs a real ROS 2 install (ros2, apt, rosdep, /opt/ros): not run here.
* ``test-command``: the test command itself (make test): not run by the tests it starts.
* ``network``: joins the ROS graph with the normal DDS transports: not run (DDS stays on the
  machine in the tests).

``text`` blocks are output; blocks in any other language are not run.
"""

import os
import re
import shutil
import signal
import subprocess
import sys

from conftest import in_development_environment, REPO_ROOT
import pytest

pytestmark = pytest.mark.skipif(
    not in_development_environment(),
    reason=(
        'runs the docs in copies of the development checkout; this run tests an installed build'
    ),
)

FENCE = re.compile(r'^```(\w+)[ \t]*([\w-]*)[ \t]*\n(.*?)^```[ \t]*$', re.M | re.S)
RUNNABLE = ('bash', 'python')
TAGS = ('', 'until-interrupted', 'ros', 'test-command', 'network')
# Commands that only a real ROS 2 install has.
ROS_ONLY = re.compile(r'^\s*(ros2|rosdep|colcon|apt|apt-get|sudo)\b|/opt/ros|source install/',
                      re.M)
# Settings that put DDS back on the network (what the development environment keeps off).
NETWORK_DDS = re.compile(r'FASTDDS_BUILTIN_TRANSPORTS=(\s|$)|ROS_DOMAIN_ID=0\b', re.M)
BLOCK_TIMEOUT_S = 300
INTERRUPT_AFTER_S = 12.0
# Environments of the checkout, linked into the copies.
SHARED_ENVIRONMENTS = ('.venv', '.venv-np126', '.venv-ros', 'build')


def _documents():
    docs = os.path.join(REPO_ROOT, 'docs')
    return ['README.md'] + sorted(
        os.path.join('docs', name) for name in os.listdir(docs) if name.endswith('.md'))


def _blocks():
    for document in _documents():
        with open(os.path.join(REPO_ROOT, document), encoding='utf-8') as f:
            text = f.read()
        for match in FENCE.finditer(text):
            language, tag, body = match.groups()
            line = text.count('\n', 0, match.start()) + 1
            yield pytest.param(language, tag, body, id=f'{document}:{line}')


BLOCKS = list(_blocks())
RUN_BLOCKS = [
    b for b in BLOCKS if b.values[0] in RUNNABLE and b.values[1] in ('', 'until-interrupted')
]


def _repository_copy(root):
    files = subprocess.run(
        ['git', 'ls-files', '-z', '--cached', '--others', '--exclude-standard'],
        cwd=REPO_ROOT, check=True, capture_output=True).stdout.decode().split('\0')
    for name in filter(None, files):
        source = os.path.join(REPO_ROOT, name)
        if os.path.isfile(source):
            os.makedirs(os.path.dirname(os.path.join(root, name)), exist_ok=True)
            shutil.copy2(source, os.path.join(root, name), follow_symlinks=False)
    for name in SHARED_ENVIRONMENTS:
        if os.path.exists(os.path.join(REPO_ROOT, name)):
            os.symlink(os.path.join(REPO_ROOT, name), os.path.join(root, name))
    # The copy's make must never set the linked environments up again (an editable install of
    # the copy would replace the checkout's): its stamps are newer than every file.
    stamps = os.path.join(REPO_ROOT, '.stamps')
    if os.path.isdir(stamps):
        os.makedirs(os.path.join(root, '.stamps'))
        for name in os.listdir(stamps):
            open(os.path.join(root, '.stamps', name), 'w').close()


def _shell_environment():
    env = dict(os.environ)
    env['PATH'] = os.pathsep.join([os.path.dirname(sys.executable), env.get('PATH', '')])
    env.pop('PYTHONPATH', None)
    return env


@pytest.mark.parametrize('language, tag, body', BLOCKS)
def test_block_is_marked_for_what_it_needs(language, tag, body):
    assert tag in TAGS, f'unknown tag {tag!r}: one of {TAGS}'
    if language == 'bash' and tag not in ('ros', 'test-command', 'network'):
        assert not ROS_ONLY.search(body), 'needs a ROS 2 install: mark the block "bash ros"'
    if language == 'bash' and tag != 'network':
        assert not NETWORK_DDS.search(body), 'leaves shared memory: mark the block "bash network"'


@pytest.mark.parametrize('language, tag, body', RUN_BLOCKS)
def test_block_runs_as_pasted(language, tag, body, tmp_path):
    _repository_copy(tmp_path)
    command = ['bash', '-e', '-o', 'pipefail', '-c', body] if language == 'bash' else [
        sys.executable, '-c', body]
    process = subprocess.Popen(command, cwd=tmp_path, env=_shell_environment(),
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    if tag == 'until-interrupted':
        try:
            output, _ = process.communicate(timeout=INTERRUPT_AFTER_S)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGINT)
            output, _ = process.communicate(timeout=60)
        assert output.strip(), 'printed nothing'
        assert process.returncode in (0, -signal.SIGINT, 128 + signal.SIGINT, 2), output
        return
    try:
        output, _ = process.communicate(timeout=BLOCK_TIMEOUT_S)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 0, output
