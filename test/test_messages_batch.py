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
The batch decoder (messages/batch.py), bit for bit against rosbags and the per-message path.

Random messages of every standard type (random frame ids, empty and
non-ASCII included; random float bit patterns, NaN payloads, infinities and
-0.0 included; little and big endian mixed in one batch), packed into one
buffer with gaps between them: ``decode_packed`` gives what rosbags'
deserializer gives for the bytes rosbags' serializer writes, and what
cdr.decode_one gives message by message.  Damaged messages (cut, a wrong
string length, trailing bytes, another encapsulation, a frame id that is not
UTF-8) are read as cdr.decode_one reads them or refused with its error and
the message's index.  The numpy-only tests (np126) build the bytes with the
encoder below, which the rosbags test checks is rosbags' serializer.
"""

import struct

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rotation_converter.messages import batch, cdr, layouts

TYPES = sorted(layouts.STANDARD_TYPES)
SPECIAL_BITS = [
    0x7FF8000000000000,  # quiet NaN
    0x7FF0000000000001,  # signalling NaN
    0xFFF8DEADBEEF0001,  # negative NaN with a payload
    0x7FF0000000000000,  # +inf
    0xFFF0000000000000,  # -inf
    0x8000000000000000,  # -0.0
    0x0000000000000001,  # smallest subnormal
]
float_bits = st.one_of(st.integers(0, 2**64 - 1), st.sampled_from(SPECIAL_BITS))
frame_texts = st.one_of(
    st.sampled_from(['', 'imu_link', 'caméra_✓', 'ß' * 3, 'x' * 300]), st.text(max_size=40)
)
# A string's bytes that are not UTF-8 (cut in a character, a byte no UTF-8 has).
NOT_UTF8 = [b'\xc3', b'ab\xff', b'\xe2\x9c']
child_texts = st.one_of(frame_texts, st.sampled_from(NOT_UTF8))


def number_count(layout):
    """Float64 values of a message after its strings: skip, rotation, covariance, tail."""
    return layout.skip + layout.width + layout.covariance_size + layout.tail


def encode(layout, little, sec, nanosec, frame, child, bits):
    """Serialize a message of ``layout`` in plain CDR with zero padding; floats as uint64 bits."""
    order = '<' if little else '>'
    out = bytearray(cdr.CDR_LITTLE_ENDIAN if little else cdr.CDR_BIG_ENDIAN) + b'\x00\x00'

    def pad(size):
        out.extend(b'\x00' * (-(len(out) - cdr.ENCAPSULATION_HEADER_SIZE) % size))

    def string(text):
        data = text if isinstance(text, bytes) else text.encode()
        pad(4)
        out.extend(struct.pack(order + 'I', len(data) + 1) + data + b'\x00')

    if layout.stamped:
        out.extend(struct.pack(order + 'iI', sec, nanosec))
        string(frame)
    if layout.child_frame is not None:
        string(child)
    pad(8)
    out.extend(struct.pack(f'{order}{len(bits)}Q', *bits))
    return bytes(out)


@st.composite
def message_fields(draw, layout):
    return (
        draw(st.booleans()),
        draw(st.integers(-(2**31), 2**31 - 1)),
        draw(st.integers(0, 2**32 - 1)),
        draw(frame_texts),
        draw(child_texts),
        draw(st.lists(float_bits, min_size=number_count(layout), max_size=number_count(layout))),
    )


@st.composite
def batches(draw, max_size=12):
    """Return (layout, list of message fields, gaps: junk bytes before each message)."""
    layout = layouts.STANDARD_TYPES[draw(st.sampled_from(TYPES))]
    fields = draw(st.lists(message_fields(layout), min_size=1, max_size=max_size))
    gaps = draw(st.lists(st.integers(0, 9), min_size=len(fields), max_size=len(fields)))
    return layout, fields, gaps


def pack(raws, gaps):
    """Return (buffer, offsets, lengths) of ``raws`` with gaps[i] 0xAB bytes before raws[i]."""
    parts, offsets, position = [], [], 0
    for raw, gap in zip(raws, gaps):
        parts.append(b'\xab' * gap + raw)
        offsets.append(position + gap)
        position += gap + len(raw)
    buffer = np.frombuffer(b''.join(parts), dtype=np.uint8)
    return buffer, np.array(offsets, dtype=np.int64), np.array([len(r) for r in raws])


def bits_of(values):
    return np.asarray(values, dtype=np.float64).view(np.uint64)


def per_message(raws, layout):
    """cdr.decode_one of each message: (fields...) or the exception it raises."""
    results = []
    for raw in raws:
        try:
            order = cdr.endianness(raw)
            results.append(decode_one(raw, layout, order))
        except (struct.error, UnicodeDecodeError, cdr.CdrError) as exc:
            results.append(exc)
    return results


def decode_one(raw, layout, order):
    return cdr.decode_one(raw, layout, order, covariance=layout.covariance_size > 0)


def assert_decodes_as_per_message(decoded, results, layout):
    assert decoded.message_index.tolist() == list(range(len(results)))
    assert decoded.sec.tolist() == [r[0] for r in results]
    assert decoded.nanosec.tolist() == [r[1] for r in results]
    assert decoded.frame_ids.tolist() == [r[2] for r in results]
    if layout.child_frame is None:
        assert decoded.child_frames is None
    else:
        assert decoded.child_frames.tolist() == [r[3] for r in results]
    assert decoded.values.dtype == np.float64
    assert decoded.values.view(np.uint64).tolist() == [bits_of(r[4]).tolist() for r in results]
    if layout.covariance_size:
        assert decoded.covariance.view(np.uint64).tolist() == [
            bits_of(r[5]).tolist() for r in results
        ]
    else:
        assert decoded.covariance is None


def covariance_wanted(layout):
    return layout.covariance_size > 0


@pytest.mark.np126
@settings(max_examples=300, deadline=None)
@given(batches())
def test_packed_batches_decode_as_the_per_message_path(case):
    layout, fields, gaps = case
    raws = [encode(layout, *f) for f in fields]
    buffer, offsets, lengths = pack(raws, gaps)
    covariance = covariance_wanted(layout)
    assert_read_or_refused_as_per_message(
        lambda: batch.decode_packed(buffer, offsets, lengths, layout.type_name, None, covariance),
        raws,
        layout,
    )
    assert_read_or_refused_as_per_message(
        lambda: batch.decode(raws, layout.type_name, covariance=covariance), raws, layout
    )


def assert_read_or_refused_as_per_message(decode, raws, layout):
    """decode() gives cdr.decode_one's fields, or its first error with the message's index."""
    results = per_message(raws, layout)
    errors = [(i, r) for i, r in enumerate(results) if isinstance(r, Exception)]
    if errors:
        index, error = errors[0]
        with pytest.raises(cdr.CdrError) as raised:
            decode()
        assert str(raised.value) == (
            f'not a valid {layout.type_name}: message {index} of the batch: {error}'
        )
    else:
        assert_decodes_as_per_message(decode(), results, layout)


def damage(raw, how, where, junk, text_at=cdr.HEADER_STRING_OFFSET):
    """
    Return ``raw`` damaged in one of the ways a broken recording damages messages.

    ``text_at``: payload position of the first string's first byte.
    """
    if how == 'cut':
        return raw[: where % (len(raw) + 1)]
    if how == 'trailing':
        return raw + junk
    if how == 'string_length':  # the first string's length field, anything
        at = cdr.ENCAPSULATION_HEADER_SIZE + cdr.HEADER_STRING_LENGTH_OFFSET
        at = at if len(raw) >= at + 4 else cdr.ENCAPSULATION_HEADER_SIZE
        return raw[:at] + struct.pack('<I', where) + raw[at + 4:]
    if how == 'encapsulation':
        return bytes([where % 3, (where // 3) % 3]) + raw[2:]
    if how == 'not_utf8':
        at = cdr.ENCAPSULATION_HEADER_SIZE + text_at
        return raw[:at] + b'\xff' + raw[at + 1:] if len(raw) > at else raw
    raise AssertionError(how)


# (message index, how, where or the new length, trailing bytes) of one damage.
harms = st.tuples(
    st.integers(0, 11),
    st.sampled_from(['cut', 'trailing', 'string_length', 'encapsulation', 'not_utf8']),
    st.one_of(st.integers(0, 400), st.integers(0, 2**32 - 1)),
    st.binary(min_size=1, max_size=17),
)
damages = st.lists(harms, min_size=1, max_size=3)


@pytest.mark.np126
@settings(max_examples=400, deadline=None)
@given(batches(), damages)
def test_damaged_messages_are_read_or_refused_as_the_per_message_path_does(case, damaged):
    layout, fields, gaps = case
    raws = [encode(layout, *f) for f in fields]
    for index, how, where, junk in damaged:
        if index < len(raws):
            raws[index] = damage(raws[index], how, where, junk)
    buffer, offsets, lengths = pack(raws, gaps)
    assert_read_or_refused_as_per_message(
        lambda: batch.decode_packed(buffer, offsets, lengths, layout.type_name, covariance=True),
        raws,
        layout,
    )


@pytest.mark.np126
def test_trailing_bytes_and_short_tails_are_read_as_the_per_message_path_reads_them():
    """decode_one reads up to the covariance: bytes after it, or a tail cut short, are not read."""
    layout = layouts.STANDARD_TYPES['sensor_msgs/msg/Imu']
    raw = encode(layout, True, 1, 2, 'imu', '', list(range(number_count(layout))))
    read_end = len(raw) - 8 * layout.tail
    raws = [raw, raw + b'\x01\x02\x03', raw[:read_end], raw]
    decoded = batch.decode_packed(*pack(raws, [0] * 4), layout.type_name, covariance=True)
    assert decoded.frame_ids.tolist() == ['imu'] * 4
    assert decoded.values.view(np.uint64).tolist() == [[0, 1, 2, 3]] * 4
    with pytest.raises(cdr.CdrError, match='message 2 of the batch'):
        batch.decode_packed(
            *pack([raw, raw, raw[: read_end - 1]], [0] * 3), layout.type_name, covariance=True
        )


@pytest.mark.np126
def test_frame_ids_of_every_length_in_one_large_batch():
    """More messages than one internal chunk, every string length mod 8, both byte orders."""
    layout = layouts.STANDARD_TYPES['nav_msgs/msg/Odometry']
    count = 70_000
    raws = [
        encode(
            layout,
            i % 3 != 0,
            i,
            i * 11,
            'f' * (i % 17),
            'é' * (i % 5),
            [i] * number_count(layout),
        )
        for i in range(count)
    ]
    decoded = batch.decode(raws, layout.type_name, covariance=True)
    assert decoded.frame_ids.tolist() == ['f' * (i % 17) for i in range(count)]
    assert decoded.child_frames.tolist() == ['é' * (i % 5) for i in range(count)]
    assert decoded.sec.tolist() == list(range(count))
    assert decoded.values.view(np.uint64)[:, 0].tolist() == list(range(count))
    assert decoded.covariance.view(np.uint64)[:, 0].tolist() == list(range(count))


@pytest.mark.np126
def test_bad_batches_are_refused_in_one_line():
    layout = layouts.STANDARD_TYPES['geometry_msgs/msg/QuaternionStamped']
    raw = encode(layout, True, 1, 2, 'a', '', [0, 0, 0, 0])
    buffer, offsets, lengths = pack([raw, raw], [0, 0])
    outside = f'message 1 .* outside the buffer of {len(buffer)} bytes'
    with pytest.raises(ValueError, match=outside):
        batch.decode_packed(buffer, offsets, lengths + 1, layout.type_name)
    with pytest.raises(ValueError, match='2 offsets but 1 lengths'):
        batch.decode_packed(buffer, offsets, lengths[:1], layout.type_name)
    with pytest.raises(ValueError, match='1-D uint8'):
        batch.decode_packed(buffer.view(np.int8), offsets, lengths, layout.type_name)
    with pytest.raises(KeyError):
        batch.decode_packed(buffer, offsets, lengths, layout.type_name, 'header')
    empty = batch.decode_packed(buffer[:0], offsets[:0], lengths[:0], layout.type_name)
    assert empty.values.shape == (0, 4) and empty.frame_ids.shape == (0,)


TRANSFORM = layouts.STANDARD_TYPES[layouts.TRANSFORM_STAMPED_TYPE]
TF_FRAME_TEXT = 4 + cdr.HEADER_STRING_OFFSET  # the first transform's frame_id, after the count


def encode_tf(little, transforms):
    """Serialize a TFMessage of (sec, nanosec, frame, child, 7 float bits) transforms."""
    order = '<' if little else '>'
    out = bytearray(cdr.CDR_LITTLE_ENDIAN if little else cdr.CDR_BIG_ENDIAN) + b'\x00\x00'
    out.extend(struct.pack(order + 'I', len(transforms)))

    def pad(size):
        out.extend(b'\x00' * (-(len(out) - cdr.ENCAPSULATION_HEADER_SIZE) % size))

    for sec, nanosec, frame, child, bits in transforms:
        pad(4)
        out.extend(struct.pack(order + 'iI', sec, nanosec))
        for text in (frame, child):
            data = text if isinstance(text, bytes) else text.encode()
            pad(4)
            out.extend(struct.pack(order + 'I', len(data) + 1) + data + b'\x00')
        pad(8)
        out.extend(struct.pack(f'{order}7Q', *bits))
    return bytes(out)


transforms = st.tuples(
    st.integers(-(2**31), 2**31 - 1),
    st.integers(0, 2**32 - 1),
    frame_texts,
    child_texts,
    st.lists(float_bits, min_size=7, max_size=7),
)
tf_messages = st.tuples(st.booleans(), st.lists(transforms, max_size=4))


def tf_per_message(raws):
    """
    Return cdr.decode_one's rows (message, element, sec, nanosec, frame, child, value bits).

    Or the first message it refuses: (its index, the exception).
    """
    rows = []
    for index, raw in enumerate(raws):
        try:
            order = cdr.endianness(raw)
            (count,) = struct.unpack_from(order + 'I', raw, cdr.ENCAPSULATION_HEADER_SIZE)
            position = 4
            for element in range(count):
                sec, nanosec, frame, child, values, _b, position = cdr.decode_one(
                    raw, TRANSFORM, order, position
                )
                rows.append((index, element, sec, nanosec, frame, child, bits_of(values).tolist()))
        except (struct.error, UnicodeDecodeError, cdr.CdrError) as exc:
            return index, exc
    return rows


def tf_rows(decoded):
    return list(
        zip(
            decoded.message_index.tolist(),
            decoded.element_index[:, 0].tolist(),
            decoded.sec.tolist(),
            decoded.nanosec.tolist(),
            decoded.frame_ids.tolist(),
            decoded.child_frames.tolist(),
            decoded.values.view(np.uint64).tolist(),
        )
    )


@pytest.mark.np126
@settings(max_examples=300, deadline=None)
@given(
    st.lists(tf_messages, min_size=1, max_size=8),
    st.lists(st.integers(0, 9), min_size=8, max_size=8),
    st.lists(harms, max_size=2),
)
def test_tf_messages_decode_as_the_per_message_path(messages, gaps, damaged):
    raws = [encode_tf(little, items) for little, items in messages]
    for index, how, where, junk in damaged:
        if index < len(raws):
            raws[index] = damage(raws[index], how, where, junk, TF_FRAME_TEXT)
    buffer, offsets, lengths = pack(raws, gaps)
    expected = tf_per_message(raws)
    if isinstance(expected, tuple):
        index, error = expected
        with pytest.raises(cdr.CdrError) as raised:
            batch.decode_packed(buffer, offsets, lengths, batch.TF_MESSAGE_TYPE)
        assert str(raised.value) == (
            f'not a valid {batch.TF_MESSAGE_TYPE}: message {index} of the batch: {error}'
        )
        return
    decoded = batch.decode_packed(buffer, offsets, lengths, batch.TF_MESSAGE_TYPE)
    assert tf_rows(decoded) == expected
    assert decoded.covariance is None and decoded.stamped


def rosbags_fields(msg, layout):
    """(sec, nanosec, frame_id, child_frame, value bits, covariance block bits) of a message."""
    from operator import attrgetter

    sec = nanosec = 0
    frame = child = ''
    if layout.stamped:
        header = layout.get_header(msg)
        sec, nanosec, frame = header.stamp.sec, header.stamp.nanosec, header.frame_id
    if layout.child_frame is not None:
        child = attrgetter(layout.child_frame)(msg)
    value = layout.get_value(msg)
    names = 'xyzw'[: layout.width]
    values = bits_of([getattr(value, name) for name in names]).tolist()
    block = None
    if layout.covariance_size:
        stored = np.asarray(attrgetter(layout.covariance)(msg), dtype=np.float64)
        block = bits_of(stored[list(layouts.rotation_block_indices(layout.covariance_size))])
        block = block.tolist()
    return sec, nanosec, frame, child, values, block


@settings(max_examples=300, deadline=None)
@given(batches())
def test_rosbags_serialized_batches_decode_as_rosbags_deserializes_them(case):
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    layout, fields, gaps = case
    assume(not any(isinstance(f[4], bytes) for f in fields))  # rosbags writes only str
    name = layout.type_name
    ours = [encode(layout, *f) for f in fields]
    msgs = [store.deserialize_cdr(raw, name) for raw in ours]
    raws = [
        bytes(store.serialize_cdr(msg, name, little_endian=f[0])) for msg, f in zip(msgs, fields)
    ]
    assert raws == ours  # the np126 tests' encoder writes what rosbags writes
    decoded = batch.decode_packed(*pack(raws, gaps), name, covariance=True)
    expected = [rosbags_fields(store.deserialize_cdr(raw, name), layout) for raw in raws]
    assert decoded.sec.tolist() == [e[0] for e in expected]
    assert decoded.nanosec.tolist() == [e[1] for e in expected]
    assert decoded.frame_ids.tolist() == [e[2] for e in expected]
    if layout.child_frame is not None:
        assert decoded.child_frames.tolist() == [e[3] for e in expected]
    assert decoded.values.view(np.uint64).tolist() == [e[4] for e in expected]
    if layout.covariance_size:
        assert decoded.covariance.view(np.uint64).tolist() == [e[5] for e in expected]
    assert_decodes_as_per_message(decoded, per_message(raws, layout), layout)


def test_tf_messages_decode_packed_as_listed():
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    transforms = [
        types['geometry_msgs/msg/TransformStamped'](
            header=types['std_msgs/msg/Header'](
                stamp=types['builtin_interfaces/msg/Time'](sec=i, nanosec=1), frame_id='w' * i
            ),
            child_frame_id=f'c{i}',
            transform=types['geometry_msgs/msg/Transform'](
                translation=types['geometry_msgs/msg/Vector3'](x=1.0, y=2.0, z=3.0),
                rotation=types['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=float(i), w=1.0),
            ),
        )
        for i in range(4)
    ]
    raws = [
        bytes(
            store.serialize_cdr(
                types[batch.TF_MESSAGE_TYPE](transforms=transforms[:k]),
                batch.TF_MESSAGE_TYPE,
                little_endian=k % 2 == 0,
            )
        )
        for k in range(4)
    ]
    packed = batch.decode_packed(*pack(raws, [3, 0, 5, 1]), batch.TF_MESSAGE_TYPE)
    listed = batch.decode(raws, batch.TF_MESSAGE_TYPE)
    assert packed.message_index.tolist() == listed.message_index.tolist() == [1, 2, 2, 3, 3, 3]
    assert packed.element_index.tolist() == [[0], [0], [1], [0], [1], [2]]
    assert packed.child_frames.tolist() == ['c0', 'c0', 'c1', 'c0', 'c1', 'c2']
    assert packed.values[:, 2].tolist() == [0.0, 0.0, 1.0, 0.0, 1.0, 2.0]
    with pytest.raises(cdr.CdrError, match='TFMessage: message 1 of the batch'):
        batch.decode([raws[1], raws[2][:40]], batch.TF_MESSAGE_TYPE)


def test_every_fast_decoder_has_the_hash_of_the_jazzy_definition_it_reads():
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    assert set(batch.FAST_TYPE_HASHES) == set(batch.FAST_PATHS.values())
    for name, digest in batch.FAST_TYPE_HASHES.items():
        assert store.hash_rihs01(name) == digest, name
