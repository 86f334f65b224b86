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
The errors of the bag tool and the fleet: bad input or output, named in one line.

Library functions (``convert_bag``, ``read_orientations``, ``convert_fleet``)
name a bad argument by its parameter (``to``, ``out_bag``, ...) in a
``ParameterError``; the command line says the option instead (``--to``,
``--out-bag``; rotation_converter/cli/common.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional, Union

__all__ = ['BagError', 'Named', 'ParameterError']


@dataclass(frozen=True)
class Named:
    """
    A value as the caller gave it, with the parameter that names it ('csv', 'inputs', ...).

    ``value`` None: the parameter alone.
    """

    parameter: str
    value: Any = None

    def describe(self, words: Optional[Callable[[str], str]] = None) -> str:
        """Return '<parameter> <value>', the parameter spelled by ``words`` (default: as is)."""
        name = words(self.parameter) if words is not None else self.parameter
        return name if self.value is None else f'{name} {self.value}'

    def __str__(self) -> str:
        return self.describe()


Part = Union[str, Named]


class BagError(Exception):
    """
    A bag, topic or output that cannot be used; ``str()`` is '<path>: <problem>'.

    ``BagError(path, *parts)``: the problem is the ``parts`` joined, each a
    str or a Named (a parameter the problem mentions, e.g. as advice);
    ``describe(words)`` spells those parameters with ``words``.
    """

    def __init__(self, path: Part, *parts: Part) -> None:
        self.subject = path
        self.parts = parts
        self.path = str(path)
        self.problem = ''.join(map(str, parts))
        super().__init__(f'{self.path}: {self.problem}')

    def describe(self, words: Callable[[str], str]) -> str:
        """Return '<path>: <problem>' with every parameter spelled by ``words``."""
        subject, *parts = (
            part.describe(words) if isinstance(part, Named) else part
            for part in (self.subject, *self.parts)
        )
        return f'{subject}: {"".join(parts)}'


class ParameterError(BagError):
    """
    A bad argument of a library function, named by its parameter.

    ``ParameterError(subject, *parts)``: ``subject`` is the parameter's name
    or a Named (the parameter and the value at fault, e.g. a path).
    """

    def __init__(self, subject: Part, *parts: Part) -> None:
        super().__init__(subject if isinstance(subject, Named) else Named(subject), *parts)

    @property
    def parameter(self) -> str:
        """Return the name of the bad parameter."""
        return self.subject.parameter
