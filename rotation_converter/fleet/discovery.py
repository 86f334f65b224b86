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
Finding the recordings of a fleet: every bag under the SOURCEs, each with a stable, unique name.

A SOURCE is a bag (a folder with metadata.yaml, a .db3, .mcap or ROS 1 .bag
file) or a folder searched recursively for bags: a folder holding a
metadata.yaml is one bag (not searched further), and every .db3, .mcap or
.bag file outside such a folder is one bag.  Names starting with '.' or '_'
are not searched, nor is the output folder.

A bag's name is its path relative to the folder that holds its SOURCE, with
'/' between the parts (``fleet/robot1/drive_03`` for
``/data/fleet/robot1/drive_03`` found in SOURCE ``/data/fleet``; ``run.bag``
for a SOURCE ``/data/run.bag``), so it stays the same from run to run and
between machines that mount the data at different places.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import os
from pathlib import Path
from typing import Optional
from urllib.parse import quote, unquote

from ..files.errors import BagError

__all__ = ['BAG_SUFFIXES', 'BagSource', 'escape', 'find_bags', 'unescape']

METADATA_FILE = 'metadata.yaml'
BAG_SUFFIXES = ('.bag', '.db3', '.mcap')
HIDDEN_PREFIXES = ('.', '_')
MAX_SEGMENT_BYTES = 255  # the longest file name of common file systems


@dataclass(frozen=True)
class BagSource:
    """One recording: its name in the dataset and the path read (a bag folder or file)."""

    name: str
    path: Path


def escape(name: str) -> str:
    """Encode a name as one reversible path segment (percent-encode all but [A-Za-z0-9_.-~])."""
    return quote(name, safe='')


def unescape(segment: str) -> str:
    """Decode the name that ``escape`` encoded."""
    return unquote(segment)


def _is_bag_file(path: Path) -> bool:
    return path.suffix.lower() in BAG_SUFFIXES


def _search(folder: Path, skip: Optional[Path]) -> list[Path]:
    """Bags under ``folder`` (not a bag itself), in sorted order."""
    found: list[Path] = []
    try:
        entries = sorted(os.scandir(folder), key=lambda entry: entry.name)
    except OSError as exc:
        raise BagError(str(folder), f'cannot be searched ({exc.strerror or exc})') from None
    for entry in entries:
        if entry.name.startswith(HIDDEN_PREFIXES):
            continue
        path = Path(entry.path)
        if entry.is_dir():
            if skip is not None and os.path.realpath(path) == os.path.realpath(skip):
                continue
            if (path / METADATA_FILE).is_file():
                found.append(path)
            else:
                found.extend(_search(path, skip))
        elif entry.is_file() and _is_bag_file(path):
            found.append(path)
    return found


def _bags_of(source: Path, skip: Optional[Path]) -> list[Path]:
    if source.is_dir():
        if (source / METADATA_FILE).is_file():
            return [source]
        found = _search(source, skip)
        if not found:
            raise BagError(
                str(source), 'holds no bag (a folder with metadata.yaml, .db3, .mcap or .bag file)'
            )
        return found
    if source.is_file():
        if not _is_bag_file(source):
            raise BagError(
                str(source), 'is not a bag (expected a bag folder, a .db3, .mcap or .bag file)'
            )
        return [source]
    raise BagError(str(source), 'no such file or directory')


def find_bags(sources: Sequence[Path], out: Optional[Path] = None) -> list[BagSource]:
    """
    Find and name every bag of the SOURCEs; BagError for a missing SOURCE, no bag, a name clash.

    The same bag reached twice (a SOURCE and a folder holding it) and two
    bags with one name are errors naming both paths.
    """
    bags: list[BagSource] = []
    by_name: dict[str, Path] = {}
    by_identity: dict[str, Path] = {}
    for source in sources:
        source = Path(source)
        base = Path(os.path.abspath(source)).parent
        for path in _bags_of(source, out):
            absolute = Path(os.path.abspath(path))
            real = os.path.realpath(absolute)
            if real in by_identity:
                raise BagError(
                    str(path),
                    f'is {by_identity[real]} again; give each bag once '
                    '(its messages would be converted twice)',
                )
            name = absolute.relative_to(base).as_posix()
            if name in by_name:
                raise BagError(
                    str(path),
                    f'has the same name {name!r} as {by_name[name]}; give the folder that '
                    'holds both, so that their names differ',
                )
            if len(f'bag={escape(name)}'.encode()) > MAX_SEGMENT_BYTES:
                raise BagError(str(path), f'its name {name!r} is too long for a folder name')
            by_identity[real] = path
            by_name[name] = path
            bags.append(BagSource(name, absolute))
    return bags
