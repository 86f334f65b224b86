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

"""Quaternions (x, y, z, w), as in geometry_msgs/Quaternion, and rotation matrices (v' = R v)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._inputs import (
    batch_error,
    BLOCK_ROWS,
    check_policy,
    describe_quat,
    float_array,
    item_or_batch,
    matrix_check,
    matrix_defects,
    new_array,
    quat_array,
    quat_is_valid,
)
from .errors import ConversionError
from .tolerances import QUAT_MIN_NORM2

__all__ = [
    'matrix_to_quat',
    'quat_canonical',
    'quat_conjugate',
    'quat_inverse',
    'quat_multiply',
    'quat_normalize',
    'quat_to_matrix',
]

_NAN4 = (float('nan'),) * 4


def flips_to_canonical(x: float, y: float, z: float, w: float) -> bool:
    """Tell whether -q rather than q is canonical: w > 0, or w == 0 and its first non-zero > 0."""
    return w < 0.0 or (
        w == 0.0 and (x < 0.0 or (x == 0.0 and (y < 0.0 or (y == 0.0 and z < 0.0))))
    )


def canonical_quat_scalar(
    x: float, y: float, z: float, w: float, norm2: float
) -> tuple[float, float, float, float]:
    """Return the unit (x, y, z, w) with the canonical sign (see flips_to_canonical)."""
    scale = -(norm2**-0.5) if flips_to_canonical(x, y, z, w) else norm2**-0.5
    return (x * scale + 0.0, y * scale + 0.0, z * scale + 0.0, w * scale + 0.0)


def canonical_sign(x: np.ndarray, y: np.ndarray, z: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Return per row +1.0 or -1.0: the sign that makes the quaternion canonical."""
    sign = np.copysign(1.0, w)
    zero = w == 0.0
    if zero.any():  # 180-degree rotations: the vectorized form of flips_to_canonical
        x0, y0, z0 = x[zero], y[zero], z[zero]
        flips = (x0 < 0.0) | ((x0 == 0.0) & ((y0 < 0.0) | ((y0 == 0.0) & (z0 < 0.0))))
        sign[zero] = np.where(flips, -1.0, 1.0)
    return sign


def _canonical_quat_array(q: np.ndarray, norm2: np.ndarray) -> np.ndarray:
    """Return a new array of unit quaternions (..., 4) with the canonical sign."""
    scale = canonical_sign(q[..., 0], q[..., 1], q[..., 2], q[..., 3]) / np.sqrt(norm2)
    return q * scale[..., np.newaxis] + 0.0  # + 0.0 turns -0.0 into 0.0


def canonical_unit_quat(q: np.ndarray) -> np.ndarray:
    """Return _canonical_quat_array of quaternions (..., 4) whose squared norms are not known."""
    return _canonical_quat_array(q, np.einsum('...i,...i->...', q, q))


def validated_quat_scalar(quat: tuple, normalize: bool, invalid: str) -> tuple[tuple, float]:
    """Return one quaternion and its squared norm; NaNs (norm2 NaN) when invalid='nan'."""
    x, y, z, w = quat
    norm2 = x * x + y * y + z * z + w * w
    if quat_is_valid(norm2, normalize):
        return quat, norm2
    if invalid == 'raise':
        raise ConversionError(describe_quat(quat, normalize))
    return _NAN4, float('nan')


def quat_normalize(quat: Any, *, invalid: str = 'raise') -> np.ndarray:
    """
    Scale quaternions (x, y, z, w) to unit norm, keeping their sign.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Quaternions (x, y, z, w) of any non-zero, finite norm.
    invalid : {'raise', 'nan'}, optional
        What a zero, NaN or Inf quaternion gives: an error, or NaN.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        q / |q|; the sign is kept (quat_canonical also chooses it).

    Raises
    ------
    ConversionError
        For a wrong shape, entries that are not real numbers, and (with
        invalid='raise') a zero, NaN or Inf quaternion.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_normalize((0, 0, 0, -2))
    array([ 0.,  0.,  0., -1.])

    """
    check_policy(invalid)
    q, norm2, bad = quat_array(quat, True, invalid)
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        out = q / np.sqrt(norm2)[..., np.newaxis]
    if bad is not None:
        out[bad] = np.nan
    return out


def quat_canonical(quat: Any, *, normalize: bool = False, invalid: str = 'raise') -> np.ndarray:
    """
    Return the canonical one of q and -q: unit norm and w >= 0.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Quaternions (x, y, z, w).
    normalize : bool, optional
        Accept quaternions whose norm is further than QUAT_NORM_TOLERANCE
        from 1.
    invalid : {'raise', 'nan'}, optional
        What an invalid quaternion gives: an error, or NaN.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        Unit quaternions with w >= 0; where w == 0 (180 degrees), the first
        non-zero of x, y, z is positive.  Every conversion to a quaternion
        returns this form.

    Raises
    ------
    ConversionError
        For a wrong shape, entries that are not real numbers, and (with
        invalid='raise') a quaternion that is zero, NaN, Inf or too far from
        unit norm.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_canonical((0, 0, -0.6, -0.8))
    array([0. , 0. , 0.6, 0.8])
    >>> rc.quat_canonical([0, 0, 0, 3], normalize=True)
    array([0., 0., 0., 1.])

    """
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(quat, 'quaternion', 4)
    if type(item) is tuple:
        q, norm2 = validated_quat_scalar(item, normalize, invalid)
        return new_array(canonical_quat_scalar(*q, norm2))
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        q, norm2, bad = quat_array(item, normalize, invalid)
        out = _canonical_quat_array(q, norm2)
    if bad is not None:
        out[bad] = np.nan
    return out


def quat_multiply(q1: Any, q2: Any) -> np.ndarray:
    """
    Multiply quaternions (x, y, z, w): the Hamilton product q1 * q2.

    Parameters
    ----------
    q1, q2 : array_like, shape (4,) or (..., 4)
        Quaternions (x, y, z, w); the leading shapes broadcast.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        q1 * q2: rotate by q2, then by q1.  Not normalized, sign kept.

    Raises
    ------
    ConversionError
        For wrong shapes, shapes that do not broadcast, or entries that are
        not real numbers.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> quarter_turn = rc.euler_to_quat((0, 0, 90), degrees=True)
    >>> rc.quat_to_euler(rc.quat_multiply(quarter_turn, quarter_turn), degrees=True)
    array([  0.,   0., 180.])

    """
    a = float_array(q1, 'quaternion', (4,))
    b = float_array(q2, 'quaternion', (4,))
    try:
        np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise ConversionError(
            f'quaternions of shapes {a.shape} and {b.shape} do not broadcast together'
        ) from None
    x1, y1, z1, w1 = np.moveaxis(a, -1, 0)
    x2, y2, z2, w2 = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ),
        axis=-1,
    )


def quat_conjugate(quat: Any) -> np.ndarray:
    """
    Return the conjugates (-x, -y, -z, w): the inverse rotations of unit quaternions.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Quaternions (x, y, z, w).

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        (-x, -y, -z, w), of the same norm.

    Raises
    ------
    ConversionError
        For a wrong shape or entries that are not real numbers.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_conjugate((0.0, 0.0, 0.6, 0.8))
    array([-0. , -0. , -0.6,  0.8])

    """
    q = float_array(quat, 'quaternion', (4,))
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def quat_inverse(quat: Any) -> np.ndarray:
    """
    Return the inverse quaternions conjugate(q) / |q|^2.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Quaternions (x, y, z, w) of any non-zero, finite norm.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        q^-1, so that quat_multiply(q, q^-1) = (0, 0, 0, 1).

    Raises
    ------
    ConversionError
        For a wrong shape, entries that are not real numbers, or a zero,
        NaN or Inf quaternion.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_inverse((0, 0, 0, 2))
    array([-0.  , -0.  , -0.  ,  0.5])

    """
    q = float_array(quat, 'quaternion', (4,))
    norm2 = np.einsum('...i,...i->...', q, q)
    bad = ~((norm2 >= QUAT_MIN_NORM2) & np.isfinite(norm2))
    if bad.any():
        raise batch_error('quaternions are', bad, lambda i: describe_quat(q[i].tolist(), True))
    return quat_conjugate(q) / norm2[..., np.newaxis]


def _quat_to_matrix_kernel(x, y, z, w, norm2):
    """Return rotation matrix entries (row-major) of (x, y, z, w); exact for any norm (2/|q|^2)."""
    s = 2.0 / norm2
    xs, ys, zs = x * s, y * s, z * s
    xx, yy, zz = x * xs, y * ys, z * zs
    xy, xz, yz = x * ys, x * zs, y * zs
    wx, wy, wz = w * xs, w * ys, w * zs
    return (
        1.0 - (yy + zz), xy - wz, xz + wy,
        xy + wz, 1.0 - (xx + zz), yz - wx,
        xz - wy, yz + wx, 1.0 - (xx + yy),
    )  # fmt: skip


def quat_to_matrix(quat: Any, *, normalize: bool = False, invalid: str = 'raise') -> np.ndarray:
    """
    Convert quaternions (x, y, z, w) to rotation matrices.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w).
    normalize : bool, optional
        Accept quaternions whose norm is further than QUAT_NORM_TOLERANCE
        from 1.
    invalid : {'raise', 'nan'}, optional
        What an invalid quaternion gives: an error, or a NaN matrix.

    Returns
    -------
    numpy.ndarray of float64, shape (3, 3) or (..., 3, 3)
        Rotation matrices acting on column vectors (v' = R v).

    Raises
    ------
    ConversionError
        As quat_canonical.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_to_matrix((1, 0, 0, 0))
    array([[ 1.,  0.,  0.],
           [ 0., -1.,  0.],
           [ 0.,  0., -1.]])

    """
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(quat, 'quaternion', 4)
    if type(item) is tuple:
        (x, y, z, w), norm2 = validated_quat_scalar(item, normalize, invalid)
        return new_array(_quat_to_matrix_kernel(x, y, z, w, norm2)).reshape(3, 3)
    q, norm2, bad = quat_array(item, normalize, invalid)
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        entries = _quat_to_matrix_kernel(q[..., 0], q[..., 1], q[..., 2], q[..., 3], norm2)
        out = np.stack(entries, axis=-1).reshape(q.shape[:-1] + (3, 3))
    if bad is not None:
        out[bad] = np.nan
    return out


def _matrix_to_quat_block(m: np.ndarray):
    """
    Return (x, y, z, w, defect, det) for rows of 9 row-major matrix entries: Shepperd's method.

    Each candidate is 4 q_c q for one component q_c; the one with the largest
    q_c is used (never only sqrt(1 + trace)), so it is exact at 180 degrees.
    """
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = m.T
    d0 = 1.0 + m00 - m11 - m22
    d1 = 1.0 - m00 + m11 - m22
    d2 = 1.0 - m00 - m11 + m22
    d3 = 1.0 + m00 + m11 + m22
    s01, s02, s12 = m01 + m10, m02 + m20, m12 + m21
    a21, a02, a10 = m21 - m12, m02 - m20, m10 - m01
    # One-hot weights of the largest d (numpy's where/choose/argmax are slower here).
    over1 = d1 > d0
    over3 = d3 > d2
    high = np.maximum(d2, d3) > np.maximum(d0, d1)
    f3 = (high & over3).astype(np.float64)
    f2 = (high & ~over3).astype(np.float64)
    f1 = (~high & over1).astype(np.float64)
    f0 = 1.0 - f1 - f2 - f3
    x = d0 * f0 + s01 * f1 + s02 * f2 + a21 * f3
    y = s01 * f0 + d1 * f1 + s12 * f2 + a02 * f3
    z = s02 * f0 + s12 * f1 + d2 * f2 + a10 * f3
    w = a21 * f0 + a02 * f1 + a10 * f2 + d3 * f3
    scale = canonical_sign(x, y, z, w) / np.sqrt(x * x + y * y + z * z + w * w)
    defect, det = matrix_defects(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    return x * scale + 0.0, y * scale + 0.0, z * scale + 0.0, w * scale + 0.0, defect, det


def matrix_to_quat(matrix: Any, *, invalid: str = 'raise') -> np.ndarray:
    """
    Convert rotation matrices (v' = R v) to canonical unit quaternions (x, y, z, w).

    Parameters
    ----------
    matrix : array_like, shape (3, 3) or (..., 3, 3)
        Rotation matrices acting on column vectors.  A matrix is accepted
        when its columns are orthonormal and right-handed to within
        MATRIX_ORTHONORMAL_TOLERANCE (1e-6): matrices printed to 7 digits
        pass, reflections never do.
    invalid : {'raise', 'nan'}, optional
        What a matrix that is not a rotation gives: an error, or NaN.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        Unit quaternions with w >= 0 (see quat_canonical), computed by
        Shepperd's method: exact at and near 180 degrees.

    Raises
    ------
    ConversionError
        For a wrong shape, entries that are not real numbers, and (with
        invalid='raise') a matrix with a NaN or Inf entry, a reflection or a
        matrix off orthonormal.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.matrix_to_quat([[0, -1, 0], [1, 0, 0], [0, 0, 1]]).round(6))
    [0.       0.       0.707107 0.707107]

    """
    check_policy(invalid)
    m = float_array(matrix, 'rotation matrix', (3, 3))
    flat = m.reshape(-1, 9)
    rows = len(flat)
    out = np.empty((rows, 4))
    defect = np.empty(rows)
    det = np.empty(rows)
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        for start in range(0, rows, BLOCK_ROWS):
            stop = start + BLOCK_ROWS
            *quat, defect[start:stop], det[start:stop] = _matrix_to_quat_block(flat[start:stop])
            for column, values in enumerate(quat):
                out[start:stop, column] = values
    bad = matrix_check(m, defect.reshape(m.shape[:-2]), det.reshape(m.shape[:-2]), invalid)
    out = out.reshape(m.shape[:-2] + (4,))
    if bad is not None:
        out[bad] = np.nan
    return out
