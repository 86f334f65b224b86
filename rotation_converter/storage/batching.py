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
Packed batches put together, cut to size and merged by receive time.

A reader of one storage file yields sorted batches of any size; these helpers make the batches
``StorageBag.batches`` yields: at most ``max_messages`` each, one file's after another, or
several files merged by receive time (ties: the earlier file first).
"""

from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from rotation_converter.storage.model import Batch

_EMPTY = np.zeros(0, dtype=np.int64)


def readonly(array: np.ndarray) -> np.ndarray:
    """Return ``array`` made read-only (a view when it is writable)."""
    if array.flags.writeable:
        array = array.view()
        array.flags.writeable = False
    return array


def make_batch(channel_ids, receive_ns, buffer, offsets, lengths) -> Batch:
    """Return a Batch of int64 arrays and a read-only uint8 buffer."""
    return Batch(
        np.asarray(channel_ids, dtype=np.int64), np.asarray(receive_ns, dtype=np.int64),
        readonly(np.asarray(buffer, dtype=np.uint8)), np.asarray(offsets, dtype=np.int64),
        np.asarray(lengths, dtype=np.int64),
    )


def take(batch: Batch, start: int, stop: int) -> Batch:
    """Messages ``start:stop`` of ``batch``, sharing its buffer."""
    return Batch(batch.channel_ids[start:stop], batch.receive_ns[start:stop], batch.buffer,
                 batch.offsets[start:stop], batch.lengths[start:stop])


def concatenate(batches: Sequence[Batch]) -> Batch:
    """
    One batch of ``batches`` one after another (their messages' order kept).

    Only the byte range each batch's messages span is copied: a slice of a large buffer does not
    drag the rest of it along.
    """
    batches = [b for b in batches if len(b)]
    if len(batches) == 1:
        return batches[0]
    if not batches:
        return make_batch(_EMPTY, _EMPTY, np.zeros(0, dtype=np.uint8), _EMPTY, _EMPTY)
    pieces, offsets, at = [], [], 0
    for b in batches:
        low = int(b.offsets.min())
        high = int((b.offsets + b.lengths).max())
        pieces.append(b.buffer[low:high])
        offsets.append(b.offsets - low + at)
        at += high - low
    return make_batch(
        np.concatenate([b.channel_ids for b in batches]),
        np.concatenate([b.receive_ns for b in batches]),
        np.concatenate(pieces), np.concatenate(offsets),
        np.concatenate([b.lengths for b in batches]),
    )


def rebatch(batches: Iterable[Batch], max_messages: int) -> Iterator[Batch]:
    """Yield the messages of ``batches`` in their order, ``max_messages`` per batch at most."""
    if max_messages < 1:
        raise ValueError(f'max_messages must be at least 1, not {max_messages}')
    pending: list[Batch] = []
    count = 0
    for batch in batches:
        start = 0
        while start < len(batch):
            stop = min(len(batch), start + max_messages - count)
            pending.append(take(batch, start, stop))
            count += stop - start
            start = stop
            if count == max_messages:
                full = concatenate(pending)
                pending, count = [], 0  # the pieces' buffers are not held while it is read
                yield full
    if count:
        yield concatenate(pending)


def merge(sources: Sequence[Iterator[Batch]]) -> Iterator[Batch]:
    """
    Yield the messages of several sorted batch streams merged by receive time.

    Each stream must be in receive-time order; messages of equal time keep their stream's order
    and come from the earlier stream first. Holds one batch of each stream at most.
    """
    current: list = [None] * len(sources)

    def refill(i):
        for batch in sources[i]:
            if len(batch):
                return batch
        return None

    for i in range(len(sources)):
        current[i] = refill(i)
    while True:
        live = [i for i, b in enumerate(current) if b is not None]
        if not live:
            return
        if len(live) == 1:
            i = live[0]
            yield current[i]
            yield from (b for b in sources[i] if len(b))
            return
        # The stream whose batch ends earliest bounds what is safe to emit: every later message
        # of every stream is at or after its last time.
        lasts = [int(current[i].receive_ns[-1]) for i in live]
        bound = min(lasts)
        first = live[lasts.index(bound)]
        parts, keys, files = [], [], []
        for i in live:
            batch = current[i]
            cut = int(np.searchsorted(batch.receive_ns, bound,
                                      side='right' if i <= first else 'left'))
            if cut:
                parts.append(take(batch, 0, cut))
                keys.append(batch.receive_ns[:cut])
                files.append(np.full(cut, i, dtype=np.int64))
            current[i] = take(batch, cut, len(batch)) if cut < len(batch) else None
        if current[first] is None:
            current[first] = refill(first)
        for i in live:
            if i != first and current[i] is None:
                current[i] = refill(i)
        merged = concatenate(parts)
        order = np.lexsort((np.concatenate(files), np.concatenate(keys)))
        yield reorder(merged, order)


def reorder(batch: Batch, order: np.ndarray) -> Batch:
    """``batch``'s messages in ``order`` (indices), sharing its buffer."""
    if len(order) and np.array_equal(order, np.arange(len(order))):
        return batch
    return Batch(batch.channel_ids[order], batch.receive_ns[order], batch.buffer,
                 batch.offsets[order], batch.lengths[order])
