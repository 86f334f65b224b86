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
The --csv and --parquet outputs: chunks of converted series to rotation_converter.files.tables.

One row per sample, the rows of a chunk merged in receive-time order;
columns and their text or types as rotation_converter.files.tables says.  Each
file is written under a hidden temporary name (AtomicFile) that
``publish_all`` moves into place with the other outputs.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any, Optional

import numpy as np

from .conversion import Converted, Options, std_columns, value_columns
from .outputs import Needs, RawMessages
from .. import core
from ..files.atomic import AtomicFile
from ..files.errors import BagError
from ..files.tables import Block, csv_header, Layout, open_parquet, parquet_table, write_csv_rows
from ..messages.vocabulary import angle_unit

__all__ = ['CsvOutput', 'ParquetOutput', 'block_of', 'table_layout']

# Angles outside Euler output.
ANGLE_COLUMNS = {'angle', 'rotation_vector_x', 'rotation_vector_y', 'rotation_vector_z'}


def table_layout(options: Options, with_topic: bool = True) -> Layout:
    """Return the columns and description (representation, axes, units) of ``options``' table."""
    values = value_columns(options)
    stds = std_columns(options)
    unit = angle_unit(options.degrees)
    units = tuple(
        unit if options.to == 'euler' or name in ANGLE_COLUMNS else '' for name in values
    ) + (unit,) * len(stds)
    description: dict[str, Any] = {
        'representation': options.to,
        'units': angle_unit(options.degrees, spelled_out=True),
        'quaternion_order': 'x, y, z, w',
        'unwrap': options.unwrap,
        'normalize': options.normalize,
    }
    if options.to == 'euler' or options.covariance:
        convention = core.euler_convention(options.axes)
        description['axes'] = convention.name
        description['angles'] = list(core.euler_angle_names(options.axes))
    if options.vector_input is not None:
        description['vector_input'] = options.vector_input
    if options.covariance:
        description['covariance_interpretation'] = options.covariance_interpretation
    return Layout(values + stds, options.to == 'euler', description, units, with_topic)


def block_of(converted: Sequence[Converted], layout: Layout) -> Optional[Block]:
    """Merge the rows of one chunk's series in receive-time order (None when it has none)."""
    parts = [c for c in converted if len(c.values)]
    if not parts:
        return None
    with_std = parts[0].std is not None
    if len(parts) == 1:
        part = parts[0]
        return Block(
            part.rows.label,
            part.rows.stamped,
            part.rows.stamp_ns,
            part.rows.receive_ns,
            _frames(part),
            _values(part, with_std),
            part.gimbal_lock if layout.gimbal_lock else None,
        )
    receive = np.concatenate([c.rows.receive_ns for c in parts])
    order = np.argsort(receive, kind='stable')
    return Block(
        np.concatenate([np.full(len(c.values), c.rows.label, dtype=object) for c in parts])[order],
        np.concatenate([np.full(len(c.values), c.rows.stamped) for c in parts])[order],
        np.concatenate([c.rows.stamp_ns for c in parts])[order],
        receive[order],
        np.concatenate([_frames(c) for c in parts])[order],
        np.concatenate([_values(c, with_std) for c in parts])[order],
        np.concatenate([c.gimbal_lock for c in parts])[order] if layout.gimbal_lock else None,
    )


def _values(converted: Converted, with_std: bool) -> np.ndarray:
    """Return the value columns, then the standard deviations when they are written."""
    return np.hstack((converted.values, converted.std)) if with_std else converted.values


def _frames(converted: Converted) -> np.ndarray:
    """frame_id column: the child frame for series keyed by it (TF), else the header's frame_id."""
    rows = converted.rows
    if rows.child_frame is not None:
        return np.full(len(converted.values), rows.child_frame, dtype=object)
    return rows.frame_ids


class _TableOutput:
    """
    A file of rows of ``layout``; the bag tool's output interface (outputs.py).

    Each chunk's rows are written by a thread of this output, one chunk at a
    time, while the next chunk is read: formatting and writing (Arrow, without
    the GIL) overlap with reading and decoding.
    """

    needs = Needs()

    def __init__(self, path: Path, layout: Layout) -> None:
        self.path = path
        self.target = AtomicFile(path)
        self.layout = layout
        self.rows = 0
        self._writer_thread: Optional[ThreadPoolExecutor] = None
        self._pending: Optional[Future] = None

    def describe(self) -> str:
        """Return the path and the rows written."""
        return f'{self.path} ({self.rows} rows)'

    def create(self) -> None:
        """Create the temporary file."""
        self.target.create()

    def write(self, raw: RawMessages, converted: Sequence[Converted]) -> None:
        """Append the rows of one chunk (all its series, merged in receive-time order)."""
        block = block_of(converted, self.layout)
        if block is None:
            return
        self._wait()  # the previous chunk's rows are in the file first
        self.rows += len(block)
        if self._writer_thread is None:
            self._writer_thread = ThreadPoolExecutor(1, thread_name_prefix='table-writer')
        self._pending = self._writer_thread.submit(self._write, block)

    def _wait(self) -> None:
        """Wait for the chunk being written; its failure is a BagError naming the file."""
        pending, self._pending = self._pending, None
        if pending is None:
            return
        try:
            pending.result()
        except OSError as exc:
            raise BagError(
                str(self.target.final), f'cannot write ({exc.strerror or exc})'
            ) from None

    def _stop_writer(self) -> None:
        """Wait for the chunk being written (its failure ignored) and end the thread."""
        if self._pending is not None:
            self._pending.exception()  # waits
            self._pending = None
        if self._writer_thread is not None:
            self._writer_thread.shutdown(wait=True)
            self._writer_thread = None

    def _write(self, block: Block) -> None:
        raise NotImplementedError

    def _close(self) -> None:
        """Write what the format needs at the end."""

    def finish(self) -> None:
        """Complete and close the temporary file (publish_all moves it into place)."""
        try:
            self._wait()
        finally:
            self._stop_writer()
        try:
            self._close()
        except OSError as exc:
            raise BagError(
                str(self.target.final), f'cannot write ({exc.strerror or exc})'
            ) from None
        self.target.finish()

    def discard(self) -> None:
        """Remove the temporary file."""
        self._stop_writer()
        self.target.discard()


class CsvOutput(_TableOutput):
    """The --csv file: a header row, then one row per sample."""

    def create(self) -> None:
        """Create the temporary file and write the header row."""
        self.target.create().write(csv_header(self.layout))

    def _write(self, block: Block) -> None:
        write_csv_rows(self.target.stream, block, self.layout)


class ParquetOutput(_TableOutput):
    """The --parquet file: one row group per chunk, the description in the file metadata."""

    def create(self) -> None:
        """Create the temporary file and start the Parquet file in it."""
        self._writer = open_parquet(self.target.create(), self.layout)

    def _write(self, block: Block) -> None:
        self._writer.write_table(parquet_table(block, self.layout))

    def _close(self) -> None:
        self._writer.close()

    def discard(self) -> None:
        """Remove the temporary file."""
        self._stop_writer()
        writer = getattr(self, '_writer', None)
        if writer is not None:
            try:
                writer.close()
            except OSError:
                pass  # the file goes anyway
        super().discard()
