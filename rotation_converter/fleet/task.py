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
One bag of a fleet, converted where a Dask worker runs it: the task, its options and its result.

``convert_one`` converts one recording with the bag tool's pipeline
(convert_bag: the same series, values and columns as the ``bag`` command)
into one partition file per series, then records the bag in the manifest
(with ``truncated``: what a damaged recording gave, or null).
Every failure of the bag (corrupt, unreadable, a missing topic) is its
result, never an exception: the other bags go on.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
import resource
import time
from typing import Any, Optional

from .compare import CompareOptions, remove_comparison, update_comparison
from .dataset import input_files, partition_path, remove_bag, write_record
from .discovery import BagSource
from .. import __version__
from ..bag import block_of, convert_bag, Converted, not_converted_text, Options, table_layout
from ..files.atomic import AtomicFile, publish_all
from ..files.errors import BagError
from ..files.tables import Block, csv_header, Layout, open_parquet, parquet_table, write_csv_rows

__all__ = ['FORMATS', 'BagJob', 'BagResult', 'FleetOptions', 'convert_one']

FORMATS = ('parquet', 'csv')
CONVERTED, COMPLETE, FAILED = 'converted', 'complete', 'failed'
ROW_GROUP_ROWS = 65536  # rows a Parquet partition collects before writing a row group
KIB = 1024  # ru_maxrss is in KiB on Linux


@dataclass(frozen=True)
class FleetOptions:
    """
    What to convert and how: the bag command's conversion options, topics, field paths, format.

    ``topics``: the topics to convert (default: every topic with an
    orientation); ``fields``: 'TOPIC:PATH' field paths; ``file_format``:
    parquet or csv; ``compare``: two sources to compare in each bag (one
    row per bag in DIR_compare, see fleet/compare.py).
    """

    conversion: Options = Options()
    topics: Optional[tuple[str, ...]] = None
    fields: Optional[tuple[str, ...]] = None
    file_format: str = 'parquet'
    compare: Optional[CompareOptions] = None

    def record(self) -> dict[str, Any]:
        """Return the options as the manifest stores them (JSON)."""
        record = asdict(self)
        # Stored as 'format', its name in manifests written before, so those bags still match.
        record['format'] = record.pop('file_format')
        for key in ('topics', 'fields'):
            if record[key] is not None:
                record[key] = list(record[key])
        if record['compare'] is None:
            del record['compare']  # as manifests written before --compare existed hold it
        return record


@dataclass(frozen=True)
class BagJob:
    """One task: a bag, the dataset folder (absolute), the options."""

    source: BagSource
    out: str
    options: FleetOptions


@dataclass(frozen=True)
class BagResult:
    """
    What became of one bag: converted, complete (done by an earlier run), or failed (why).

    ``peak_rss``: peak resident memory (bytes) of the worker process that
    converted it, so far; ``truncated``: the one line of what a damaged
    recording gave ('' when it was whole).
    """

    name: str
    path: str
    status: str
    reason: str = ''
    messages: int = 0
    rows: int = 0
    partitions: int = 0
    notes: tuple[str, ...] = ()
    peak_rss: int = 0
    seconds: float = 0.0
    truncated: str = ''


@dataclass
class _Partition:
    target: AtomicFile
    path: str
    topic: str
    writer: Any = None
    pending: list = field(default_factory=list)
    pending_rows: int = 0
    rows: int = 0


class PartitionSet:
    """The partition files of one bag, one per series, built as hidden temporaries beside them."""

    def __init__(self, out: Path, bag: str, layout: Layout, fmt: str) -> None:
        self.out = out
        self.bag = bag
        self.layout = layout
        self.format = fmt
        self.partitions: dict[str, _Partition] = {}

    def add_chunk(self, converted: Sequence[Converted]) -> None:
        """Append the rows of one chunk (the pipeline's chunk_sink), per topic in receive order."""
        by_label: dict[str, list[Converted]] = {}
        for item in converted:
            by_label.setdefault(item.rows.label, []).append(item)
        for label, items in by_label.items():
            block = block_of(items, self.layout)
            if block is not None:
                self._add(label, block)

    def _add(self, label: str, block: Block) -> None:
        part = self.partitions.get(label)
        if part is None:
            relative = partition_path(label, self.bag, self.format)
            final = self.out / relative
            final.parent.mkdir(parents=True, exist_ok=True)
            part = _Partition(AtomicFile(final), relative, label)
            self.partitions[label] = part
            stream = part.target.create()
            if self.format == 'csv':
                stream.write(csv_header(self.layout))
            else:
                part.writer = open_parquet(stream, self.layout)
        part.rows += len(block)
        if self.format == 'csv':
            write_csv_rows(part.target.stream, block, self.layout)
            return
        part.pending.append(parquet_table(block, self.layout))
        part.pending_rows += len(block)
        if part.pending_rows >= ROW_GROUP_ROWS:
            self._flush(part)

    @staticmethod
    def _flush(part: _Partition) -> None:
        if part.pending:
            import pyarrow as pa

            part.writer.write_table(pa.concat_tables(part.pending), row_group_size=None)
            part.pending, part.pending_rows = [], 0

    def finish(self) -> None:
        """Complete and close every temporary file."""
        for part in self.partitions.values():
            if part.writer is not None:
                self._flush(part)
                part.writer.close()
            part.target.finish()

    def publish(self) -> None:
        """Rename every temporary into place (all or none)."""
        publish_all([part.target for part in self._ordered()])

    def discard(self) -> None:
        """Remove every temporary file."""
        for part in self.partitions.values():
            part.target.discard()

    def _ordered(self) -> Sequence[_Partition]:
        return [self.partitions[label] for label in sorted(self.partitions)]

    def manifest(self) -> list[dict[str, Any]]:
        """Return the partitions as the manifest lists them."""
        return [
            {'path': part.path, 'topic': part.topic, 'rows': part.rows} for part in self._ordered()
        ]


def _peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * KIB


def bag_record(job: BagJob, files: list[dict[str, Any]]) -> dict[str, Any]:
    """Return what identifies a finished bag: input files, options, format, version."""
    return {
        'bag': job.source.name,
        'input': str(job.source.path),
        'files': files,
        'options': job.options.record(),
        'format': job.options.file_format,
        'version': __version__,
    }


def convert_one(job: BagJob) -> BagResult:
    """Convert one bag into its partitions and record it in the manifest (runs on a worker)."""
    started = time.perf_counter()
    out = Path(job.out)
    name, options = job.source.name, job.options
    try:
        files = input_files(job.source)
        remove_bag(out, name)
        remove_comparison(out, name)
        parts = PartitionSet(
            out, name, table_layout(options.conversion, with_topic=False), options.file_format
        )
        try:
            summary = convert_bag(
                [job.source.path],
                options.conversion,
                topics=options.topics,
                fields=options.fields,
                chunk_sink=parts.add_chunk,
                allow_empty=True,
            )
            parts.finish()
            parts.publish()
            compare_note = update_comparison(
                out, name, job.source.path, options.compare, options.conversion,
                options.file_format,
            )
        except BaseException:
            parts.discard()
            remove_bag(out, name)
            remove_comparison(out, name)
            raise
        notes = list(summary.notes)
        if summary.not_converted:
            notes.append(f'not converted: {not_converted_text(summary.not_converted)}')
        if compare_note:
            notes.append(compare_note)
        if summary.truncated is not None:
            notes.append(summary.truncated.line())
        partitions = parts.manifest()
        record = bag_record(job, files)
        record.update(
            partitions=partitions,
            messages=summary.messages_read,
            samples=summary.samples,
            rejected=summary.rejected,
            gimbal_locks=summary.gimbal_locks,
            notes=notes,
            truncated=None if summary.truncated is None else summary.truncated.record(),
        )
        write_record(out, record)
    except BagError as exc:
        return _failed(job, str(exc), started)
    except OSError as exc:
        return _failed(job, f'{exc.filename or out}: {exc.strerror or exc}', started)
    except Exception as exc:  # noqa: B902 - a bug must not stop the other bags; it is reported
        return _failed(job, f'{type(exc).__name__}: {exc}', started)
    return BagResult(
        name,
        str(job.source.path),
        CONVERTED,
        messages=summary.messages_read,
        rows=sum(p['rows'] for p in partitions),
        partitions=len(partitions),
        notes=tuple(notes),
        peak_rss=_peak_rss(),
        seconds=time.perf_counter() - started,
        truncated='' if summary.truncated is None else summary.truncated.line(),
    )


def _failed(job: BagJob, reason: str, started: float) -> BagResult:
    return BagResult(
        job.source.name,
        str(job.source.path),
        FAILED,
        reason=reason,
        peak_rss=_peak_rss(),
        seconds=time.perf_counter() - started,
    )
