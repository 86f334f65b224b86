"""Continuity over time: Euler angles without 2*pi jumps, quaternions without sign flips.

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

from ._inputs import float_array
from .errors import ConversionError

_TURN_RADIANS = 2.0 * math.pi
_TURN_DEGREES = 360.0


def unwrap_angles(angles: Any, degrees: bool = False, *, previous: Any = None) -> np.ndarray:
    """New array of angles (N,) or (N, k), each column continuous: jumps over half a turn become smaller by whole turns.

    ``previous`` (k,) is the last unwrapped row before ``angles``; the first
    row is then moved by whole turns to within half a turn of it.  Units are
    radians unless ``degrees``.  NaN entries stay NaN and do not break the series.
    """
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim not in (1, 2):
        raise ConversionError(f'angles must have shape (N,) or (N, k), got shape {a.shape}')
    columns = a.reshape(len(a), -1)
    turn = _TURN_DEGREES if degrees else _TURN_RADIANS
    out = columns.copy()
    start = None if previous is None else np.asarray(previous, dtype=np.float64).reshape(-1)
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
            out[finite, column] = np.unwrap(np.concatenate(([start[column]], kept)), period=turn)[
                1:
            ]
        else:
            out[finite, column] = np.unwrap(kept, period=turn)
    return out.reshape(a.shape)


def quat_sign_continuity(quat: Any, *, previous: Optional[Any] = None) -> np.ndarray:
    """New array of quaternions (N, 4) (x, y, z, w), each row's sign chosen so that q[i] . q[i-1] >= 0.

    q and -q are the same rotation; this picks the sign that makes the series
    continuous.  ``previous`` (4,) is the last output row before ``quat``.
    NaN rows stay NaN and are skipped.
    """
    q = float_array(quat, 'quaternion', (4,)).reshape(-1, 4)
    out = q.copy()
    valid = np.flatnonzero(np.isfinite(q).all(axis=1))
    if valid.size == 0:
        return out
    kept = q[valid]
    dots = np.einsum('ij,ij->i', kept[1:], kept[:-1])
    steps = np.where(dots < 0.0, -1.0, 1.0)
    first = 1.0
    if previous is not None:
        anchor = float_array(previous, 'previous quaternion', (4,)).reshape(4)
        if np.isfinite(anchor).all() and float(kept[0] @ anchor) < 0.0:
            first = -1.0
    signs = np.cumprod(np.concatenate(([first], steps)))
    out[valid] = kept * signs[:, np.newaxis]
    return out
