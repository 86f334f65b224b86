"""CSV output: one row per sample, stamps as exact decimal seconds, floats as Python's shortest round-trip repr.

Formatting text is the slow part of writing CSV in Python, so chunks are
formatted in worker processes (in order) while the main process reads the
bag.  Columns: topic (the series name), header_stamp, receive_time,
frame_id, value columns, standard deviations (<angle>_std, with
--covariance: nan when not available, inf at gimbal lock), then gimbal_lock
(0/1) for Euler output.
"""

from __future__ import annotations

import os
import signal
from collections import deque
from concurrent.futures import Future, ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from .atomic import AtomicFile
from .conversion import Converted
from .errors import BagError

NANOSECONDS_PER_SECOND = 1_000_000_000
# Chunks smaller than this are formatted in the main process (starting workers would cost more).
POOL_MIN_ROWS = 8192
# At most this many formatted chunks per worker wait in memory to be written.
PENDING_PER_WORKER = 2
DEFAULT_WORKERS = min(2, os.cpu_count() or 1)
_CSV_SPECIAL = (',', '"', '\n', '\r')


def stamp_texts(ns: np.ndarray) -> list[str]:
    """Integer nanoseconds as 'sec.nnnnnnnnn' (exact, no float), e.g. 1700000000.000000005."""
    if len(ns) == 0:
        return []
    if int(ns.min()) >= 0:
        sec, frac = np.divmod(ns, NANOSECONDS_PER_SECOND)
        return list(map('%d.%09d'.__mod__, zip(sec.tolist(), frac.tolist())))
    sign = np.where(ns < 0, '-', '').tolist()
    sec, frac = np.divmod(np.abs(ns), NANOSECONDS_PER_SECOND)
    return list(map('%s%d.%09d'.__mod__, zip(sign, sec.tolist(), frac.tolist())))


def csv_field(text: str) -> str:
    """A CSV field: quoted (RFC 4180) when it holds a comma, quote or line break."""
    if any(special in text for special in _CSV_SPECIAL):
        return '"' + text.replace('"', '""') + '"'
    return text


def header_line(value_columns: Sequence[str], gimbal_lock: bool) -> bytes:
    """The CSV header row."""
    names = ['topic', 'header_stamp', 'receive_time', 'frame_id', *value_columns]
    if gimbal_lock:
        names.append('gimbal_lock')
    return (','.join(names) + '\n').encode()


def format_rows(
    topics: np.ndarray,
    stamped: np.ndarray,
    header_ns: np.ndarray,
    receive_ns: np.ndarray,
    frame_ids: np.ndarray,
    values: np.ndarray,
    gimbal_lock: Optional[np.ndarray],
) -> bytes:
    """CSV text (UTF-8) of rows; unstamped rows get an empty header_stamp; floats are repr (NaN -> 'nan')."""
    header = stamp_texts(header_ns)
    if not stamped.all():
        header = [text if keep else '' for text, keep in zip(header, stamped.tolist())]
    quoted = {name: csv_field(name) for name in set(frame_ids.tolist())}
    frames = [quoted[name] for name in frame_ids.tolist()]
    columns = [topics.tolist(), header, stamp_texts(receive_ns), frames, *values.T.tolist()]
    fmt = '%s,%s,%s,%s' + ',%r' * values.shape[1]
    if gimbal_lock is not None:
        columns.append(gimbal_lock.astype(np.int8).tolist())
        fmt += ',%d'
    return ('\n'.join(map((fmt).__mod__, zip(*columns))) + '\n').encode()


def _ignore_interrupts() -> None:
    """Workers leave Ctrl-C to the main process, which cleans up and stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class CsvOutput:
    """The --csv file: chunks of converted series in, rows (in receive-time order per chunk) out."""

    def __init__(
        self,
        path: Path,
        value_columns: Sequence[str],
        gimbal_lock: bool,
        workers: int = DEFAULT_WORKERS,
        std_columns: Sequence[str] = (),
    ) -> None:
        self.target = AtomicFile(path)
        self.std_columns = tuple(std_columns)
        self.value_columns = tuple(value_columns) + self.std_columns
        self.gimbal_lock = gimbal_lock
        self.workers = workers
        self.rows = 0
        self._pool: Optional[ProcessPoolExecutor] = None
        self._pending: deque[Future] = deque()

    def open(self) -> None:
        """Create the temporary file and write the header row."""
        self.target.open().write(header_line(self.value_columns, self.gimbal_lock))

    def write(self, converted: Sequence[Converted]) -> None:
        """Queue the rows of one chunk (all its series, merged in receive-time order)."""
        parts = [c for c in converted if len(c.values)]
        if not parts:
            return
        receive = np.concatenate([c.rows.receive_ns for c in parts])
        order = np.argsort(receive, kind='stable')
        args = (
            np.concatenate([np.full(len(c.values), c.rows.label, dtype=object) for c in parts])[
                order
            ],
            np.concatenate([np.full(len(c.values), c.rows.stamped) for c in parts])[order],
            np.concatenate([c.rows.stamp_ns for c in parts])[order],
            receive[order],
            np.concatenate([_frames(c) for c in parts])[order],
            np.concatenate([_values(c, bool(self.std_columns)) for c in parts])[order],
            np.concatenate([c.gimbal_lock for c in parts])[order] if self.gimbal_lock else None,
        )
        self.rows += len(receive)
        if self._pool is None and (self.workers < 1 or len(receive) < POOL_MIN_ROWS):
            self._drain(0)
            self._write(format_rows(*args))
            return
        if self._pool is None:
            self._pool = ProcessPoolExecutor(
                self.workers, mp_context=get_context(), initializer=_ignore_interrupts
            )
        self._pending.append(self._pool.submit(format_rows, *args))
        self._drain(self.workers * PENDING_PER_WORKER)

    def _drain(self, keep: int) -> None:
        while len(self._pending) > keep:
            self._write(self._pending.popleft().result())

    def _write(self, text: bytes) -> None:
        try:
            self.target.stream.write(text)
        except OSError as exc:
            raise BagError(str(self.target.final), f'cannot write ({exc.strerror or exc})') from None

    def finish(self) -> None:
        """Write what is queued and close the temporary file (publish_all moves it into place)."""
        self._drain(0)
        self._shutdown()
        self.target.finish()

    def discard(self) -> None:
        """Stop the workers and remove the temporary file."""
        for future in self._pending:
            future.cancel()
        self._pending.clear()
        self._shutdown()
        self.target.discard()

    def _shutdown(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def _values(converted: Converted, with_std: bool) -> np.ndarray:
    """The value columns, then the standard deviations when they are written."""
    return np.hstack((converted.values, converted.std)) if with_std else converted.values


def _frames(converted: Converted) -> np.ndarray:
    """frame_id column: the child frame for series keyed by it (TF), else the header's frame_id."""
    rows = converted.rows
    if rows.child_frame is not None:
        return np.full(len(converted.values), rows.child_frame, dtype=object)
    return rows.frame_ids
