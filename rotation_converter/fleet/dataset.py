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
The fleet dataset on disk: Hive partitions, the manifest of finished bags, cleanup, reading.

Layout of DIR::

    topic=<topic>/bag=<bag>/part-0.parquet   (or part-0.csv)
    _manifest/<bag>.json                     one record per finished bag

``<topic>`` and ``<bag>`` are escaped (discovery.escape: percent-encoding,
as Hive and pyarrow decode it).  A bag's manifest record is written (atomically)
only after every partition of that bag is in place; it holds what produced
them: the input's path and the size and mtime_ns of each of its files, the
options, the format, the package version, the partitions and their row
counts.  A bag whose record matches the input and options of a new run is
complete and skipped; any other is converted again, after its record and
its old partitions are removed.  Temporary files are hidden (``.`` prefix)
until renamed, so dataset readers, which skip names starting with ``.`` or
``_``, never see a partial file.
"""

from __future__ import annotations

from collections.abc import Iterator
import json
import os
from pathlib import Path
import shutil
from typing import Any, Optional, Union

from .discovery import BagSource, escape, METADATA_FILE
from ..files.atomic import AtomicFile, publish_all, TEMPORARY_SUFFIX
from ..files.errors import BagError, Named, ParameterError

__all__ = [
    'MANIFEST_DIR',
    'check_out',
    'input_files',
    'load_record',
    'partition_path',
    'read_dataset',
    'records',
    'remove_bag',
    'sweep_temporaries',
    'write_record',
]

MANIFEST_DIR = '_manifest'
MANIFEST_SUFFIX = '.json'
TOPIC_KEY = 'topic'
BAG_KEY = 'bag'
PART_NAME = 'part-0'
FORMAT_SUFFIXES = {'parquet': '.parquet', 'csv': '.csv'}
PathArg = Union[str, 'os.PathLike[str]']


def partition_path(topic: str, bag: str, fmt: str) -> str:
    """Return the partition file of one series of one bag, relative to DIR ('/'-separated)."""
    return f'{TOPIC_KEY}={escape(topic)}/{BAG_KEY}={escape(bag)}/{PART_NAME}{FORMAT_SUFFIXES[fmt]}'


def _record_path(out: Path, bag: str) -> Path:
    return out / MANIFEST_DIR / f'{escape(bag)}{MANIFEST_SUFFIX}'


def check_out(out: Path) -> None:
    """Refuse (BagError) an output that is a file, or a folder with other files than a dataset."""
    if out.is_file():
        raise ParameterError(Named('out', out), 'is a file; give a folder for the dataset')
    if not out.is_dir():
        return
    names = [name for name in os.listdir(out) if not name.startswith('.')]
    if names and MANIFEST_DIR not in names:
        raise ParameterError(
            Named('out', out),
            'is a folder that holds other files than a fleet dataset; give an empty or new folder',
        )
    if (out / METADATA_FILE).exists():
        raise ParameterError(Named('out', out), 'is a bag folder; refusing to write into it')


def input_files(source: BagSource) -> list[dict[str, Any]]:
    """Size and mtime_ns of the files a bag is made of (a bag folder: every file in it, sorted)."""
    path = source.path
    files = sorted(p for p in path.iterdir() if p.is_file()) if path.is_dir() else [path]
    found = []
    for file in files:
        info = file.stat()
        found.append(
            {
                'name': file.name if path.is_dir() else '',
                'size': info.st_size,
                'mtime_ns': info.st_mtime_ns,
            }
        )
    return found


def load_record(out: Path, bag: str) -> Optional[dict[str, Any]]:
    """Return the manifest record of a bag, or None (none, unreadable, or a partition missing)."""
    try:
        record = json.loads(_record_path(out, bag).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get('bag') != bag:
        return None
    for partition in record.get('partitions', ()):
        if not (out / partition['path']).is_file():
            return None
    return record


def write_record(out: Path, record: dict[str, Any]) -> None:
    """Write a bag's manifest record atomically (hidden temporary, then a rename)."""
    folder = out / MANIFEST_DIR
    folder.mkdir(parents=True, exist_ok=True)
    target = AtomicFile(_record_path(out, record['bag']))
    try:
        target.create().write((json.dumps(record, indent=1, sort_keys=True) + '\n').encode())
        target.finish()
        publish_all([target])
    except BaseException:
        target.discard()
        raise


def _bag_folders(out: Path, bag: str) -> Iterator[Path]:
    """Yield the existing ``topic=*/bag=<bag>`` folders."""
    name = f'{BAG_KEY}={escape(bag)}'
    try:
        topics = [entry for entry in os.scandir(out) if entry.name.startswith(f'{TOPIC_KEY}=')]
    except FileNotFoundError:
        return
    for topic in topics:
        folder = Path(topic.path) / name
        if folder.is_dir():
            yield folder


def _remove_empty(folder: Path) -> None:
    try:
        folder.rmdir()
    except OSError:
        pass  # not empty: another bag's partitions are there


def remove_bag(out: Path, bag: str) -> None:
    """Remove a bag's manifest record, then its partitions (and their folders once empty)."""
    try:
        _record_path(out, bag).unlink()
    except FileNotFoundError:
        pass
    for folder in _bag_folders(out, bag):
        shutil.rmtree(folder)
        _remove_empty(folder.parent)


def sweep_temporaries(out: Path) -> None:
    """Remove the hidden temporaries that a killed run left (partition folders, the manifest)."""
    if not out.is_dir():
        return
    folders = [out / MANIFEST_DIR]
    for topic in os.scandir(out):
        if topic.is_dir() and topic.name.startswith(f'{TOPIC_KEY}='):
            folders.extend(Path(entry.path) for entry in os.scandir(topic.path) if entry.is_dir())
    for folder in folders:
        try:
            entries = list(os.scandir(folder))
        except FileNotFoundError:
            continue
        for entry in entries:
            if entry.name.startswith('.') and entry.name.endswith(TEMPORARY_SUFFIX):
                try:
                    os.unlink(entry.path)
                except OSError:
                    pass  # gone already
        if folder.name.startswith(f'{BAG_KEY}='):
            _remove_empty(folder)
            _remove_empty(folder.parent)


def records(out: Path) -> list[dict[str, Any]]:
    """Every bag's manifest record, in name order."""
    folder = out / MANIFEST_DIR
    if not folder.is_dir():
        return []
    found = []
    for path in sorted(folder.glob(f'*{MANIFEST_SUFFIX}')):
        try:
            found.append(json.loads(path.read_text()))
        except (OSError, ValueError):
            continue
    return found


def read_dataset(out: PathArg, *, as_arrow: bool = False) -> Any:
    """
    Read a fleet dataset as one table with ``topic`` and ``bag`` columns.

    Only the partitions of finished bags (those in the manifest) are read.
    Returns a pandas DataFrame when pandas is installed, else a polars
    DataFrame when polars is, else (or with ``as_arrow``) a pyarrow Table.
    Parquet stamps are timestamp[ns, UTC]; CSV stamps are read as text
    (``sec.nnnnnnnnn``), exactly as written.
    """
    import pyarrow.dataset as ds

    out = Path(out)
    found = records(out)
    if not found and not (out / MANIFEST_DIR).is_dir():
        raise BagError(str(out), 'is not a fleet dataset (no _manifest folder)')
    formats = {record['format'] for record in found}
    if len(formats) > 1:
        raise BagError(str(out), f'holds partitions of several formats ({", ".join(formats)})')
    fmt = formats.pop() if formats else 'parquet'
    files = [str(out / p['path']) for record in found for p in record['partitions']]
    partitioning = ds.partitioning(
        flavor='hive',
        schema=_partition_schema(),
    )
    if fmt == 'csv':
        import pyarrow as pa
        import pyarrow.csv as pa_csv

        text = {name: pa.string() for name in ('header_stamp', 'receive_time', 'frame_id')}
        file_format: Any = ds.CsvFileFormat(
            convert_options=pa_csv.ConvertOptions(column_types=text)
        )
    else:
        file_format = 'parquet'
    if files:
        table = ds.dataset(
            files, format=file_format, partitioning=partitioning, partition_base_dir=str(out)
        ).to_table()
    else:
        import pyarrow as pa

        table = pa.table(
            {TOPIC_KEY: pa.array([], pa.string()), BAG_KEY: pa.array([], pa.string())}
        )
    if as_arrow:
        return table
    try:
        import pandas  # noqa: F401
    except ImportError:
        pass
    else:
        return table.to_pandas()
    try:
        import polars
    except ImportError:
        return table
    return polars.from_arrow(table)


def _partition_schema() -> Any:
    import pyarrow as pa

    return pa.schema([(TOPIC_KEY, pa.string()), (BAG_KEY, pa.string())])
