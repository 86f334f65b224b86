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
The local engine's workers (fleet/pool.py): forked where that is safe, spawned otherwise.

A forked worker holds copies of the command's pipe ends; it must close them,
else its task pipe would never end while a sibling runs.  It must not run the
command's SIGTERM handler either.  Each case runs in a new interpreter, which
has no thread of pytest's.
"""

import json
import subprocess
import sys

from fleet_helpers import dataset_files, make_fleet
import pytest

# Run in a new interpreter: start workers, end them, print what was seen as JSON.
SCRIPT = r"""
import json, os, signal, sys, threading
from rotation_converter.fleet import pool

seen = {}
if sys.argv[1] == 'thread':
    stop = threading.Event()
    threading.Thread(target=stop.wait, daemon=True).start()
seen['method'] = pool._context().get_start_method()
signal.signal(signal.SIGTERM, lambda *_: sys.exit(7))  # as the command's handler
first = pool._Worker.start()
second = pool._Worker.start([first])
with open(f'/proc/{first.process.pid}/cmdline', 'rb') as f:
    seen['forked'] = f.read() == open('/proc/self/cmdline', 'rb').read()
first.give(None)  # its pipe closes: it ends while the second runs
first.process.join(30)
seen['first'] = first.process.exitcode
seen['second_alive'] = second.process.is_alive()
third = pool._Worker.start([second])  # as a replacement of a dead worker
second.process.terminate()  # SIGTERM, as Worker.stop sends to a busy worker
second.process.join(30)
seen['second'] = second.process.exitcode
third.give(None)
third.process.join(30)
seen['third'] = third.process.exitcode
if sys.argv[1] == 'thread':
    stop.set()
print(json.dumps(seen))
"""


def _workers_seen(how):
    result = subprocess.run(
        [sys.executable, '-c', SCRIPT, how], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='workers are forked on Linux')
def test_forked_workers_end_when_their_pipe_closes_and_on_sigterm():
    seen = _workers_seen('alone')
    assert seen['method'] == 'fork' and seen['forked']
    assert seen['first'] == 0 and seen['second_alive']
    assert seen['second'] == -15  # killed by SIGTERM, not the handler's exit status 7
    assert seen['third'] == 0


def test_with_another_thread_running_workers_are_spawned():
    seen = _workers_seen('thread')
    assert seen['method'] == 'spawn' and not seen['forked']
    assert seen['first'] == 0 and seen['second_alive']
    assert seen['second'] == -15 and seen['third'] == 0


API = r"""
import sys, threading
from rotation_converter.fleet import convert_fleet
from rotation_converter.fleet import pool

if sys.argv[3] == 'thread':
    threading.Thread(target=threading.Event().wait, daemon=True).start()
method = pool._context().get_start_method()
if __name__ == '__main__':
    summary = convert_fleet([sys.argv[1]], sys.argv[2], jobs=2)
    print(method, len(summary.converted), len(summary.failed))
"""


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='workers are forked on Linux')
def test_forked_and_spawned_workers_write_the_same_dataset(tmp_path):
    fleet = make_fleet(tmp_path)
    script = tmp_path / 'api.py'
    script.write_text(API)
    files = {}
    for how, method in (('alone', 'fork'), ('thread', 'spawn')):
        out = tmp_path / how
        result = subprocess.run(
            [sys.executable, str(script), str(fleet), str(out), how],
            capture_output=True, text=True, timeout=300, cwd=tmp_path,
        )
        assert result.returncode == 0, result.stderr
        words = result.stdout.split()
        assert words[0] == method and int(words[1]) > 0, result.stdout
        files[how] = dataset_files(out)
    assert files['alone'] == files['thread']


BAR = r"""
import io, threading
from rotation_converter.cli.progress import FleetProgress
from rotation_converter.fleet import pool


class Terminal(io.StringIO):
    def isatty(self):
        return True


bar = FleetProgress(Terminal())
bar.start(3)
bar.bag_done(10)
assert bar._bar is not None  # drawn
print(threading.active_count(), pool._context().get_start_method())
bar.finish()
"""


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='workers are forked on Linux')
def test_the_progress_bar_starts_no_thread_so_workers_are_still_forked():
    result = subprocess.run(
        [sys.executable, '-c', BAR], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ['1', 'fork'], result.stdout
