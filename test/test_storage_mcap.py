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
The storage reader on mcap files: chunk compressions, overlapping chunks, damage.

Every read is compared with rosbags' raw Reader over the same file where rosbags reads it, and
with what the test wrote where rosbags refuses it (a truncated or corrupt file).
"""

from pathlib import Path
import random
import struct

import numpy as np
import pytest
from rotation_converter.storage import StorageError, Unsupported
from rotation_converter.storage.mcap import scan_messages
from storage_helpers import McapTopic, read_all, rosbags_messages, write_mcap

TOPICS = [McapTopic('/imu', 'sensor_msgs/msg/Imu'),
          McapTopic('/chatter', 'std_msgs/msg/String', 'string data\n')]


def _messages(count, start=1_000, step=10):
    """(topic index, time, data): /imu of one length, /chatter of changing lengths, ties."""
    out = []
    for i in range(count):
        time = start + step * (i // 3)  # three messages share each time
        if i % 5 == 4:
            out.append((1, time, b'\x00\x01\x00\x00' + bytes([i % 251]) * (i % 17)))
        else:
            out.append((0, time, b'\x00\x01\x00\x00' + i.to_bytes(4, 'little') * 10))
    return out


def _chunked(messages, size):
    return [messages[i:i + size] for i in range(0, len(messages), size)]


def _expected(written):
    """Return what a reader must give for these chunks: by time, chunk order, record order."""
    keyed = [(time, number, position, (topic, time, data))
             for number, chunk in enumerate(written)
             for position, (topic, time, data) in enumerate(chunk.messages)]
    return [item[-1] for item in sorted(keyed, key=lambda k: k[:3])]


@pytest.mark.parametrize('compression', ['', 'zstd', 'lz4'])
def test_chunks_of_each_compression_read_as_rosbags_reads_them(tmp_path, compression):
    path = tmp_path / 'bag.mcap'
    written = write_mcap(path, TOPICS, _chunked(_messages(2000), 300), compression)
    bag, got, _ = read_all([path], max_messages=128)
    assert got == rosbags_messages(path) == _expected(written)
    assert len(got) == 2000
    assert bag.storage == 'mcap' and bag.files == (path,) and not bag.truncations
    assert [(c.topic, c.msgtype, c.serialization_format, c.schema_encoding, c.schema,
             c.type_description_hash, c.message_count) for c in bag.channels] == [
        ('/imu', 'sensor_msgs/msg/Imu', 'cdr', 'ros2msg', 'float64 x\n', 'RIHS01_0', 1600),
        ('/chatter', 'std_msgs/msg/String', 'cdr', 'ros2msg', 'string data\n', 'RIHS01_1', 400),
    ]


def test_one_channel_only_and_its_bytes_kept_compact(tmp_path):
    path = tmp_path / 'bag.mcap'
    write_mcap(path, TOPICS, _chunked(_messages(3000), 1000), 'zstd')
    bag, got, sizes = read_all([path], channel_ids=[2])
    want = [m for m in rosbags_messages(path) if m[0] == '/chatter']
    assert got == want and len(want) == 600
    # /chatter is a sixth of the bytes: its messages are copied out, not the chunks kept whole.
    assert sum(n for _, n in sizes) == sum(len(m[2]) for m in want)


def test_overlapping_chunks_are_merged_in_rosbags_order(tmp_path):
    path = tmp_path / 'bag.mcap'
    first = [(0, t, b'\x00\x01\x00\x00A' + bytes([t % 256])) for t in range(0, 3000, 3)]
    second = [(1, t, b'\x00\x01\x00\x00B' + bytes([t % 256])) for t in range(0, 3000, 2)]
    third = [(0, t, b'\x00\x01\x00\x00C') for t in (5, 1, 2999, 1500, 1500)]  # unsorted
    written = write_mcap(path, TOPICS, [first, second, third], 'lz4')
    _, got, _ = read_all([path], max_messages=100)
    assert got == rosbags_messages(path) == _expected(written)


def test_many_chunks_are_read_a_batch_at_a_time(tmp_path):
    path = tmp_path / 'bag.mcap'
    write_mcap(path, TOPICS, _chunked(_messages(20_000), 500), 'zstd')
    _, got, sizes = read_all([path], max_messages=1000)
    assert len(got) == 20_000 and len(sizes) == 20
    assert all(count == 1000 for count, _ in sizes)
    whole = sum(len(m[2]) for m in got)
    # Each batch holds about its own messages (and never the whole recording).
    assert max(nbytes for _, nbytes in sizes) < 3 * whole / 20


@pytest.mark.parametrize('share', [0.7, 0.2, 0.35, 0.5, 0.93, 0.999])  # the last two: summary
def test_a_truncated_mcap_gives_every_complete_chunk(tmp_path, share):
    path = tmp_path / 'bag.mcap'
    written = write_mcap(path, TOPICS, _chunked(_messages(3000), 250), 'zstd')
    data = path.read_bytes()
    cut = tmp_path / 'cut.mcap'
    size = int(len(data) * share)
    cut.write_bytes(data[:size])
    complete = [c for c in written if c.start + 9 <= size and _chunk_fits(data, c, size)]
    assert 0 < len(complete) <= len(written)
    assert share > 0.9 or len(complete) < len(written)  # cut inside a chunk
    bag, got, _ = read_all([cut], max_messages=333)
    assert got == _expected(complete)
    (truncation,) = bag.truncations
    assert truncation.file == str(cut)
    assert truncation.messages_recovered == sum(len(c.messages) for c in complete)
    assert truncation.last_receive_ns == max(m[1] for c in complete for m in c.messages)
    assert truncation.problem.startswith('no footer') and str(size) in truncation.problem
    assert '\n' not in truncation.problem
    assert [c.message_count for c in bag.channels] == [None, None]


def _chunk_fits(data, chunk, size):
    length = int.from_bytes(data[chunk.start + 1:chunk.start + 9], 'little')
    return chunk.start + 9 + length <= size


def test_a_chunk_failing_its_crc_is_left_out_and_said(tmp_path):
    path = tmp_path / 'bag.mcap'
    written = write_mcap(path, TOPICS, _chunked(_messages(1000), 200), '')
    data = bytearray(path.read_bytes())
    bad = written[2]
    data[bad.start + 200] ^= 0xFF  # inside the chunk's records
    path.write_bytes(bytes(data))
    bag, got, _ = read_all([path])
    kept = [c for c in written if c is not bad]
    assert got == _expected(kept)
    (truncation,) = bag.truncations
    assert truncation.messages_recovered == 800
    assert truncation.problem == f'chunk at byte {bad.start} fails its CRC'


def test_a_chunk_without_crc_is_read(tmp_path):
    path = tmp_path / 'bag.mcap'
    written = write_mcap(path, TOPICS, _chunked(_messages(600), 200), 'lz4', crc=False)
    bag, got, _ = read_all([path])
    assert got == rosbags_messages(path) == _expected(written) and not bag.truncations


def test_an_mcap_without_summary_is_walked(tmp_path):
    path = tmp_path / 'bag.mcap'
    written = write_mcap(path, TOPICS, _chunked(_messages(900), 200), 'zstd', summary=False)
    bag, got, _ = read_all([path])
    assert got == rosbags_messages(path) == _expected(written) and not bag.truncations


@pytest.mark.parametrize('content, problem', [
    (b'', 'not an mcap file'),
    (b'hello, this is not an mcap file at all' * 10, 'not an mcap file'),
    (b'\x89MCAP0\r\n', 'no header record'),
])
def test_what_is_not_an_mcap_is_a_one_line_error_naming_it(tmp_path, content, problem):
    path = tmp_path / 'broken.mcap'
    path.write_bytes(content)
    with pytest.raises(StorageError) as caught:
        read_all([path])
    assert not isinstance(caught.value, Unsupported)
    assert str(path) in str(caught.value) and problem in str(caught.value)
    assert '\n' not in str(caught.value)


def test_an_mcap_cut_before_its_first_chunk_is_an_error(tmp_path):
    path = tmp_path / 'bag.mcap'
    written = write_mcap(path, TOPICS, _chunked(_messages(600), 200), 'zstd')
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(path.read_bytes()[:written[0].start + 50])
    with pytest.raises(StorageError) as caught:
        read_all([cut])
    assert str(cut) in str(caught.value) and 'no footer' in str(caught.value)


def test_an_unknown_chunk_compression_is_unsupported(tmp_path):
    path = tmp_path / 'bag.mcap'
    write_mcap(path, TOPICS, _chunked(_messages(100), 50), 'zstd')
    data = path.read_bytes().replace(b'\x04\x00\x00\x00zstd', b'\x04\x00\x00\x00brot')
    path.write_bytes(data)
    with pytest.raises(Unsupported, match='brot'):
        read_all([Path(path)])


@pytest.mark.parametrize('kind', ['same', 'alternating', 'random', 'runs', 'adversarial'])
def test_the_record_scan_finds_what_a_record_by_record_walk_finds(kind):
    """The vectorized scan against the plain walk, on record streams of every shape."""
    rng = random.Random(kind)
    for _ in range(40):
        length, parts, messages, others, at = rng.randint(22, 60), [], [], [], 0
        for i in range(rng.randint(0, 600)):
            if rng.random() < 0.03:
                op, body = rng.choice([0x03, 0x04, 0x07]), bytes(rng.randint(0, 30))
                others.append((op, at, len(body)))
            else:
                op = 0x05
                size = {'same': length, 'alternating': length + 3 * (i % 2),
                        'random': rng.randint(22, 80),
                        'runs': length if (i // 50) % 2 else rng.randint(22, 80),
                        'adversarial': length}[kind]
                body = bytes(rng.randrange(256) for _ in range(size))
                if kind == 'adversarial':
                    # A body that holds what a record of this length starts with, where the
                    # next record would start if this one were shorter.
                    fake = b'\x05' + struct.pack('<Q', length)
                    body = (body[:5] + fake + body[14:])[:size]
                messages.append(at)
            record = bytes([op]) + struct.pack('<Q', len(body)) + body
            parts.append(record)
            at += len(record)
        buf = b''.join(parts)
        positions, found, problem = scan_messages(buf, np.frombuffer(buf, dtype=np.uint8))
        assert positions.tolist() == messages and found == others and problem is None


def test_the_record_scan_says_where_records_stop_fitting():
    record = b'\x05' + struct.pack('<Q', 30) + bytes(30)
    buf = record * 3 + b'\x05' + struct.pack('<Q', 100) + bytes(10)
    positions, _, problem = scan_messages(buf, np.frombuffer(buf, dtype=np.uint8))
    assert positions.tolist() == [0, 39, 78]
    assert problem == 'a record (opcode 0x05) of 100 bytes runs past the end of the records'
