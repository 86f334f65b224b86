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
Euler-angle conventions: one table for all 24 axes strings, parsed once at import.

An axes string is 's' (static, extrinsic: fixed axes) or 'r' (rotating,
intrinsic: moving axes) followed by the three axes in the order the angles are
given.  scipy's spelling is accepted too: lowercase 'xyz' is extrinsic,
uppercase 'XYZ' is intrinsic.  'rpy' is 'sxyz' (REP 103, tf).  Every
conversion runs through the same code path, driven by the fields of
EulerConvention.
"""

from __future__ import annotations

from itertools import product
from typing import NamedTuple

from .errors import ConversionError

__all__ = [
    'ALIASES',
    'AXES_STRINGS',
    'CONVENTIONS',
    'DEFAULT_AXES',
    'EulerConvention',
    'euler_angle_names',
    'euler_convention',
]

AXIS_LETTERS = 'xyz'
DEFAULT_AXES = 'sxyz'


class EulerConvention(NamedTuple):
    """
    One Euler convention, reduced to the extrinsic sequence the kernels work on.

    ``i, j, k`` are the axis indices (0 = x) of the extrinsic sequence: first,
    second and the axis that is neither (for proper Euler angles ``k`` is not
    the third rotation axis, which repeats ``i``).  ``parity`` is +1 when
    (i, j, k) is an even permutation of (x, y, z).  An intrinsic convention
    equals the extrinsic one with the axes and the angles reversed.
    """

    name: str
    axes: tuple[str, str, str]
    i: int
    j: int
    k: int
    parity: int
    proper: bool
    intrinsic: bool


def _build_table() -> dict[str, EulerConvention]:
    table: dict[str, EulerConvention] = {}
    for frame, letters in product('sr', product(AXIS_LETTERS, repeat=3)):
        first, second, third = letters
        if first == second or second == third:
            continue
        intrinsic = frame == 'r'
        i, j = AXIS_LETTERS.index(first), AXIS_LETTERS.index(second)
        if intrinsic:
            i = AXIS_LETTERS.index(third)
        proper = first == third
        k = 3 - i - j
        parity = 1 if (j - i) % 3 == 1 else -1
        name = frame + ''.join(letters)
        table[name] = EulerConvention(name, letters, i, j, k, parity, proper, intrinsic)
    return table


CONVENTIONS: dict[str, EulerConvention] = _build_table()
AXES_STRINGS: tuple[str, ...] = tuple(sorted(CONVENTIONS))
ALIASES: dict[str, str] = {'rpy': 'sxyz'}
for _name in AXES_STRINGS:
    ALIASES[_name[1:] if _name[0] == 's' else _name[1:].upper()] = _name
del _name

# Every accepted spelling (the 24 strings and their aliases) -> its convention.
CONVENTION_LOOKUP: dict[str, EulerConvention] = {
    **CONVENTIONS,
    **{a: CONVENTIONS[n] for a, n in ALIASES.items()},
}


def euler_convention(axes: str = DEFAULT_AXES) -> EulerConvention:
    """
    Look up the convention of an axes string.

    Parameters
    ----------
    axes : str, optional
        One of the 24 strings ('sxyz', 'rzyx', ...: 's' static or 'r'
        rotating, then the axes in the order of the angles), a scipy
        spelling ('xyz' extrinsic, 'ZYX' intrinsic) or 'rpy' (= 'sxyz').

    Returns
    -------
    EulerConvention
        Its ``name`` is the 24-string spelling.

    Raises
    ------
    ConversionError
        For any other value; the message lists the valid strings.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.euler_convention('ZYX').name, rc.euler_convention('rpy').name
    ('rzyx', 'sxyz')

    """
    try:
        return CONVENTION_LOOKUP[axes]
    except (KeyError, TypeError):
        raise ConversionError(
            f'unknown Euler axes {axes!r}: expected one of {", ".join(AXES_STRINGS)} '
            f"(tf/transforms3d), their scipy spellings such as 'xyz' (extrinsic) or 'XYZ' "
            f"(intrinsic), or 'rpy' (= sxyz)"
        ) from None


def euler_angle_names(axes: str = DEFAULT_AXES) -> tuple[str, str, str]:
    """
    Name the three angles of an axes string, in order.

    Parameters
    ----------
    axes : str, optional
        The Euler convention, default 'sxyz'.

    Returns
    -------
    tuple of three str
        roll, pitch, yaw for sxyz; yaw, pitch, roll for rzyx; otherwise the
        axis letters, numbered where an axis repeats (proper Euler angles).

    Raises
    ------
    ConversionError
        For an unknown axes string.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.euler_angle_names(), rc.euler_angle_names('szxz')
    (('roll', 'pitch', 'yaw'), ('z1', 'x', 'z2'))

    """
    conv = euler_convention(axes)
    if conv.name == 'sxyz':
        return ('roll', 'pitch', 'yaw')
    if conv.name == 'rzyx':
        return ('yaw', 'pitch', 'roll')
    first, second, third = conv.axes
    if conv.proper:
        return (first + '1', second, third + '2')
    return (first, second, third)
