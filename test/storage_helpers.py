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
Helpers of the storage reader's tests: reading a bag whole, rosbags' view, a small mcap writer.

The mcap writer writes what rosbag2's recorder writes (schemas and channels inside the first
chunk, message indexes after each chunk, a summary with chunk indexes and statistics), with the
chunk compression, chunk boundaries and CRCs a test asks for, and says where each chunk ends.
"""

from dataclasses import dataclass, field
import io
from pathlib import Path
import struct
import zlib

import lz4.frame
from rosbags.rosbag2 import Reader
from rotation_converter.storage import open_bag
import zstandard

MAGIC = b'\x89MCAP0\r\n'


def read_all(paths, max_messages=65536, channel_ids=None):
    """
    Open ``paths`` with the storage reader; return (bag, [(topic, receive ns, bytes)], batches).

    The bag is closed; its channels, notes and truncations stay readable.
    """
    with open_bag([Path(p) for p in paths]) as bag:
        topics = {c.id: c.topic for c in bag.channels}
        ids = [c.id for c in bag.channels] if channel_ids is None else channel_ids
        messages, sizes = [], []
        for batch in bag.batches(ids, max_messages=max_messages):
            assert len(batch) <= max_messages
            assert batch.buffer.dtype.name == 'uint8' and not batch.buffer.flags.writeable
            assert list(batch.receive_ns) == sorted(batch.receive_ns)
            sizes.append((len(batch), batch.buffer.nbytes))
            for i in range(len(batch)):
                messages.append((topics[int(batch.channel_ids[i])], int(batch.receive_ns[i]),
                                 batch.message(i)))
    return bag, messages, sizes


def rosbags_messages(path):
    """[(topic, receive ns, bytes)] as rosbags' raw Reader yields them."""
    with Reader(Path(path)) as reader:
        return [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]


def rosbags_connections(path):
    with Reader(Path(path)) as reader:
        return list(reader.connections)


# ---- a small mcap writer ----------------------------------------------------------------------

def _str(text):
    data = text.encode()
    return struct.pack('<I', len(data)) + data


def _record(op, body):
    return bytes([op]) + struct.pack('<Q', len(body)) + body


def _map(pairs):
    body = b''.join(_str(k) + _str(v) for k, v in pairs.items())
    return struct.pack('<I', len(body)) + body


@dataclass
class WrittenChunk:
    start: int  # file offset of the chunk record
    end: int  # file offset after its message indexes
    messages: list = field(default_factory=list)  # (topic, time, data) in record order


@dataclass
class McapTopic:
    topic: str
    msgtype: str
    definition: str = 'float64 x\n'


def write_mcap(path, topics, chunks, compression='', crc=True, summary=True):
    """
    Write an mcap at ``path``; return where each chunk is (WrittenChunk list).

    ``chunks`` is a list of chunks, each a list of (topic index, log time, data).
    """
    out = io.BytesIO()
    out.write(MAGIC)
    out.write(_record(0x01, _str('ros2') + _str('storage_helpers')))
    schemas = b''.join(
        _record(0x03, struct.pack('<H', i + 1) + _str(t.msgtype) + _str('ros2msg')
                + _str(t.definition))
        for i, t in enumerate(topics))
    channels = b''.join(
        _record(0x04, struct.pack('<HH', i + 1, i + 1) + _str(t.topic) + _str('cdr')
                + _map({'offered_qos_profiles': '', 'topic_type_hash': f'RIHS01_{i}'}))
        for i, t in enumerate(topics))
    written, indexes = [], []
    counts = {}
    for number, messages in enumerate(chunks):
        records = io.BytesIO()
        if number == 0:
            records.write(schemas + channels)
        index = {}
        for sequence, (topic, time, data) in enumerate(messages):
            index.setdefault(topic + 1, []).append((time, records.tell()))
            records.write(_record(0x05, struct.pack('<HIQQ', topic + 1, sequence, time, time)
                                  + data))
            counts[topic + 1] = counts.get(topic + 1, 0) + 1
        raw = records.getvalue()
        packed = {'': lambda b: b, 'zstd': zstandard.ZstdCompressor().compress,
                  'lz4': lz4.frame.compress}[compression](raw)
        times = [m[1] for m in messages]
        start = out.tell()
        out.write(_record(0x06, struct.pack('<QQQI', min(times), max(times), len(raw),
                                            zlib.crc32(raw) if crc else 0)
                          + _str(compression) + struct.pack('<Q', len(packed)) + packed))
        chunk_end = out.tell()
        offsets = {}
        for cid, entries in index.items():
            offsets[cid] = out.tell()
            body = b''.join(struct.pack('<QQ', t, o) for t, o in entries)
            out.write(_record(0x07, struct.pack('<HI', cid, len(body)) + body))
        written.append(WrittenChunk(start, out.tell(), [
            (topics[t].topic, time, data) for t, time, data in messages]))
        offset_map = b''.join(struct.pack('<HQ', c, o) for c, o in offsets.items())
        indexes.append(_record(0x08, struct.pack('<QQQQ', min(times), max(times), start,
                                                 chunk_end - start)
                               + struct.pack('<I', len(offset_map)) + offset_map
                               + struct.pack('<Q', out.tell() - chunk_end) + _str(compression)
                               + struct.pack('<QQ', len(packed), len(raw))))
    out.write(_record(0x0F, struct.pack('<I', 0)))
    summary_start = 0
    if summary:
        summary_start = out.tell()
        out.write(schemas + channels)
        out.write(b''.join(indexes))
        total = sum(counts.values())
        all_times = [m[1] for c in chunks for m in c]
        stats = struct.pack('<QHIIIIQQ', total, len(topics), len(topics), 0, 0, len(chunks),
                            min(all_times), max(all_times))
        count_map = b''.join(struct.pack('<HQ', c, n) for c, n in sorted(counts.items()))
        out.write(_record(0x0B, stats + struct.pack('<I', len(count_map)) + count_map))
    out.write(_record(0x02, struct.pack('<QQI', summary_start, 0, 0)))
    out.write(MAGIC)
    Path(path).write_bytes(out.getvalue())
    return written
