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
The local engine: worker processes on this machine, fed over pipes, no socket anywhere.

Each worker has two pipes to the command, one for the bags to convert and
one for their results, and runs ``convert_one``, the task of the
``--cluster`` path, one bag at a time.  On Linux, when the calling process
runs no other Python thread (the command line always), a worker is a fork of
it (multiprocessing's ``fork``): it has every module loaded already and
starts converting at once.  Otherwise it is a new interpreter (``spawn``),
which imports the package first (about half a second), so that no other
thread's locks are inherited.  Nothing listens, so no other process, of
this user or another, can send it work.  A worker that dies (killed, out of
memory) costs only its bag's attempt: the bag goes to a new worker, and
fails once it has ended MAX_ATTEMPTS workers.  Workers end with the command,
even when it is killed with SIGKILL (PR_SET_PDEATHSIG on Linux; elsewhere
after their current bag, when their pipe closes), and leave Ctrl-C and
SIGTERM's cleanup to the command (SIGINT is blocked in them, SIGTERM ends
them), which stops them.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
import ctypes
from dataclasses import dataclass
import gc
import multiprocessing
from multiprocessing.connection import Connection, wait
import os
import signal
import sys
import threading
from typing import Any, Optional
import warnings

from .task import BagJob, BagResult, convert_one, FAILED

__all__ = ['MAX_ATTEMPTS', 'run_local']

MAX_ATTEMPTS = 3  # workers a bag may end before it is failed (as Dask's allowed-failures)
PR_SET_PDEATHSIG = 1  # linux/prctl.h
STOP_SECONDS = 10  # for a worker to end after its pipe closed, before it is killed
FORK = multiprocessing.get_context('fork') if sys.platform.startswith('linux') else None
SPAWN = multiprocessing.get_context('spawn')
# Python 3.12 warns at every fork of a process with more than one OS thread; here the others
# are the pools of the libraries loaded (OpenBLAS, Arrow's jemalloc), which handle fork.
FORK_WARNING = r'This process \(pid=\d+\) is multi-threaded, use of fork\(\) may lead to deadlocks'


def _context() -> Any:
    """Fork where that is safe (Linux, no other Python thread), else spawn."""
    if FORK is not None and threading.active_count() == 1:
        return FORK
    return SPAWN


def _die_with(parent: int) -> None:
    """Have the kernel kill this process when the command ends (Linux), however it ends."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (AttributeError, OSError):
        pass  # no prctl: the worker ends when its task pipe closes
    if os.getppid() != parent:  # the command ended before prctl took effect
        os._exit(1)


def _serve(
    parent: int, tasks: Connection, results: Connection, inherited: tuple[int, ...] = ()
) -> None:
    """
    Run in a worker process: convert each bag received until the pipe closes or says None.

    ``inherited``: the command's ends of the pipes, which a forked worker holds
    too and closes, so that each pipe still ends when the command closes it.
    """
    _die_with(parent)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a fork inherits the command's handler
    for fd in inherited:
        try:
            os.close(fd)
        except OSError:
            pass
    while True:
        try:
            job = tasks.recv()
        except EOFError:
            return
        if job is None:
            return
        results.send(convert_one(job))


def _fork(process: Any) -> None:
    """Start a fork-context process (the command runs no other Python thread)."""
    with warnings.catch_warnings():
        warnings.filterwarnings('ignore', FORK_WARNING, DeprecationWarning)
        gc.freeze()  # the fork's copy of the objects is not written to by its collector
        try:
            process.start()
        finally:
            gc.unfreeze()


@contextmanager
def _sigint_blocked() -> Iterator[None]:
    """Block SIGINT in this thread for a moment: a process started meanwhile inherits the mask."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@dataclass
class _Worker:
    process: Any
    tasks: Connection
    results: Connection
    job: Optional[BagJob] = None

    @classmethod
    def start(cls, others: Sequence['_Worker'] = ()) -> '_Worker':
        """Start a worker; ``others``: the workers running, whose pipe ends a fork must close."""
        context = _context()
        task_reader, task_writer = context.Pipe(duplex=False)
        result_reader, result_writer = context.Pipe(duplex=False)
        inherited: tuple[int, ...] = ()
        if context is FORK:  # the command's ends, of this worker's pipes and the others'
            ends = [task_writer, result_reader] + [c for w in others for c in (w.tasks, w.results)]
            inherited = tuple(c.fileno() for c in ends if not c.closed)
        process = context.Process(
            target=_serve,
            args=(os.getpid(), task_reader, result_writer, inherited),
            name='rotation_converter-fleet-worker',
            daemon=True,
        )
        with _sigint_blocked():
            if context is FORK:
                _fork(process)
            else:
                process.start()
        task_reader.close()
        result_writer.close()
        return cls(process, task_writer, result_reader)

    def give(self, job: Optional[BagJob]) -> None:
        self.job = job
        if job is None:
            self.tasks.close()  # nothing left: the worker ends now
            return
        try:
            self.tasks.send(job)
        except OSError:
            pass  # it died already: run_local sees its end, and the job goes to another

    def death(self) -> str:
        self.process.join()
        code = self.process.exitcode
        if code is not None and code < 0:
            return f'killed by {signal.Signals(-code).name}'
        return f'exit status {code}'

    def stop(self) -> None:
        """End the process: close its pipe, then SIGTERM if it is still busy, then SIGKILL."""
        self.tasks.close()
        if self.job is not None:
            self.process.terminate()
        self.process.join(STOP_SECONDS)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.results.close()


def run_local(todo: Sequence[BagJob], jobs: int, progress: Any) -> dict[str, BagResult]:
    """Convert every bag of ``todo`` on ``jobs`` worker processes; {bag name: BagResult}."""
    queue = deque(todo)
    attempts: dict[str, int] = {}
    results: dict[str, BagResult] = {}
    workers: list[_Worker] = []
    try:
        for _ in range(min(jobs, len(queue))):
            workers.append(_Worker.start(workers))  # all of them first: they start side by side
        for worker in workers:
            worker.give(queue.popleft())
        while any(worker.job is not None for worker in workers):
            busy = [worker for worker in workers if worker.job is not None]
            ready = wait([w.results for w in busy] + [w.process.sentinel for w in busy])
            for index, worker in enumerate(workers):
                if worker.job is None or not (
                    worker.results in ready or worker.process.sentinel in ready
                ):
                    continue
                job, worker.job = worker.job, None
                try:
                    result: Optional[BagResult] = worker.results.recv()
                except (EOFError, OSError):  # the worker died
                    result = _after_death(job, worker.death(), attempts, queue)
                if result is not None:
                    results[job.source.name] = result
                    if progress is not None:
                        progress.bag_done(result.messages, result.status == FAILED)
                if not worker.process.is_alive():  # died, before or after its result
                    worker.stop()
                    if not queue:
                        continue
                    others = [w for w in workers if w is not worker]
                    worker = workers[index] = _Worker.start(others)
                worker.give(queue.popleft() if queue else None)
    finally:
        for worker in workers:
            worker.stop()
    return results


def _after_death(
    job: BagJob, how: str, attempts: dict[str, int], queue: deque
) -> Optional[BagResult]:
    """Put the bag of a dead worker back in front of the queue, or fail it after MAX_ATTEMPTS."""
    name = job.source.name
    attempts[name] = attempts.get(name, 0) + 1
    if attempts[name] < MAX_ATTEMPTS:
        queue.appendleft(job)
        return None
    return BagResult(
        name,
        str(job.source.path),
        FAILED,
        reason=f'its worker process ended {MAX_ATTEMPTS} times while converting it ({how})',
    )
