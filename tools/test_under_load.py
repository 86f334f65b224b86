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
Run the tests N times on a busy machine: busy-loop processes load the cores meanwhile.

``tools/test_under_load.py [--runs 5] [--busy 2] [-- PYTEST_ARGS...]`` starts
``--busy`` processes that spin (one per core of a 2-core machine by
default), runs ``make test`` (or, with arguments after ``--``, e.g. ``--
test/test_node_*.py``, .venv's pytest with them, after ``make setup``)
``--runs`` times, and prints each run's exit status, counts and failed
tests.  The busy processes, and a run cut short by Ctrl-C, are ended by
their process ids whatever happens.  Exit status: 0 when every run passed,
1 otherwise.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from typing import Optional, Sequence

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUSY_LOOP = 'while True:\n    pass\n'
SUMMARY = re.compile(r'^=+ (.*(passed|failed|error).*) in [0-9.]+s.*=+$')
FAILED = re.compile(r'^(FAILED|ERROR) (\S+)')


def start_busy(count: int) -> list[subprocess.Popen]:
    """Start ``count`` processes that keep one core busy each."""
    return [
        subprocess.Popen(
            [sys.executable, '-c', BUSY_LOOP],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for _ in range(count)
    ]


def stop_busy(processes: Sequence[subprocess.Popen]) -> None:
    """End the busy processes by their process ids."""
    for process in processes:
        if process.poll() is None:
            os.kill(process.pid, signal.SIGKILL)
        process.wait()


def command(pytest_args: Sequence[str]) -> list[str]:
    """Return the command of one run: make test, or .venv's pytest with ``pytest_args``."""
    if not pytest_args:
        return ['make', '--no-print-directory', 'test']
    return [os.path.join(REPO_ROOT, '.venv', 'bin', 'python'), '-m', 'pytest', *pytest_args]


def one_run(index: int, argv: Sequence[str], log_dir: str) -> tuple[int, list[str], list[str]]:
    """Run the tests once; return the exit status, pytest's summary lines and failed tests."""
    log_path = os.path.join(log_dir, f'run_{index}.log')
    with open(log_path, 'w') as log:
        process = subprocess.Popen(
            argv,
            cwd=REPO_ROOT,
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            status = process.wait()
        except BaseException:  # Ctrl-C: end the run and what it started (its process group)
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            raise
    summaries, failed = [], []
    with open(log_path, errors='replace') as log:
        for line in log:
            line = line.rstrip('\n')
            found = SUMMARY.match(line)
            if found:
                summaries.append(found.group(1))
            found = FAILED.match(line)
            if found:
                failed.append(line)
    return status, summaries, failed


def _interrupted(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f'signal {signum}')


def main(args: Optional[Sequence[str]] = None) -> int:
    """Run the tests under load (see the module)."""
    # SIGTERM, and SIGINT even when started in the background (where it is ignored), end the
    # runs cleanly: the busy loops and the run in progress are ended by their ids.
    signal.signal(signal.SIGINT, _interrupted)
    signal.signal(signal.SIGTERM, _interrupted)
    argv = list(sys.argv[1:] if args is None else args)
    pytest_args: list[str] = []
    if '--' in argv:
        at = argv.index('--')
        argv, pytest_args = argv[:at], argv[at + 1:]
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--runs', type=int, default=5, help='how many runs (default 5)')
    parser.add_argument('--busy', type=int, default=2, help='busy-loop processes (default 2)')
    parser.add_argument(
        '--logs', default=os.path.join(REPO_ROOT, 'bench', 'out', 'under_load'),
        help="folder for each run's full output (default bench/out/under_load)",
    )
    options = parser.parse_args(argv)
    os.makedirs(options.logs, exist_ok=True)
    run_argv = command(pytest_args)
    if pytest_args and subprocess.call(['make', '--no-print-directory', 'setup'], cwd=REPO_ROOT):
        print('make setup failed', file=sys.stderr)
        return 1
    print(f'{options.runs} runs of: {shlex.join(run_argv)}, with {options.busy} busy loops')
    busy = start_busy(options.busy)
    failures = 0
    try:
        print(f'busy loops: pids {", ".join(str(p.pid) for p in busy)}')
        for index in range(1, options.runs + 1):
            start = time.monotonic()
            status, summaries, failed = one_run(index, run_argv, options.logs)
            failures += status != 0
            print(
                f'run {index}: exit {status} in {time.monotonic() - start:.0f} s; '
                + ('; '.join(summaries) or 'no pytest summary')
            )
            for line in failed:
                print(f'  {line}')
            sys.stdout.flush()
    finally:
        stop_busy(busy)
    print(f'{options.runs - failures} of {options.runs} runs green (logs: {options.logs})')
    return 0 if failures == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
