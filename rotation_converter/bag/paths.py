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
Checks of the command's paths before anything is written: never write over or into an input bag.

Every path is resolved first: symbolic links, ``..``, and (by comparing
device and inode numbers of what exists) hard links and the case of a name
on a case-insensitive file system.  Refused, with BagError naming both paths:

- an output that is an input (a bag folder, a .db3, .mcap or ROS 1 .bag
  file, one of SQLite's -wal, -shm or -journal files beside it) or lies inside
  an input bag folder (a folder given as input, or the folder of an input
  storage file when it holds a metadata.yaml, such as the metadata.yaml itself);
- two outputs that are the same file, or one inside the other (--out-bag);
- an input given twice, or given with a folder that holds it.

Missing inputs are left to the reader, which names them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations
import os
from pathlib import Path
import secrets
from typing import Optional

from ..files.errors import Named, ParameterError

__all__ = ['NamedPath', 'check_paths']

METADATA_FILE = 'metadata.yaml'
SQLITE_SIDECARS = ('-wal', '-shm', '-journal')
CASE_PROBE_BYTES = 4


class NamedPath(Named):
    """A path as the caller gave it, with the parameter that names it (``csv``, or ``inputs``)."""

    def __init__(self, parameter: str, path: Path) -> None:
        super().__init__(parameter, path)

    @property
    def path(self) -> Path:
        """Return the path."""
        return self.value


def _identity(path: Path) -> Optional[tuple[int, int]]:
    """(device, inode) of what ``path`` names, following links; None if it does not exist."""
    try:
        info = os.stat(path)
    except OSError:
        return None
    return info.st_dev, info.st_ino


def _resolved(path: Path) -> Path:
    """Return the absolute path, symbolic links and ``..`` resolved (lexically where it ends)."""
    return Path(os.path.realpath(path))


def _ancestors(path: Path) -> list[tuple[int, int]]:
    """Identities of the existing folders that hold ``path`` (resolved), nearest first."""
    found = []
    for parent in _resolved(path).parents:
        identity = _identity(parent)
        if identity is not None:
            found.append(identity)
    return found


def _case_insensitive(folder: Path) -> bool:
    """Tell whether names in ``folder`` ignore case: a hidden probe is looked up in upper case."""
    probe = folder / f'.rotation_converter.{os.getpid()}.{secrets.token_hex(CASE_PROBE_BYTES)}'
    try:
        probe.touch(exist_ok=False)
    except OSError:
        return False  # not writable: the output will fail there with its own error
    try:
        return os.path.lexists(folder / probe.name.upper())
    finally:
        try:
            probe.unlink()
        except OSError:
            pass


@dataclass(frozen=True)
class _Input:
    """An existing input: what it is, the files that belong to it, the bag folder it makes."""

    named: NamedPath
    identity: tuple[int, int]
    members: tuple[tuple[tuple[int, int], Path], ...]  # files beside it that are part of it
    folder: Optional[
        tuple[tuple[int, int], Path]
    ]  # a bag folder: nothing may be written inside it


def _describe(named: NamedPath) -> Optional[_Input]:
    path = named.path
    identity = _identity(path)
    if identity is None:
        return None
    if path.is_dir():
        return _Input(named, identity, (), (identity, path))
    members = []
    for suffix in SQLITE_SIDECARS:
        sidecar = path.with_name(path.name + suffix)
        sidecar_identity = _identity(sidecar)
        if sidecar_identity is not None:
            members.append((sidecar_identity, sidecar))
    parent = _resolved(path).parent
    folder = None
    if (parent / METADATA_FILE).is_file():
        parent_identity = _identity(parent)
        if parent_identity is not None:
            folder = (parent_identity, parent)
    return _Input(named, identity, tuple(members), folder)


def _same_file(a: Path, b: Path) -> bool:
    """Whether two output paths name one file, existing or not (same folder, same name)."""
    identity_a, identity_b = _identity(a), _identity(b)
    if identity_a is not None and identity_b is not None:
        return identity_a == identity_b
    if identity_a is not None or identity_b is not None:
        return False
    real_a, real_b = _resolved(a), _resolved(b)
    folder = _identity(real_a.parent)
    if folder is None or folder != _identity(real_b.parent):
        return real_a == real_b
    if real_a.name == real_b.name:
        return True
    return real_a.name.casefold() == real_b.name.casefold() and _case_insensitive(real_a.parent)


def _inside(inner: Path, outer: Path) -> bool:
    """Whether ``inner`` lies inside the folder ``outer`` (which may not exist yet)."""
    identity = _identity(outer)
    if identity is not None:
        return identity in _ancestors(inner)
    return _resolved(outer) in _resolved(inner).parents


def _resolution(a: Path, b: Path) -> str:
    """' (both are REAL)' when the two paths differ as given, else ''."""
    real = _resolved(a)
    return '' if os.path.abspath(a) == os.path.abspath(b) else f' (both are {real})'


def _real(path: Path) -> str:
    """Return ' (it is REAL)' when links or ``..`` make ``path`` another place than it reads."""
    real = _resolved(path)
    return '' if str(real) == os.path.abspath(path) else f' (it is {real})'


def _check_output(output: NamedPath, inputs: Sequence[_Input]) -> None:
    identity = _identity(output.path)
    ancestors = _ancestors(output.path)
    for item in inputs:
        if identity == item.identity:
            raise ParameterError(
                output,
                f'is the input {item.named.path}{_resolution(output.path, item.named.path)}; '
                'refusing to write over it',
            )
        for member_identity, member in item.members:
            if identity == member_identity:
                raise ParameterError(
                    output,
                    f'is {member}, part of the input {item.named.path}; refusing to write over it',
                )
        if item.folder is not None:
            folder_identity, folder = item.folder
            if folder_identity in ancestors:
                raise ParameterError(
                    output,
                    f'lies inside the input bag folder {folder}{_real(output.path)}; '
                    'refusing to write into it',
                )


def _check_outputs(outputs: Sequence[NamedPath]) -> None:
    for first, second in combinations(outputs, 2):
        if _same_file(first.path, second.path):
            raise ParameterError(
                first,
                'is the same file as ',
                second,
                f'{_resolution(first.path, second.path)}; give each output its own path',
            )
        for outer, inner in ((first, second), (second, first)):
            if outer.parameter == 'out_bag' and _inside(inner.path, outer.path):
                raise ParameterError(inner, 'lies inside ', outer, '; give it a path of its own')


def _check_inputs(inputs: Sequence[_Input]) -> None:
    for first, second in combinations(inputs, 2):
        if first.identity == second.identity:
            raise ParameterError(
                second.named,
                'is ',
                first.named,
                f' again{_resolution(first.named.path, second.named.path)}; '
                'give each bag once (its messages would be read twice)',
            )
        for outer, inner in ((first, second), (second, first)):
            if outer.named.path.is_dir() and outer.identity in _ancestors(inner.named.path):
                raise ParameterError(
                    inner.named,
                    'is part of ',
                    outer.named,
                    '; give each bag once (its messages would be read twice)',
                )


def check_paths(inputs: Sequence[Path], outputs: Sequence[NamedPath]) -> None:
    """Raise BagError for an input given twice, an output in an input, or colliding outputs."""
    described = [
        item
        for item in (_describe(NamedPath('inputs', Path(path))) for path in inputs)
        if item is not None
    ]
    _check_inputs(described)
    for output in outputs:
        _check_output(output, described)
    _check_outputs(list(outputs))
