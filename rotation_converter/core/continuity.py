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
Continuity over time: Euler angles without 2*pi jumps, quaternions without sign flips.

Both work on a time series (N, 3) or (N, 4), row 0 first, and can be applied
chunk by chunk: pass the last output row of the previous chunk as
``previous`` and the result is the same as for the whole series at once.
Rows with a NaN (invalid samples) stay NaN and are skipped: the next valid
row continues from the last valid one.
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from ._inputs import float64_values, float_array
from .errors import ConversionError

__all__ = ['quat_sign_continuity', 'unwrap_angles']

_TURN_RADIANS = 2.0 * math.pi
_TURN_DEGREES = 360.0


def unwrap_angles(angles: Any, degrees: bool = False, *, previous: Any = None) -> np.ndarray:
    """
    Remove the jumps of whole turns from a time series of angles.

    Parameters
    ----------
    angles : array_like, shape (N,) or (N, k)
        A series of N samples of one angle, or of k angles (Euler angles:
        k = 3), row 0 first.
    degrees : bool, optional
        The angles are in degrees (a turn is 360) instead of radians (2 pi).
    previous : array_like, shape (k,) or (), optional
        The last unwrapped row before ``angles``, when the series comes in
        chunks: the first row is moved by whole turns to within half a turn
        of it.

    Returns
    -------
    numpy.ndarray of float64, the shape of ``angles``
        A new array, each column continuous: every step of more than half a
        turn is made smaller by whole turns.  NaN entries stay NaN and do not
        break the series.

    Raises
    ------
    ConversionError
        For a shape other than (N,) or (N, k), entries that are not real
        numbers, or a ``previous`` of the wrong size.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.unwrap_angles([170, -170, -150], degrees=True)
    array([170., 190., 210.])
    >>> rc.unwrap_angles([-170], degrees=True, previous=190)
    array([190.])

    """
    a = float64_values(angles, 'angles')
    if a.ndim not in (1, 2):
        raise ConversionError(f'angles must have shape (N,) or (N, k), got shape {a.shape}')
    columns = a.reshape(len(a), -1)
    turn = _TURN_DEGREES if degrees else _TURN_RADIANS
    out = columns.copy()
    start = None if previous is None else float64_values(previous, 'previous').reshape(-1)
    if start is not None and start.size != columns.shape[1]:
        raise ConversionError(
            f'previous has {start.size} angles, the series has {columns.shape[1]} columns'
        )
    for column in range(columns.shape[1]):
        values = columns[:, column]
        finite = np.flatnonzero(np.isfinite(values))
        if finite.size == 0:
            continue
        kept = values[finite]
        if start is not None and math.isfinite(start[column]):
            anchored = np.concatenate(([start[column]], kept))
            out[finite, column] = np.unwrap(anchored, period=turn)[1:]
        else:
            out[finite, column] = np.unwrap(kept, period=turn)
    return out.reshape(a.shape)


def quat_sign_continuity(quat: Any, *, previous: Optional[Any] = None) -> np.ndarray:
    """
    Choose each quaternion's sign so that a time series has no sign flips.

    q and -q are the same rotation; this picks, row by row, the sign that
    makes q[i] . q[i-1] >= 0.

    Parameters
    ----------
    quat : array_like, shape (N, 4) or (4,)
        A series of quaternions (x, y, z, w), row 0 first; (4,) is a series
        of one.
    previous : array_like, shape (4,), optional
        The last output row before ``quat``, when the series comes in
        chunks.

    Returns
    -------
    numpy.ndarray of float64, the shape of ``quat``
        A new array of the same rotations, signs chosen.  NaN rows stay NaN
        and are skipped.

    Raises
    ------
    ConversionError
        For a shape other than (N, 4) or (4,), or entries that are not real
        numbers.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_sign_continuity([(0, 0, 0.6, 0.8), (0, 0, -0.6, -0.8)])
    array([[0. , 0. , 0.6, 0.8],
           [0. , 0. , 0.6, 0.8]])

    """
    series = float_array(quat, 'quaternion', (4,))
    if series.ndim > 2:
        raise ConversionError(
            f'quaternions must have shape (N, 4) or (4,), got shape {series.shape}'
        )
    q = series.reshape(-1, 4)
    out = q.copy()
    valid = np.flatnonzero(np.isfinite(q).all(axis=1))
    if valid.size == 0:
        return out.reshape(series.shape)
    kept = q[valid]
    dots = np.einsum('ij,ij->i', kept[1:], kept[:-1])
    steps = np.where(dots < 0.0, -1.0, 1.0)
    first = 1.0
    if previous is not None:
        anchor = float_array(previous, 'previous quaternion', (4,)).reshape(4)
        if np.isfinite(anchor).all() and float(kept[0] @ anchor) < 0.0:
            first = -1.0
    signs = np.cumprod(np.concatenate(([first], steps)))
    out[valid] = kept * signs[:, np.newaxis] + 0.0
    return out.reshape(series.shape)
