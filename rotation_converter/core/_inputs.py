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
Coercion and validation of inputs: one place for shapes, finiteness and tolerances.

One item, however it is written (a tuple or list of floats or ints, numpy
scalars, an array of shape (n,)), reaches the single-item paths as a tuple of
numbers they compute with directly (item_or_batch); anything with a batch
shape reaches the batch paths as a float64 array.

Batch rule: with ``invalid="raise"`` (the default) any invalid row raises
ConversionError naming the first bad row and how many there are; with
``invalid="nan"`` the bad rows come out as NaN (and gimbal_lock False) and the
good rows are converted as if alone.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Callable, NamedTuple, Optional, Sequence, Union

import numpy as np

from .errors import ConversionError
from .tolerances import (
    AXIS_MIN_NORM,
    MATRIX_ORTHONORMAL_TOLERANCE,
    QUAT_MIN_NORM,
    QUAT_MIN_NORM2,
    QUAT_NORM2_HIGH,
    QUAT_NORM2_LOW,
    QUAT_NORM_TOLERANCE,
)

__all__ = [
    'ARRAY',
    'BLOCK_ROWS',
    'Backend',
    'FAST_FLOAT_TYPES',
    'SCALAR',
    'axis_angle_arrays',
    'batch_error',
    'check_policy',
    'describe_axis',
    'describe_quat',
    'finite_array',
    'float64_values',
    'float_array',
    'item_or_batch',
    'matrix_check',
    'matrix_defects',
    'new_array',
    'new_tuple',
    'one_number',
    'quat_array',
    'quat_is_valid',
    'quat_norm_check',
    'rotation_vector_array',
]

INVALID_POLICIES = ('raise', 'nan')
_INF = math.inf
# Types the single-item paths compute with directly: float64 arithmetic, exact.
FAST_FLOAT_TYPES = frozenset((float, np.float64))
# Batches are converted in blocks of this many rows, so temporaries stay in cache.
BLOCK_ROWS = 8192
# For the single-item paths, bound once: looking up np.array costs ~30 ns per call, and a
# NamedTuple built by tuple.__new__ skips its Python-level __new__ (~100 ns).
new_array = np.array
new_tuple = tuple.__new__


class Backend(NamedTuple):
    """The few functions a kernel needs, for Python floats or for numpy arrays."""

    sin: Callable[..., Any]
    cos: Callable[..., Any]
    select: Callable[..., Any]


def _select_scalar(condition: bool, if_true: float, if_false: float) -> float:
    return if_true if condition else if_false


SCALAR = Backend(math.sin, math.cos, _select_scalar)
ARRAY = Backend(np.sin, np.cos, np.where)


def check_policy(invalid: str) -> None:
    """Raise ConversionError unless ``invalid`` is 'raise' or 'nan'."""
    if invalid not in INVALID_POLICIES:
        raise ConversionError(f"invalid={invalid!r}: expected 'raise' or 'nan'")


def item_or_batch(value: Any, what: str, size: int) -> Union[tuple, np.ndarray]:
    """
    Return one item (shape (size,)) as a tuple of numbers, or a batch as a float64 array.

    However one item is written (floats, ints, numpy scalars, an array), it
    comes out as a tuple, so every spelling takes the same single-item path
    and gives the same result, of the same type.  A tuple or list of Python
    floats (or np.float64), or a float array of shape (size,), is passed on
    at once (the fast path); anything else goes through float_array, which
    converts exactly or names the problem.
    """
    kind = type(value)
    if kind is tuple or kind is list:
        if len(value) == size:
            for v in value:  # a plain loop: all() over a generator costs a microsecond here
                if type(v) not in FAST_FLOAT_TYPES:
                    break
            else:
                return value if kind is tuple else tuple(value)
    elif kind is np.ndarray and value.shape == (size,) and value.dtype.kind == 'f':
        return tuple(value.tolist())
    array = float_array(value, what, (size,))
    return tuple(array.tolist()) if array.ndim == 1 else array


def one_number(value: Any, what: str) -> Optional[float]:
    """Return ``value`` as a Python float when it is one real number (of any type), else None."""
    if type(value) in FAST_FLOAT_TYPES:
        return value
    array = float64_values(value, what)
    return float(array) if array.ndim == 0 else None


def float64_values(value: Any, what: str) -> np.ndarray:
    """Return ``value`` as a float64 array of real numbers (ints, floats; no bools, complex)."""
    masked = sys.modules.get('numpy.ma')  # not loaded: no masked array exists (np.ma loads it)
    if masked is not None and isinstance(value, masked.MaskedArray):
        raise ConversionError(
            f'{what} is a masked array: fill the masked entries (e.g. with NaN) first'
        )
    try:
        array = np.asarray(value)
        if array.dtype.kind not in 'iuf':
            raise TypeError(f'entries of type {array.dtype} are not real numbers')
        return array.astype(np.float64, copy=False)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ConversionError(f'{what} {_short(value)} is not numeric ({exc})') from None


def float_array(value: Any, what: str, item_shape: tuple[int, ...]) -> np.ndarray:
    """Return ``value`` as a float64 array of shape (..., *item_shape); never written to."""
    array = float64_values(value, what)
    if array.shape[max(array.ndim - len(item_shape), 0):] != item_shape:
        want = ', '.join(map(str, item_shape))
        raise ConversionError(
            f'{what} must have shape {item_shape} or (..., {want}), '
            f'got shape {array.shape}: {_short(value)}'
        )
    return array


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 120 else text[:117] + '...'


def _fmt(values: Sequence[float]) -> str:
    return '(' + ', '.join(f'{v:.9g}' for v in values) + ')'


def describe_quat(values: Sequence[float], normalize: bool) -> str:
    """Say why one quaternion (x, y, z, w) is invalid."""
    text = f'quaternion (x, y, z, w) = {_fmt(values)}'
    if not all(math.isfinite(v) for v in values):
        return f'{text} has a NaN or Inf component'
    norm = math.hypot(*values)
    if norm < QUAT_MIN_NORM:
        return f'{text} has norm {norm:.3g}, below {QUAT_MIN_NORM:g}: not a rotation'
    if normalize:
        return (
            f'{text} has norm {norm:.9g}: too large to normalize in float64 (its square overflows)'
        )
    hint = '; pass normalize=True to accept it'
    return f'{text} has norm {norm:.9g}, not within {QUAT_NORM_TOLERANCE:g} of 1{hint}'


def quat_is_valid(norm2: float, normalize: bool) -> bool:
    """Tell whether a quaternion with this squared norm is accepted (NaN never is)."""
    if QUAT_NORM2_LOW <= norm2 <= QUAT_NORM2_HIGH:
        return True
    return normalize and QUAT_MIN_NORM2 <= norm2 < _INF


def batch_error(what: str, bad: np.ndarray, describe: Callable[[tuple], str]) -> ConversionError:
    """Build one error for a batch: how many rows are bad and why the first one is."""
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    reason = describe(index)
    if bad.ndim == 0:
        return ConversionError(reason)
    count = int(bad.sum())
    where = index[0] if len(index) == 1 else index
    return ConversionError(
        f'{count} of {bad.size} {what} invalid; the first, at index {where}: {reason}'
    )


def quat_array(
    quat: Any, normalize: bool, invalid: str
) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """Validate quaternions (..., 4): return them, their squared norms, their bad-row mask."""
    q = float_array(quat, 'quaternion', (4,))
    norm2 = np.einsum('...i,...i->...', q, q)
    return q, norm2, quat_norm_check(q, norm2, normalize, invalid)


def quat_norm_check(
    q: np.ndarray, norm2: np.ndarray, normalize: bool, invalid: str
) -> Optional[np.ndarray]:
    """Return the bad-row mask of quaternions q (..., 4) of squared norms norm2, or None."""
    if normalize:
        ok = (norm2 >= QUAT_MIN_NORM2) & (norm2 < _INF)
    else:
        ok = (norm2 >= QUAT_NORM2_LOW) & (norm2 <= QUAT_NORM2_HIGH)
    if ok.all():
        return None
    bad = ~ok
    if invalid == 'raise':
        raise batch_error(
            'quaternions are', bad, lambda i: describe_quat(q[i].tolist(), normalize)
        )
    return bad


def finite_array(
    value: Any, what: str, item_shape: tuple[int, ...], invalid: str
) -> tuple[np.ndarray, Optional[np.ndarray]]:
    """Validate that every item is finite: return the array and the bad-row mask or None."""
    array = float_array(value, what, item_shape)
    axes = tuple(range(-len(item_shape), 0))
    ok = np.isfinite(array).all(axis=axes)
    if ok.all():
        return array, None
    bad = ~ok
    if invalid == 'raise':
        raise batch_error(
            f'{what} values are',
            bad,
            lambda i: f'{what} {_fmt(array[i].ravel().tolist())} has a NaN or Inf component',
        )
    return array, bad


def matrix_defects(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """
    Return (defect, det) of 3x3 matrices given by their entries.

    The defect is the largest of |c0.c0 - 1|, |c1.c1 - 1|, |c0.c1| and the
    entries of |c0 x c1 - c2| (columns c0, c1, c2): 0 for a rotation.
    """
    defect = np.abs(m00 * m00 + m10 * m10 + m20 * m20 - 1.0)
    np.maximum(defect, np.abs(m01 * m01 + m11 * m11 + m21 * m21 - 1.0), out=defect)
    np.maximum(defect, np.abs(m00 * m01 + m10 * m11 + m20 * m21), out=defect)
    cross_x = m10 * m21 - m20 * m11
    cross_y = m20 * m01 - m00 * m21
    cross_z = m00 * m11 - m10 * m01
    np.maximum(defect, np.abs(cross_x - m02), out=defect)
    np.maximum(defect, np.abs(cross_y - m12), out=defect)
    np.maximum(defect, np.abs(cross_z - m22), out=defect)
    det = cross_x * m02 + cross_y * m12 + cross_z * m22
    return defect, det


def matrix_check(
    m: np.ndarray, defect: np.ndarray, det: np.ndarray, invalid: str
) -> Optional[np.ndarray]:
    """Return the bad-row mask of matrices (..., 3, 3) from their defects, or None."""
    ok = defect <= MATRIX_ORTHONORMAL_TOLERANCE
    if ok.all():
        return None
    bad = ~ok
    if invalid == 'raise':
        raise batch_error(
            'matrices are', bad, lambda i: _describe_matrix(m[i], float(defect[i]), float(det[i]))
        )
    return bad


def _describe_matrix(m: np.ndarray, defect: float, det: float) -> str:
    """Say why one 3x3 matrix is not a rotation."""
    text = 'rotation matrix [' + ', '.join(_fmt(row) for row in m.tolist()) + ']'
    if not np.isfinite(m).all():
        return f'{text} has a NaN or Inf entry'
    if det < 0.0:
        return f'{text} has determinant {det:.6g}: a reflection, not a rotation'
    return (
        f'{text} is not a rotation: its columns are off orthonormal and right-handed '
        f'by {defect:.3g} > {MATRIX_ORTHONORMAL_TOLERANCE:g}'
    )


def describe_axis(axis: Sequence[float], angle: float) -> str:
    """Say why one axis-angle pair is invalid."""
    text = f'axis {_fmt(axis)} with angle {angle:.9g}'
    if not (all(math.isfinite(v) for v in axis) and math.isfinite(angle)):
        return f'{text} has a NaN or Inf component'
    return (
        f'{text}: the axis has norm {math.hypot(*axis):.3g} (below {AXIS_MIN_NORM:g}) '
        'but the angle is not zero'
    )


def _describe_rotation_vector(rotation_vector: Sequence[float]) -> str:
    """Say why one rotation vector is invalid."""
    text = f'rotation vector {_fmt(rotation_vector)}'
    if not all(math.isfinite(v) for v in rotation_vector):
        return f'{text} has a NaN or Inf component'
    norm = math.hypot(*rotation_vector)
    return f'{text} is too long: its norm {norm:.3g} overflows float64 arithmetic'


def axis_angle_arrays(
    axis: Any, angle: Any, invalid: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """
    Validate axes (..., 3) and angles (...), which broadcast together.

    Return the axes, the angles, the axis norms (overflow-safe) and the
    bad-row mask or None.
    """
    a = float_array(axis, 'axis', (3,))
    theta = float64_values(angle, 'angle')
    try:
        a, theta = np.broadcast_arrays(a, theta[..., np.newaxis])
    except ValueError:
        raise ConversionError(
            f'axis of shape {a.shape} and angle of shape {theta.shape} do not match'
        ) from None
    theta = theta[..., 0]
    with np.errstate(invalid='ignore'):
        norm = np.hypot.reduce(a, axis=-1) if a.size else np.zeros(a.shape[:-1])
    ok = np.isfinite(norm) & np.isfinite(theta) & ((norm >= AXIS_MIN_NORM) | (theta == 0.0))
    if ok.all():
        return a, theta, norm, None
    bad = ~ok
    if invalid == 'raise':
        raise batch_error(
            'axis-angle pairs are', bad, lambda i: describe_axis(a[i].tolist(), float(theta[i]))
        )
    return a, theta, norm, bad


def rotation_vector_array(
    rotation_vector: Any, invalid: str
) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """Validate rotation vectors (..., 3): return them, their norms and their bad-row mask."""
    r = float_array(rotation_vector, 'rotation vector', (3,))
    with np.errstate(all='ignore'):
        norm = np.sqrt(np.einsum('...i,...i->...', r, r))
    ok = np.isfinite(norm)
    if ok.all():
        return r, norm, None
    bad = ~ok
    if invalid == 'raise':
        raise batch_error(
            'rotation vectors are', bad, lambda i: _describe_rotation_vector(r[i].tolist())
        )
    return r, norm, bad
