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
A rosbag2 recording opened as one: a bag folder, or storage files given together.

A folder with metadata.yaml (versions 1 to 9) is read file after file in its metadata order;
file compression (``compression_mode: file``, ``.zstd``) is undone into a temporary folder by
streaming, message compression (``compression_mode: message``) message by message. Storage
files given together, and the storage files of a folder without metadata.yaml, are merged by
receive time (messages of equal time: the earlier file first), as rosbags' AnyReader does.
"""

from collections.abc import Collection, Iterator, Sequence
from itertools import chain
from pathlib import Path, PurePath
import re
import tempfile
from typing import Optional

import numpy as np

from rotation_converter.storage.batching import make_batch, merge, rebatch
from rotation_converter.storage.mcap import McapSource
from rotation_converter.storage.model import (
    Batch, Channel, StorageBag, StorageError, Truncation, Unsupported
)
from rotation_converter.storage.sqlite import SqliteFile

METADATA = 'metadata.yaml'
STORAGE_SUFFIXES = ('.db3', '.mcap', '.db3.zstd', '.mcap.zstd')
HIGHEST_VERSION = 9


def open_bag(paths: Sequence[Path]) -> StorageBag:
    """
    Open ``paths`` read as ONE recording (like rosbags' AnyReader over them).

    A rosbag2 folder (with metadata.yaml; or without one: its storage files as if given), or
    storage files ``.db3``, ``.mcap`` and file-compressed ``.db3.zstd`` / ``.mcap.zstd``. Raises
    StorageError (one line naming the file) or Unsupported (what rosbags may read: a ROS 1 bag,
    an unknown storage or compression). Never writes to the inputs.
    """
    paths = [Path(p) for p in paths]
    if not paths:
        raise StorageError('', 'no bag given')
    for path in paths:
        if not path.exists():
            raise StorageError(path, 'does not exist')
    folders = [p for p in paths if p.is_dir()]
    if folders and len(paths) > 1:
        raise Unsupported(folders[0], 'a bag folder given together with other paths')
    if folders:
        folder = folders[0]
        if (folder / METADATA).is_file():
            return _open_folder(folder)
        files = storage_files(folder)
        if not files:
            raise StorageError(folder, f'no {METADATA} and no storage file '
                               f'({", ".join(STORAGE_SUFFIXES)}) in it')
        note = (f'{folder} has no {METADATA}: read its {len(files)} storage '
                f'file{"s" if len(files) != 1 else ""} as given (`ros2 bag reindex {folder}` '
                'writes one)')
        return _open_files(files, [note])
    return _open_files(paths, [])


def storage_files(folder: Path) -> list[Path]:
    """Return the storage files of ``folder`` in rosbag2's split order (``name_0``, ``name_1``)."""
    files = [p for p in folder.iterdir() if p.is_file() and p.name.endswith(STORAGE_SUFFIXES)]

    def key(path):
        stem = path.name.split('.')[0]
        match = re.fullmatch(r'(.*?)_?(\d+)', stem)
        if match:
            return (match.group(1), int(match.group(2)), path.name)
        return (stem, -1, path.name)

    return sorted(files, key=key)


def _open_source(path: Path, real: Path, temporary: list):
    """Open one storage file (``real`` is where its bytes are, ``path`` its name for users)."""
    name = path.name
    if name.endswith('.zstd'):
        inner = name[:-len('.zstd')]
        if not inner.endswith(('.db3', '.mcap')):
            raise Unsupported(path, 'a zstd-compressed file of unknown storage')
        real = _decompressed(real, inner, temporary)
        name = inner
    if name.endswith('.bag'):
        raise Unsupported(path, 'a ROS 1 bag')
    if not name.endswith(('.db3', '.mcap')):
        raise Unsupported(path, f'not a rosbag2 storage file (suffix {path.suffix!r})')
    try:
        source = SqliteFile(real) if name.endswith('.db3') else McapSource(real)
    except StorageError as exc:
        if real == path:
            raise
        raise type(exc)(path, exc.problem) from None  # the user's file, not the temporary one
    source.path = path
    return source


def _decompressed(path: Path, name: str, temporary: list) -> Path:
    """``path`` (zstd) stream-decompressed to ``name`` in a temporary folder."""
    import zstandard  # noqa: I001 (only file-compressed bags need it)

    folder = tempfile.TemporaryDirectory(prefix='rotation_converter_zstd_')
    temporary.append(folder)
    out = Path(folder.name) / name
    try:
        with open(path, 'rb') as infile, open(out, 'wb') as outfile:
            zstandard.ZstdDecompressor().copy_stream(infile, outfile)
    except zstandard.ZstdError as exc:
        raise StorageError(path, f'zstd-compressed file does not decompress ({exc})') from None
    except OSError as exc:
        raise StorageError(path, f'cannot decompress: {exc.strerror or exc}') from None
    return out


def _open_files(paths: list[Path], notes: list) -> 'Recording':
    temporary: list = []
    sources: list = []
    try:
        for path in paths:
            if path.is_dir():
                raise Unsupported(path, 'a bag folder given together with other paths')
            sources.append(_open_source(path, path, temporary))
        return Recording(sources, temporary, notes, None, merged=True)
    except BaseException:
        _close_all(sources, temporary)
        raise


def _close_all(sources, temporary) -> None:
    for source in sources:
        source.close()
    for folder in temporary:
        folder.cleanup()


def _metadata(folder: Path) -> dict:
    from ruamel.yaml import YAML, YAMLError  # noqa: I001 (only bag folders need it)

    path = folder / METADATA
    try:
        document = YAML(typ='safe').load(path.read_text(encoding='utf-8'))
        info = document['rosbag2_bagfile_information']
        version = int(info['version'])
    except (OSError, UnicodeDecodeError, YAMLError) as exc:
        raise StorageError(path, f'cannot be read ({" ".join(str(exc).split())})') from None
    except (KeyError, TypeError, ValueError):
        raise StorageError(path, 'is not rosbag2 metadata (no rosbag2_bagfile_information '
                           'with a version)') from None
    if version > HIGHEST_VERSION:
        raise Unsupported(path, f'rosbag2 metadata version {version} (this reader reads 1 to '
                          f'{HIGHEST_VERSION})')
    return info


def _open_folder(folder: Path) -> 'Recording':
    info = _metadata(folder)
    where = folder / METADATA
    try:
        storage = info['storage_identifier']
        names = [PurePath(str(x)).name for x in info['relative_file_paths']]
        topics = [(t['topic_metadata'], t['message_count'])
                  for t in info.get('topics_with_message_count') or []]
        declared = [
            (meta['name'], meta['type'], meta.get('serialization_format', 'cdr'),
             _text(meta.get('offered_qos_profiles', '')),
             meta.get('type_description_hash', '') or '', int(count))
            for meta, count in topics
        ]
    except (KeyError, TypeError, ValueError) as exc:
        raise StorageError(where, f'lacks or mangles a field ({exc})') from None
    if storage not in ('sqlite3', 'mcap'):
        raise Unsupported(where, f'storage {storage!r} is not read here')
    mode = str(info.get('compression_mode') or '').lower()
    mode = '' if mode == 'none' else mode
    compression = info.get('compression_format') or ''
    if mode not in ('', 'file', 'message'):
        raise Unsupported(where, f'compression mode {mode!r} is not read here')
    if mode and compression != 'zstd':
        raise Unsupported(where, f'compression format {compression!r} is not read here')
    missing = [n for n in names if not (folder / n).is_file()]
    if missing:
        raise StorageError(folder, f'{METADATA} lists {", ".join(missing)}, not in the folder')
    temporary: list = []
    sources: list = []
    try:
        for name in names:
            path = folder / name
            if mode == 'file' and not name.endswith('.zstd'):
                raise StorageError(path, 'compression_mode is file but it is not a .zstd file')
            sources.append(_open_source(path, path, temporary))
        return Recording(sources, temporary, [], declared, merged=False,
                         message_compression=mode == 'message')
    except BaseException:
        _close_all(sources, temporary)
        raise


def _text(value) -> str:
    """offered_qos_profiles as stored: YAML text (older metadata has it as a YAML list)."""
    if isinstance(value, str):
        return value
    if not value:
        return ''
    import io  # noqa: I001

    from ruamel.yaml import YAML  # noqa: I001

    out = io.StringIO()
    YAML(typ='safe').dump(value, out)
    return out.getvalue()


class Recording(StorageBag):
    """A StorageBag over opened storage files (see ``open_bag``)."""

    def __init__(self, sources: list, temporary: list, notes: list,
                 declared: Optional[list], merged: bool, message_compression: bool = False):
        self._sources = sources
        self._temporary = temporary
        self._merged = merged
        self._message_compression = message_compression
        kinds = {s.storage for s in sources}
        self.storage = kinds.pop() if len(kinds) == 1 else 'mixed'
        self.files = tuple(s.path for s in sources)
        self.truncations: list[Truncation] = []
        notes = list(notes) + [s.note for s in sources if s.note]
        channels: dict[tuple, Channel] = {}
        declared_counts: dict[int, int] = {}
        for topic, msgtype, fmt, qos, digest, count in declared or []:
            key = (topic, msgtype, fmt)
            if key not in channels:
                channels[key] = Channel(len(channels) + 1, topic, msgtype, fmt, '', '', qos,
                                        digest, count)
                declared_counts[channels[key].id] = count
        self._maps: list[dict[int, int]] = []
        stored: dict[int, list] = {}
        for source in sources:
            mapping = {}
            for local in source.channels:
                key = (local.topic, local.msgtype, local.serialization_format)
                known = channels.get(key)
                if known is None:
                    known = channels[key] = Channel(
                        len(channels) + 1, local.topic, local.msgtype,
                        local.serialization_format, local.schema_encoding, local.schema,
                        local.offered_qos_profiles, local.type_description_hash, None)
                elif not known.schema and local.schema:
                    known = channels[key] = Channel(
                        known.id, known.topic, known.msgtype, known.serialization_format,
                        local.schema_encoding, local.schema,
                        known.offered_qos_profiles or local.offered_qos_profiles,
                        known.type_description_hash or local.type_description_hash,
                        known.message_count)
                mapping[local.id] = known.id
                stored.setdefault(known.id, []).append(local.message_count)
            self._maps.append(mapping)
        self._stored = {cid: (None if None in counts else sum(counts))
                        for cid, counts in stored.items()}
        if declared is None:
            channels = {
                key: _with_count(c, self._stored.get(c.id)) for key, c in channels.items()
            }
        self._declared = declared_counts
        self.channels = tuple(sorted(channels.values(), key=lambda c: c.id))
        self._by_id = {c.id: c for c in self.channels}
        for cid, count in declared_counts.items():
            held = self._stored.get(cid, 0)
            if held is not None and held != count:
                notes.append(_disagreement(self._by_id[cid], count, held))
        self.notes = tuple(notes)

    def batches(self, channel_ids: Collection[int], max_messages: int = 65536) -> Iterator[Batch]:
        """
        Yield every message of those channels, at most ``max_messages`` per batch.

        A bag folder's files one after another (metadata order), storage files given together
        merged by receive time. Each call re-reads from the start; ``truncations`` is final once
        the iteration is exhausted.
        """
        wanted = {int(c) for c in channel_ids}
        self.truncations.clear()
        read = dict.fromkeys(wanted, 0)
        streams = [self._read(i, wanted, read, max_messages) for i in range(len(self._sources))]
        joined = merge(streams) if self._merged else chain.from_iterable(streams)
        yield from rebatch(joined, max_messages)
        notes = list(self.notes)
        for cid in sorted(wanted):
            declared = self._declared.get(cid)
            if declared is not None and self._stored.get(cid, 0) is None \
                    and read[cid] != declared and not self.truncations:
                note = _disagreement(self._by_id[cid], declared, read[cid])
                if note not in notes:
                    notes.append(note)
        self.notes = tuple(notes)

    def _read(self, index: int, wanted: set, read: dict, size: int) -> Iterator[Batch]:
        mapping = self._maps[index]
        local = {lid for lid, gid in mapping.items() if gid in wanted}
        if not local:
            return
        table = np.full(max(mapping) + 1, -1, dtype=np.int64)
        for lid, gid in mapping.items():
            table[lid] = gid
        for batch in self._sources[index].read(local, self.truncations, size):
            ids = table[batch.channel_ids]
            found, counts = np.unique(ids, return_counts=True)
            for cid, count in zip(found.tolist(), counts.tolist()):
                read[cid] += count
            if self._message_compression:
                yield _decompress_messages(batch, ids, self._sources[index].path)
            else:
                yield Batch(ids, batch.receive_ns, batch.buffer, batch.offsets, batch.lengths)

    def close(self) -> None:
        """Close the files and remove the temporary copies."""
        sources, self._sources = self._sources, []
        temporary, self._temporary = self._temporary, []
        _close_all(sources, temporary)


def _with_count(channel: Channel, count: Optional[int]) -> Channel:
    return Channel(channel.id, channel.topic, channel.msgtype, channel.serialization_format,
                   channel.schema_encoding, channel.schema, channel.offered_qos_profiles,
                   channel.type_description_hash, count)


def _disagreement(channel: Channel, declared: int, held: int) -> str:
    return (f'{METADATA} counts {declared} messages of {channel.topic}, the storage holds '
            f'{held}')


def _decompress_messages(batch: Batch, ids: np.ndarray, path: Path) -> Batch:
    """Return the batch with each message zstd-decompressed (rosbag2 message compression)."""
    import zstandard  # noqa: I001 (only message-compressed bags need it)

    context = zstandard.ZstdDecompressor()
    buffer = batch.buffer
    datas = []
    for start, length in zip(batch.offsets.tolist(), batch.lengths.tolist()):
        data = buffer[start:start + length]
        try:
            try:
                datas.append(context.decompress(data))
            except zstandard.ZstdError:
                datas.append(context.decompressobj().decompress(data))
        except zstandard.ZstdError as exc:
            raise StorageError(path, f'a message does not zstd-decompress ({exc})') from None
    lengths = np.fromiter(map(len, datas), dtype=np.int64, count=len(datas))
    offsets = np.zeros(len(datas), dtype=np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    return make_batch(ids, batch.receive_ns, np.frombuffer(b''.join(datas), dtype=np.uint8),
                      offsets, lengths)
