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
``convert_fleet``: every bag of a fleet as one Dask task, on a local cluster or an existing one.

Embedded (default): a LocalCluster of ``jobs`` worker processes (one thread
each) on 127.0.0.1, no dashboard, started for the run and stopped after it.
``cluster='tcp://host:8786'``: the same tasks go to that scheduler, whose
workers must see the bags and the output folder at the same paths.  Dask
retries the task of a worker that died on another worker; a bag's partitions
appear only once complete, and its manifest record after them.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
import logging
import os
from pathlib import Path
import secrets
import time
from typing import Any, Optional, Union

from .dataset import check_out, input_files, load_record, MANIFEST_DIR, sweep_temporaries
from .discovery import BagSource, find_bags, METADATA_FILE
from .task import (
    bag_record,
    BagJob,
    BagResult,
    COMPLETE,
    convert_one,
    CONVERTED,
    FAILED,
    FleetOptions,
    FORMATS,
)
from ..bag import check_options, Options, parse_fields
from ..files.errors import Named, ParameterError

__all__ = ['FleetSummary', 'convert_fleet']

PathArg = Union[str, 'os.PathLike[str]']
CONNECT_SECONDS = 10  # to reach a --cluster scheduler
LOOPBACK = '127.0.0.1'
IDENTITY_KEYS = ('bag', 'input', 'files', 'options', 'format', 'version')
MEBIBYTE = 1024 * 1024


@dataclass
class FleetSummary:
    """What a fleet run did: a BagResult per bag (in name order), the time taken, the dataset."""

    out: str
    bags: list[BagResult] = field(default_factory=list)
    seconds: float = 0.0
    workers: int = 0

    def _with(self, status: str) -> list[BagResult]:
        return [bag for bag in self.bags if bag.status == status]

    @property
    def converted(self) -> list[BagResult]:
        """Bags converted by this run."""
        return self._with(CONVERTED)

    @property
    def complete(self) -> list[BagResult]:
        """Bags skipped: an earlier run converted them with the same input and options."""
        return self._with(COMPLETE)

    @property
    def failed(self) -> list[BagResult]:
        """Bags that could not be converted, each with its reason."""
        return self._with(FAILED)

    @property
    def messages(self) -> int:
        """Messages read by this run."""
        return sum(bag.messages for bag in self.converted)

    @property
    def peak_worker_rss(self) -> int:
        """Return the largest peak resident memory (bytes) reported by a worker process."""
        return max((bag.peak_rss for bag in self.bags), default=0)

    def paragraph(self) -> str:
        """Return the summary the command prints: counts, rate, then one line per failed bag."""
        rows = sum(bag.rows for bag in self.converted)
        rate = self.messages / self.seconds if self.seconds > 0 else 0.0
        text = (
            f'{len(self.bags)} bag{"s" if len(self.bags) != 1 else ""} in {self.seconds:.1f} s '
            f'({self.workers} worker{"s" if self.workers != 1 else ""}): '
            f'{len(self.converted)} converted ({self.messages} messages, {rows} rows, '
            f'{rate:.0f} messages/s), {len(self.complete)} already complete, '
            f'{len(self.failed)} failed. Dataset: {self.out}'
        )
        if self.peak_worker_rss:
            text += f' (peak memory of a worker {self.peak_worker_rss / MEBIBYTE:.0f} MiB)'
        lines = [text + '.']
        lines.extend(f'failed: {bag.name} ({bag.path}): {bag.reason}' for bag in self.failed)
        return '\n'.join(lines)


def _fleet_options(options: Union[FleetOptions, Options, None]) -> FleetOptions:
    if options is None:
        return FleetOptions()
    if isinstance(options, Options):
        return FleetOptions(conversion=options)
    return options


def _check(options: FleetOptions, jobs: Optional[int]) -> None:
    check_options(options.conversion)
    parse_fields(options.fields)
    if options.file_format not in FORMATS:
        raise ParameterError(
            'file_format', f'expected one of {", ".join(FORMATS)}, got {options.file_format!r}'
        )
    if jobs is not None and jobs < 1:
        raise ParameterError('jobs', f'needs at least one worker, got {jobs}')


def _check_out_outside_bags(out: Path, bags: Sequence[BagSource]) -> None:
    """Refuse an output folder that is a bag or lies inside a bag folder."""
    real = Path(os.path.realpath(out))
    for bag in bags:
        if Path(os.path.realpath(bag.path)) == real:
            raise ParameterError(
                Named('out', out), f'is the input bag {bag.path}; refusing to write over it'
            )
    for folder in real.parents:
        if (folder / METADATA_FILE).is_file():
            raise ParameterError(
                Named('out', out),
                f'lies inside the bag folder {folder}; refusing to write into it',
            )


def _is_complete(out: Path, job: BagJob) -> Optional[BagResult]:
    """Return the result of a bag finished earlier with this input and these options, else None."""
    record = load_record(out, job.source.name)
    if record is None:
        return None
    try:
        files = input_files(job.source)
    except OSError:
        return None
    wanted = bag_record(job, files)
    if any(record.get(key) != wanted[key] for key in IDENTITY_KEYS):
        return None
    return BagResult(
        job.source.name,
        str(job.source.path),
        COMPLETE,
        messages=record.get('messages', 0),
        rows=sum(p['rows'] for p in record.get('partitions', ())),
        partitions=len(record.get('partitions', ())),
        notes=tuple(record.get('notes', ())),
    )


@contextmanager
def _client(jobs: int, cluster: Optional[str]) -> Iterator[Any]:
    """Yield a Dask client of the scheduler at ``cluster``, or of a LocalCluster of ``jobs``."""
    from distributed import Client, LocalCluster

    if cluster is not None:
        try:
            client = Client(cluster, timeout=CONNECT_SECONDS)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError(
                Named('cluster', cluster), f'cannot reach the scheduler ({exc})'
            ) from None
        with client:
            yield client
        return
    with (
        LocalCluster(
            n_workers=jobs,
            threads_per_worker=1,
            processes=True,
            host=LOOPBACK,
            scheduler_port=0,
            # No dashboard; the HTTP servers that remain (health checks): loopback, a free port.
            dashboard_address=f'{LOOPBACK}:0',
            worker_dashboard_address=f'{LOOPBACK}:0',
            scheduler_kwargs={'dashboard': False},
            silence_logs=logging.ERROR,
        ) as local,
        Client(local) as client,
    ):
        yield client


def _workers(client: Any) -> int:
    return len(client.scheduler_info().get('workers', {}))


def convert_fleet(
    sources: Sequence[PathArg],
    out: PathArg,
    options: Union[FleetOptions, Options, None] = None,
    jobs: Optional[int] = None,
    cluster: Optional[str] = None,
    *,
    force: bool = False,
    progress: Any = None,
) -> FleetSummary:
    """
    Convert every bag of ``sources`` into the Hive dataset ``out``; say what became of each.

    ``sources``: bags or folders searched for bags (see discovery).
    ``options``: FleetOptions (or the bag tool's Options); ``jobs``: worker
    processes of the local cluster (default: the machine's cores);
    ``cluster``: address of a running Dask scheduler instead.  Bags an
    earlier run finished with the same input and options are skipped unless
    ``force``.  ``progress``: a progress.FleetProgress (start, bag_done).
    Raises BagError for usage errors (nothing is written then); a bag that
    cannot be converted is a failed BagResult, never an exception.
    """
    started = time.perf_counter()
    fleet_options = _fleet_options(options)
    _check(fleet_options, jobs)
    out_path = Path(os.path.abspath(out))
    check_out(out_path)
    bags = find_bags([Path(source) for source in sources], out_path)
    _check_out_outside_bags(out_path, bags)
    summary = FleetSummary(str(out))
    if progress is not None:
        progress.start(len(bags))
    results: dict[str, BagResult] = {}
    todo: list[BagJob] = []
    for bag in bags:
        job = BagJob(bag, str(out_path), fleet_options)
        done = None if force else _is_complete(out_path, job)
        if done is None:
            todo.append(job)
        else:
            results[bag.name] = done
            if progress is not None:
                progress.bag_done(0)
    if todo:
        workers = min(jobs or os.cpu_count() or 1, len(todo))
        with _client(workers, cluster) as client:  # a scheduler out of reach: nothing written
            _prepare(out, out_path)
            summary.workers = _workers(client)
            results.update(_run(client, todo, progress))
    else:
        _prepare(out, out_path)
    sweep_temporaries(out_path)
    summary.bags = [results[bag.name] for bag in bags]
    summary.seconds = time.perf_counter() - started
    return summary


def _prepare(out: PathArg, out_path: Path) -> None:
    """Create DIR and its manifest folder, and remove what a killed run left hidden."""
    try:
        (out_path / MANIFEST_DIR).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(
            Named('out', out), f'cannot write ({exc.strerror or exc})'
        ) from None
    sweep_temporaries(out_path)


def _run(client: Any, todo: Sequence[BagJob], progress: Any) -> dict[str, BagResult]:
    """Submit one task per bag and collect the results as they finish."""
    from distributed import as_completed

    token = secrets.token_hex(4)
    futures = {
        client.submit(convert_one, job, key=f'rotation_converter-{token}-{index}', pure=False): job
        for index, job in enumerate(todo)
    }
    results: dict[str, BagResult] = {}
    for future in as_completed(futures):
        job = futures[future]
        try:
            result = future.result()
        except Exception as exc:  # noqa: B902 - KilledWorker...: the bag failed, the others go on
            result = BagResult(
                job.source.name,
                str(job.source.path),
                FAILED,
                reason=f'its task failed ({type(exc).__name__}: {exc})'.replace('\n', ' '),
            )
        results[job.source.name] = result
        if progress is not None:
            progress.bag_done(result.messages, result.status == FAILED)
    return results
