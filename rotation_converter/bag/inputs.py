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

"""Opening the bag tool's inputs: bags read as one recording; every error names the file."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from rosbags.highlevel import AnyReader

from .definitions import reference_typestore
from ..files.errors import BagError

__all__ = ['describe_inputs', 'open_inputs', 'topic_types']


def describe_inputs(paths: Sequence[Path]) -> str:
    """Return the inputs as they appear in error messages."""
    return ', '.join(str(path) for path in paths)


def _bag_problem(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return f'not a readable bag ({text})'


def open_inputs(paths: Sequence[Path]) -> AnyReader:
    """
    Open an AnyReader over the inputs, read as one recording.

    BagError names the first bad input.
    """
    for path in paths:
        if not path.exists():
            raise BagError(str(path), 'no such file or directory')
        _check_one(path)
    reader = AnyReader(list(paths), default_typestore=reference_typestore())
    try:
        reader.open()
    except (
        Exception
    ) as exc:  # rosbags raises many types (AnyReaderError, apsw errors, OSError, ...)
        raise BagError(describe_inputs(paths), _bag_problem(exc)) from None
    return reader


def _check_one(path: Path) -> None:
    """Open and close one input alone, so that an error names that file."""
    try:
        reader = AnyReader([path], default_typestore=reference_typestore())
        reader.open()
    except Exception as exc:
        raise BagError(str(path), _bag_problem(exc)) from None
    reader.close()


def topic_types(reader: AnyReader) -> dict[str, str]:
    """Topic -> message type name of every topic in the bag."""
    return {conn.topic: conn.msgtype for conn in reader.connections}
