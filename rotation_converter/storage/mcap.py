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
One mcap storage file (https://mcap.dev/spec) read into packed batches.

The summary (schemas, channels, chunk indexes, statistics) is read when the footer is sound;
otherwise, what a killed recorder leaves, the data section is walked record by record and every
complete chunk whose CRC checks is read. Chunks are decompressed with ``zstandard`` ('zstd') and
``lz4.frame`` ('lz4'), and scanned for Message records with numpy: a run of records of one
length (what most sensor topics give) is found in one vectorized step.

Order: rosbags' mcap reader's. Chunks are taken by message start time (then summary order), a
chunk's messages by log time (then record order), and chunks that overlap in time are merged:
messages of equal time come from the chunk that starts earlier in the file first.
"""

from collections.abc import Iterator
from dataclasses import dataclass
import io
from pathlib import Path
import struct
from typing import Optional
import zlib

import numpy as np

from rotation_converter.storage.batching import concatenate, make_batch, reorder, take
from rotation_converter.storage.model import (
    Batch, Channel, StorageError, Truncation, Unsupported
)

MAGIC = b'\x89MCAP0\r\n'
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 1, 2, 3, 4, 5, 6
OP_MESSAGE_INDEX, OP_CHUNK_INDEX, OP_STATISTICS, OP_DATA_END = 7, 8, 11, 15
FOOTER_SIZE = 1 + 8 + 20 + len(MAGIC)
COMPRESSIONS = ('', 'zstd', 'lz4')
MESSAGE_HEADER = 2 + 4 + 8 + 8  # channel id, sequence, log time, publish time
# A chunk whose selected messages fill less than this share of it is copied compactly, so a
# batch does not keep the other topics' bytes.
DENSE = 0.5

_U16, _U32, _U64 = struct.Struct('<H'), struct.Struct('<I'), struct.Struct('<Q')
_CHUNK_HEAD = struct.Struct('<QQQI')  # start time, end time, uncompressed size, CRC


@dataclass(frozen=True)
class McapChannel:
    """A channel of the file with its schema: ids are the file's own."""

    id: int  # noqa: A003 (mcap's name)
    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema: str
    metadata: dict


@dataclass(frozen=True)
class ChunkRef:
    """Where a chunk is and what its index (or its own header) says of it."""

    start_time: int
    end_time: int
    offset: int  # of the chunk record (its opcode byte)
    length: int  # of the whole record, opcode and length included
    channel_ids: Optional[frozenset]  # the channels the index lists for it (None: unknown)
    counts: Optional[int]  # messages the index lists for it (None: unknown)


class _Reader:
    """Little-endian fields of one record body, read in order."""

    def __init__(self, data, where: str):
        self.data, self.at, self.where = memoryview(data), 0, where

    def take(self, size: int) -> memoryview:
        if self.at + size > len(self.data):
            raise ValueError(f'{self.where} ends inside a field')
        out = self.data[self.at:self.at + size]
        self.at += size
        return out

    def u16(self) -> int:
        return _U16.unpack(self.take(2))[0]

    def u32(self) -> int:
        return _U32.unpack(self.take(4))[0]

    def u64(self) -> int:
        return _U64.unpack(self.take(8))[0]

    def string(self) -> str:
        return bytes(self.take(self.u32())).decode('utf-8', errors='replace')

    def string_map(self) -> dict:
        sub = _Reader(self.take(self.u32()), self.where)
        out = {}
        while sub.at < len(sub.data):
            key = sub.string()
            out[key] = sub.string()
        return out


def decompress(compression: str, data, size: int) -> bytes:
    """One chunk's records, decompressed (ValueError when they do not decompress to ``size``)."""
    if compression == '':
        raw = data
    elif compression == 'zstd':
        import zstandard  # noqa: I001 (imported when a zstd chunk comes)

        try:
            raw = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        except zstandard.ZstdError as exc:
            raise ValueError(f'zstd data does not decompress ({exc})') from None
    elif compression == 'lz4':
        import lz4.frame  # noqa: I001 (imported when an lz4 chunk comes)

        try:
            raw = lz4.frame.decompress(bytes(data))
        except RuntimeError as exc:
            raise ValueError(f'lz4 data does not decompress ({exc})') from None
    else:
        raise KeyError(compression)
    if len(raw) != size:
        raise ValueError(f'decompresses to {len(raw)} bytes, its header says {size}')
    return raw


def scan_messages(buf: bytes, arr: np.ndarray) -> tuple[np.ndarray, list, Optional[str]]:
    """
    Find the records of one chunk's (or a file's) records region.

    Returns the positions of the Message records (int64), the other records as
    ``(opcode, position, body length)`` and a problem (None when the records fill ``buf``
    exactly). A run of records of equal length is checked in one vectorized step: record k of a
    run starting at p sits at p + k * (9 + length) exactly when records 0..k-1 have that length.
    Where runs are short (lengths that keep changing), records are stepped through one by one
    for a while.
    """
    end = len(buf)
    runs: list = []
    singles: list = []
    others: list = []
    pos = 0
    window = 64
    one_by_one = 0
    unpack = _U64.unpack_from
    problem = None
    while pos < end:
        if end - pos < 9:
            problem = f'{end - pos} stray bytes at the end of the records'
            break
        op = buf[pos]
        length = unpack(buf, pos + 1)[0]
        step = 9 + length
        if pos + step > end:
            problem = (f'a record (opcode 0x{op:02x}) of {length} bytes runs past the end of '
                       'the records')
            break
        if op != OP_MESSAGE:
            others.append((op, pos, length))
            pos += step
            continue
        if length < MESSAGE_HEADER:
            problem = f'a message record of {length} bytes is too short'
            break
        count = min((end - pos) // step, window)
        if one_by_one or count < 4:
            singles.append(pos)
            pos += step
            one_by_one = max(0, one_by_one - 1)
            continue
        if singles:
            runs.append(np.array(singles, dtype=np.int64))
            singles = []
        starts = pos + step * np.arange(count, dtype=np.int64)
        same = arr[starts] == OP_MESSAGE
        fields = arr[starts[:, None] + np.arange(1, 9)]
        same &= (fields == np.frombuffer(_U64.pack(length), dtype=np.uint8)).all(axis=1)
        good = count if same.all() else int(np.argmin(same))
        runs.append(starts[:good])
        pos += step * good
        window = window * 2 if good == count else 64
        if good < 16:
            one_by_one = 256
    if singles:
        runs.append(np.array(singles, dtype=np.int64))
    return _joined(runs), others, problem


def _joined(runs: list) -> np.ndarray:
    return np.concatenate(runs) if runs else np.zeros(0, dtype=np.int64)


def message_fields(arr: np.ndarray, positions: np.ndarray):
    """Channel ids, log times, data offsets and data lengths of the Message records there."""
    lengths = _gather(arr, positions + 1, 8, '<u8').astype(np.int64) - MESSAGE_HEADER
    channels = _gather(arr, positions + 9, 2, '<u2').astype(np.int64)
    times = _gather(arr, positions + 15, 8, '<i8')
    return channels, times, positions + 9 + MESSAGE_HEADER, lengths


def _gather(arr: np.ndarray, at: np.ndarray, size: int, dtype: str) -> np.ndarray:
    """Unaligned little-endian numbers of ``size`` bytes at byte offsets ``at``."""
    if not len(at):
        return np.zeros(0, dtype=dtype)
    return arr[at[:, None] + np.arange(size)].copy().view(dtype).reshape(-1)


class McapFile:
    """
    One mcap file: its channels, message counts and chunks.

    ``problem`` is set when the file is damaged (no footer or summary, a record cut short): its
    complete chunks are read, and ``truncated`` is True.
    """

    def __init__(self, path: Path):
        self.path = Path(path)
        self.channels: dict[int, McapChannel] = {}
        self.counts: Optional[dict[int, int]] = None
        self.chunks: list[ChunkRef] = []
        self.problem: Optional[str] = None
        self._schemas: dict[int, tuple[str, str, str]] = {}
        self._pending_channels: list = []
        try:
            self.file = open(self.path, 'rb')  # noqa: SIM115 (closed by close())
        except OSError as exc:
            raise StorageError(self.path, f'cannot open: {exc.strerror or exc}') from None
        try:
            self._open()
        except BaseException:
            self.file.close()
            raise

    def close(self) -> None:
        self.file.close()

    def _error(self, problem: str) -> StorageError:
        return StorageError(self.path, problem)

    def _open(self) -> None:
        f = self.file
        size = f.seek(0, io.SEEK_END)
        f.seek(0)
        head = f.read(8 + 9)
        if len(head) < 8 or head[:8] != MAGIC:
            raise self._error('not an mcap file (no mcap magic at its start)')
        if len(head) < 17 or head[8] != OP_HEADER:
            raise self._error('truncated mcap: no header record after the magic')
        length = _U64.unpack_from(head, 9)[0]
        body = f.read(length)
        if len(body) != length:
            raise self._error('truncated mcap: the header record is cut short')
        profile = _Reader(body, 'the header').string()
        if profile != 'ros2':
            raise Unsupported(self.path, f'mcap profile {profile!r} is not ros2')
        self.data_start = 17 + length
        self.size = size
        summary = self._footer_summary()
        if summary is not None:
            self._read_summary(*summary)
            self._add_channels()
        if not self.chunks or not self.channels:
            self._walk()
            self._add_channels()
        if not self.channels:
            raise self._error(self.problem or 'mcap file with no channel')

    def _footer_summary(self) -> Optional[tuple[int, int]]:
        """(summary start, summary end) when the footer is sound and points at a summary."""
        f = self.file
        if self.size < self.data_start + FOOTER_SIZE:
            self.problem = f'no footer: the file ends at byte {self.size}'
            return None
        f.seek(self.size - FOOTER_SIZE)
        footer = f.read(FOOTER_SIZE)
        if (footer[-8:] != MAGIC or footer[0] != OP_FOOTER
                or _U64.unpack_from(footer, 1)[0] != 20):
            self.problem = f'no footer: the file ends at byte {self.size} without the mcap end'
            return None
        summary_start = _U64.unpack_from(footer, 9)[0]
        summary_offset_start = _U64.unpack_from(footer, 17)[0]
        end = self.size - FOOTER_SIZE
        if summary_start == 0:
            return None
        if not self.data_start <= summary_start <= end:
            raise self._error(f'mcap footer points at a summary at byte {summary_start}, '
                              f'outside the file ({self.size} bytes)')
        if summary_offset_start and summary_start <= summary_offset_start <= end:
            end = summary_offset_start
        return summary_start, end

    def _read_summary(self, start: int, end: int) -> None:
        f = self.file
        f.seek(start)
        data = f.read(end - start)
        pos = 0
        while pos + 9 <= len(data):
            op = data[pos]
            length = _U64.unpack_from(data, pos + 1)[0]
            body = memoryview(data)[pos + 9:pos + 9 + length]
            if len(body) != length:
                raise self._error(f'mcap summary record at byte {start + pos} is cut short')
            self._record(op, body, start + pos)
            pos += 9 + length

    def _record(self, op: int, body, where: int) -> None:
        """Take in a Schema, Channel, ChunkIndex or Statistics record."""
        read = _Reader(body, f'record at byte {where}')
        try:
            if op == OP_SCHEMA:
                key = read.u16()
                name, encoding = read.string(), read.string()
                self._schemas[key] = (name, encoding, read.string())
            elif op == OP_CHANNEL:
                key, schema_id = read.u16(), read.u16()
                topic, encoding = read.string(), read.string()
                self._pending_channels.append((key, schema_id, topic, encoding,
                                               read.string_map()))
            elif op == OP_CHUNK_INDEX:
                start_time, end_time, offset, length = (read.u64() for _ in range(4))
                index = read.take(read.u32())
                offsets = dict(struct.iter_unpack('<HQ', index)) if len(index) % 10 == 0 else {}
                index_length = read.u64()
                compression = read.string()
                if compression not in COMPRESSIONS:
                    raise Unsupported(self.path, f'mcap chunk compression {compression!r} is '
                                      'not read here')
                self.chunks.append(ChunkRef(start_time, end_time, offset, length,
                                            frozenset(offsets),
                                            _indexed_count(offsets, offset + length,
                                                           index_length)))
            elif op == OP_STATISTICS:
                read.take(8 + 2 + 4 * 4 + 8 + 8)
                counts = read.take(read.u32())
                self.counts = dict(struct.iter_unpack('<HQ', counts))
        except ValueError as exc:
            raise self._error(f'mcap {exc}') from None

    def _add_channels(self) -> None:
        for key, schema_id, topic, encoding, metadata in self._pending_channels:
            name, schema_encoding, text = self._schemas.get(schema_id, ('', '', ''))
            if key not in self.channels:
                self.channels[key] = McapChannel(key, topic, encoding, name, schema_encoding,
                                                 text, metadata)
        self._pending_channels = []

    def _walk(self) -> None:
        """
        Walk the data section record by record (no summary to go by, or a damaged file).

        Chunks are decompressed here to find the schemas and channels they hold; one that
        fails its CRC is listed all the same (reading it reports it).
        """
        self.chunks = []
        f = self.file
        pos, end = self.data_start, self.size
        f.seek(pos)
        while True:
            head = f.read(9)
            if not head:
                self.problem = f'no footer: the file ends at byte {pos} after a complete record'
                return
            if len(head) < 9:
                self.problem = f'no footer: the file ends at byte {end} inside a record header'
                return
            op = head[0]
            length = _U64.unpack_from(head, 1)[0]
            if op in (OP_DATA_END, OP_FOOTER):
                if self.problem is not None:
                    self.problem = (f'no footer: the file ends at byte {self.size} after its '
                                    'data section')
                return
            if pos + 9 + length > end:
                what = 'a chunk' if op == OP_CHUNK else f'a record (opcode 0x{op:02x})'
                self.problem = (f'no footer: the file ends at byte {end} inside {what} '
                                f'at byte {pos}')
                return
            if op == OP_CHUNK:
                self._walk_chunk(pos, f.read(length))
            elif op in (OP_SCHEMA, OP_CHANNEL):
                self._record(op, f.read(length), pos)
            elif op == OP_MESSAGE:
                raise Unsupported(self.path, 'mcap messages outside chunks are not read here')
            else:
                f.seek(length, io.SEEK_CUR)
            pos += 9 + length

    def _walk_chunk(self, pos: int, body: bytes) -> None:
        try:
            raw = self._chunk_records(pos, body)
        except ChunkError:
            self.chunks.append(ChunkRef(0, 0, pos, 9 + len(body), None, None))
            return
        start_time, end_time = _CHUNK_HEAD.unpack_from(body, 0)[:2]
        self.chunks.append(ChunkRef(start_time, end_time, pos, 9 + len(body), None, None))
        arr = np.frombuffer(raw, dtype=np.uint8)
        _, others, problem = scan_messages(raw, arr)
        for op, at, length in others:
            if op in (OP_SCHEMA, OP_CHANNEL):
                self._record(op, memoryview(raw)[at + 9:at + 9 + length], pos)

    def _chunk_records(self, pos: int, body) -> bytes:
        """Return a chunk record's records, decompressed and CRC-checked (or raise ChunkError)."""
        try:
            read = _Reader(body, f'chunk at byte {pos}')
            _start, _end, size, crc = _CHUNK_HEAD.unpack(read.take(_CHUNK_HEAD.size))
            compression = read.string()
            data = read.take(read.u64())
        except ValueError:
            raise ChunkError(f'chunk at byte {pos} has a damaged header') from None
        try:
            raw = decompress(compression, data, size)
        except KeyError:
            raise Unsupported(self.path,
                              f'mcap chunk compression {compression!r} is not read here') from None
        except ValueError as exc:
            raise ChunkError(f'chunk at byte {pos}: {exc}') from None
        if crc and zlib.crc32(raw) != crc:
            raise ChunkError(f'chunk at byte {pos} fails its CRC')
        return raw

    def read_chunk(self, chunk: ChunkRef, wanted: set) -> tuple[Optional[Batch], int, int, str]:
        """
        One chunk's messages of the ``wanted`` channels (file ids), sorted by log time.

        Returns (batch or None, messages of all channels in it, their latest log time or -1,
        problem or '').
        """
        self.file.seek(chunk.offset)
        record = self.file.read(chunk.length)
        if len(record) != chunk.length or record[0] != OP_CHUNK:
            return None, 0, -1, f'chunk at byte {chunk.offset} is not where the index says'
        try:
            raw = self._chunk_records(chunk.offset, memoryview(record)[9:])
        except ChunkError as exc:
            return None, 0, -1, str(exc)
        arr = np.frombuffer(raw, dtype=np.uint8)
        positions, _, problem = scan_messages(raw, arr)
        channels, times, offsets, lengths = message_fields(arr, positions)
        latest = int(times.max()) if len(times) else -1
        keep = np.isin(channels, np.fromiter(wanted, dtype=np.int64, count=len(wanted)))
        problem = f'chunk at byte {chunk.offset}: {problem}' if problem else ''
        if not keep.any():
            return None, len(positions), latest, problem
        channels, times, offsets, lengths = (
            channels[keep], times[keep], offsets[keep], lengths[keep])
        order = np.argsort(times, kind='stable')
        if not np.array_equal(order, np.arange(len(order))):
            channels, times, offsets, lengths = (
                channels[order], times[order], offsets[order], lengths[order])
        if lengths.sum() < DENSE * len(raw):
            buffer, offsets = _compact(raw, offsets, lengths)
        else:
            buffer = arr
        return make_batch(channels, times, buffer, offsets, lengths), len(positions), latest, \
            problem


class ChunkError(Exception):
    """A chunk that cannot be read (damaged): its messages are left out."""


def _indexed_count(offsets: dict, records_end: int, index_length: int) -> Optional[int]:
    """Messages a chunk index lists: its message index records' sizes (16 bytes a message)."""
    if not offsets:
        return 0
    starts = sorted(offsets.values()) + [records_end + index_length]
    return sum(max(0, (b - a - 15) // 16) for a, b in zip(starts, starts[1:]))


def _compact(raw: bytes, offsets: np.ndarray, lengths: np.ndarray):
    """Return the messages' bytes copied end to end, and their new offsets."""
    view = memoryview(raw)
    buffer = np.frombuffer(
        b''.join([view[o:o + n] for o, n in zip(offsets.tolist(), lengths.tolist())]),
        dtype=np.uint8)
    new = np.zeros(len(lengths), dtype=np.int64)
    np.cumsum(lengths[:-1], out=new[1:])
    return buffer, new


def _merge_pool(pool: list, before: Optional[int]):
    """
    Take from ``pool`` (chunk batches with their file offsets) the messages before ``before``.

    Returns (the messages in rosbags' order: log time, then the chunk's offset in the file, then
    their order in the chunk; the pool left).
    """
    if before is None:
        ready, left = pool, []
    else:
        ready, left = [], []
        for offset, batch in pool:
            cut = int(np.searchsorted(batch.receive_ns, before, side='left'))
            if cut:
                ready.append((offset, take(batch, 0, cut)))
            if cut < len(batch):
                left.append((offset, take(batch, cut, len(batch))))
    if len(ready) > 1:
        ready.sort(key=lambda item: item[0])
        merged = concatenate([batch for _, batch in ready])
        ranks = np.concatenate([np.full(len(b), i) for i, (_, b) in enumerate(ready)])
        return [reorder(merged, np.lexsort((ranks, merged.receive_ns)))], left
    return [batch for _, batch in ready], left


def read_messages(mcap: McapFile, wanted: set, truncations: list) -> Iterator[Batch]:
    """
    Yield the messages of the ``wanted`` channels (file ids) of ``mcap``, in rosbags' order.

    Appends a ``(messages of all channels recovered, latest log time, problem)`` tuple to
    ``truncations`` once done if the file is damaged. Holds one chunk (and the part of
    overlapping chunks not yet due) at a time.
    """
    chunks = sorted(enumerate(mcap.chunks), key=lambda item: (item[1].start_time, item[0]))
    chunks = [chunk for _, chunk in chunks]
    problems = [mcap.problem] if mcap.problem else []
    recovered, latest = 0, -1
    pool: list = []
    for i, chunk in enumerate(chunks):
        if chunk.channel_ids is not None and not (chunk.channel_ids & wanted):
            recovered += chunk.counts or 0
            latest = max(latest, chunk.end_time if chunk.counts else -1)
            continue
        batch, count, last, problem = mcap.read_chunk(chunk, wanted)
        recovered += count
        latest = max(latest, last)
        if problem:
            problems.append(problem)
        if batch is not None:
            pool.append((chunk.offset, batch))
        if pool:
            following = chunks[i + 1].start_time if i + 1 < len(chunks) else None
            ready, pool = _merge_pool(pool, following)
            yield from ready
    if pool:
        yield from _merge_pool(pool, None)[0]
    if problems:
        truncations.append((recovered, latest if latest >= 0 else None, '; '.join(problems)))


class McapSource:
    """An mcap file as the recording reads it: its channels (file ids) and messages."""

    storage = 'mcap'

    def __init__(self, path: Path):
        self.path = Path(path)
        self.mcap = McapFile(self.path)
        self.note: Optional[str] = None
        counts = self.mcap.counts
        self.channels = [
            Channel(c.id, c.topic, c.schema_name, c.message_encoding, c.schema_encoding,
                    c.schema, c.metadata.get('offered_qos_profiles', ''),
                    c.metadata.get('topic_type_hash', ''),
                    None if counts is None else counts.get(c.id, 0))
            for c in self.mcap.channels.values()
        ]

    def read(self, wanted: set, truncations: list, size: int = 65536) -> Iterator[Batch]:
        """
        Yield the messages of the ``wanted`` channels; a damaged file adds a truncation.

        Batches are a chunk's messages (``size`` is not used: a chunk is read whole anyway).
        """
        found: list = []
        yield from read_messages(self.mcap, set(wanted), found)
        for recovered, latest, problem in found:
            truncations.append(Truncation(str(self.path), recovered, latest, problem))

    def close(self) -> None:
        self.mcap.close()
