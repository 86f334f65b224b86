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
``convert_fleet``: every bag of a fleet as one task, on worker processes here or a Dask cluster.

Local (default): ``jobs`` worker processes of this machine (pool.run_local),
started for the run, fed over pipes: nothing listens, so no one else can
send them work.  ``cluster='tls://host:8786'`` (or ``tcp://``): the same
task function goes to that Dask scheduler, whose workers must see the bags
and the output folder at the same paths; ``security`` (a
distributed.security.Security, see ``tls_security``) says how to reach it,
else Dask's configuration does.  Either way, the bags go out largest first
(by the size of their files), so that a long bag does not start last and
keep one worker busy after the others are done; a task whose worker died
runs again on another worker; a bag's partitions appear only once complete,
and its manifest record after them.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
import ipaddress
import os
from pathlib import Path
import secrets
import ssl
import time
from typing import Any, Optional, Union
from urllib.parse import urlsplit
import warnings

from .dataset import check_out, input_files, load_record, MANIFEST_DIR, sweep_temporaries
from .discovery import BagSource, find_bags, METADATA_FILE
from .pool import run_local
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

__all__ = ['ClusterSecurityWarning', 'FleetSummary', 'convert_fleet', 'tls_security']

PathArg = Union[str, 'os.PathLike[str]']
CONNECT_SECONDS = 10  # to reach a --cluster scheduler
SECURITY_SECTION = 'docs/fleet.md#security'
# The alerts of a scheduler that did not accept the client's certificate.
TLS_REFUSED = ('UNKNOWN_CA', 'CERTIFICATE_REQUIRED', 'BAD_CERTIFICATE')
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


class ClusterSecurityWarning(UserWarning):
    """A --cluster connection that is neither encrypted nor authenticated, beyond this machine."""


def tls_security(
    ca_file: Optional[PathArg] = None,
    cert: Optional[PathArg] = None,
    key: Optional[PathArg] = None,
) -> Any:
    """
    Return the distributed.security.Security of a TLS client: the CA, its certificate, its key.

    ``ca_file``: PEM file of the CA that signed the scheduler's certificate;
    ``cert``: PEM file of this client's certificate (its key too, if ``key``
    is not given); ``key``: PEM file of its private key.  What is not given
    comes from Dask's configuration (distributed.comm.tls).  Raises
    ParameterError, naming the file as tls_ca_file, tls_cert or tls_key (the
    command's --tls-* options), for a missing or unusable file.
    """
    from distributed.security import Security

    given = [
        Named(parameter, path)
        for parameter, path in (('tls_ca_file', ca_file), ('tls_cert', cert), ('tls_key', key))
        if path is not None
    ]
    for named in given:
        if not os.path.isfile(named.value):
            raise ParameterError(named, 'no such file')
    security = Security(
        tls_ca_file=None if ca_file is None else os.fspath(ca_file),
        tls_client_cert=None if cert is None else os.fspath(cert),
        tls_client_key=None if key is None else os.fspath(key),
        require_encryption=True,
    )
    try:
        security.get_connection_args('client')  # reads and checks the files
    except (ssl.SSLError, OSError, ValueError) as exc:
        files = [part for named in given[1:] for part in (', ', named)]
        raise ParameterError(
            given[0] if given else Named('tls_cert'),
            *files,
            *([': '] if files else []),
            f'not a usable certificate or key ({exc})',
        ) from None
    return security


def _loopback(host: str) -> bool:
    if host == 'localhost':
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _check_cluster(cluster: str, security: Any) -> Any:
    """Return the Security to reach ``cluster`` with; refuse (ParameterError) what cannot work."""
    from distributed.security import Security

    where = Named('cluster', cluster)
    parts = urlsplit(cluster if '://' in cluster else f'tcp://{cluster}')
    if parts.scheme not in ('tcp', 'tls'):
        return security  # another of Dask's transports (ucx://, ws://, ...): Dask's to judge
    tls = security is not None and security.get_connection_args('client').get('ssl_context')
    if parts.scheme == 'tcp':
        if tls:
            raise ParameterError(where, 'the --tls-* options need a tls:// address')
        if not _loopback(parts.hostname or ''):
            warnings.warn(
                f'{cluster} is neither encrypted nor authenticated: whoever reaches the '
                f'scheduler can run code on its workers; see {SECURITY_SECTION}',
                ClusterSecurityWarning,
                stacklevel=3,
            )
        return security
    security = Security() if security is None else security  # Dask's configuration
    if not security.get_connection_args('client').get('ssl_context'):
        raise ParameterError(
            where,
            'needs a certificate: give ',
            Named('tls_ca_file'),
            ', ',
            Named('tls_cert'),
            ' and ',
            Named('tls_key'),
            " (or set them in Dask's configuration, distributed.comm.tls)",
        )
    return security


@contextmanager
def _client(cluster: str, security: Any) -> Iterator[Any]:
    """Yield a Dask client of the scheduler at ``cluster``; ParameterError if it cannot connect."""
    from distributed import Client

    security = _check_cluster(cluster, security)
    tls = cluster.startswith('tls://')
    try:
        client = Client(cluster, timeout=CONNECT_SECONDS, security=security)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ParameterError(Named('cluster', cluster), *_connect_failure(exc, tls)) from None
    with client:
        yield client


def _connect_failure(exc: BaseException, tls: bool) -> tuple[Union[str, Named], ...]:
    """Say in one line why the scheduler could not be reached, with Dask's and ssl's reasons."""
    reasons: list[str] = []
    cause: Optional[BaseException] = exc
    while cause is not None and len(reasons) < 5:
        text = ' '.join(f'{type(cause).__name__}: {cause}'.split())
        if text not in reasons:
            reasons.append(text)
        cause = cause.__cause__ or cause.__context__
    detail = ' <- '.join(reasons)
    if 'CERTIFICATE_VERIFY_FAILED' in detail:
        problem = ("the scheduler's certificate is not signed by the CA of ", Named('tls_ca_file'))
    elif tls and any(word in detail for word in TLS_REFUSED):
        problem = ("the scheduler refused this client's certificate (", Named('tls_cert'), ')')
    elif tls and 'EOF occurred' in detail:
        problem = (
            "the scheduler ended the TLS handshake: it refused this client's certificate (",
            Named('tls_cert'),
            '), or it does not speak TLS',
        )
    elif tls and 'Timed out' not in detail:
        problem = ('no TLS connection with the scheduler (does it speak TLS?)',)
    elif not tls and 'ConnectionResetError' in detail:
        problem = ('the scheduler closed the connection (a TLS scheduler does: give tls://...)',)
    else:
        problem = ('cannot reach the scheduler',)
    return (*problem, f' ({detail})')


def _workers(client: Any) -> int:
    return len(client.scheduler_info().get('workers', {}))


def convert_fleet(
    sources: Sequence[PathArg],
    out: PathArg,
    options: Union[FleetOptions, Options, None] = None,
    jobs: Optional[int] = None,
    cluster: Optional[str] = None,
    *,
    security: Any = None,
    force: bool = False,
    progress: Any = None,
) -> FleetSummary:
    """
    Convert every bag of ``sources`` into the Hive dataset ``out``; say what became of each.

    ``sources``: bags or folders searched for bags (see discovery).
    ``options``: FleetOptions (or the bag tool's Options); ``jobs``: worker
    processes here (default: the machine's cores, at most one per bag);
    ``cluster``: address of a running Dask scheduler instead (a plain
    ``tcp://`` one beyond this machine warns, ClusterSecurityWarning), and
    ``security``: how to reach it (a distributed.security.Security, e.g. of
    ``tls_security``; default: Dask's configuration).  Bags an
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
    # Largest first: the last bags to start are the short ones, so the workers end together.
    todo.sort(key=_input_bytes, reverse=True)
    if todo and cluster is None:
        _prepare(out, out_path)
        summary.workers = min(jobs or os.cpu_count() or 1, len(todo))
        results.update(run_local(todo, summary.workers, progress))
    elif todo:
        with _client(cluster, security) as client:  # a scheduler out of reach: nothing written
            _prepare(out, out_path)
            summary.workers = _workers(client)
            results.update(_run(client, todo, progress))
    else:
        _prepare(out, out_path)
    sweep_temporaries(out_path)
    summary.bags = [results[bag.name] for bag in bags]
    summary.seconds = time.perf_counter() - started
    return summary


def _input_bytes(job: BagJob) -> int:
    """Return the size of the bag's files (0 when they cannot be listed)."""
    try:
        return sum(file['size'] for file in input_files(job.source))
    except OSError:
        return 0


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
    """Submit one task per bag to the Dask cluster and collect the results as they finish."""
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
