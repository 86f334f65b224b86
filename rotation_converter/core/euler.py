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
Euler angles in all 24 conventions, through one code path for every axes string.

Angles are given in the order of the axes string; radians unless degrees=True.
quat -> Euler is the direct method of Bernardes and Viollet (PLOS ONE, 2022):
the middle angle comes from atan2 of two norms, so it is exact near the
singularity instead of an ill-conditioned asin/acos.
"""

from __future__ import annotations

import math
from math import atan2, hypot
from typing import Any, NamedTuple, Union

import numpy as np

from ._inputs import (
    ARRAY,
    Backend,
    BLOCK_ROWS,
    check_policy,
    describe_quat,
    FAST_FLOAT_TYPES,
    finite_array,
    float_array,
    item_or_batch,
    new_array,
    new_tuple,
    quat_is_valid,
    quat_norm_check,
    SCALAR,
)
from .conventions import CONVENTION_LOOKUP, DEFAULT_AXES, euler_convention, EulerConvention
from .errors import ConversionError
from .quaternion import (
    _quat_to_matrix_kernel,
    canonical_quat_scalar,
    canonical_unit_quat,
    matrix_to_quat,
)
from .tolerances import GIMBAL_LOCK_TOLERANCE, HALF_PI, PI, QUAT_NORM2_HIGH, QUAT_NORM2_LOW

__all__ = [
    'EulerWithGimbalLock',
    'euler_to_euler',
    'euler_to_matrix',
    'euler_to_quat',
    'gimbal_lock',
    'matrix_to_euler',
    'quat_to_euler',
    'quat_to_euler_with_gimbal_lock',
]

_DEG = 180.0 / math.pi
_RAD = math.pi / 180.0
_LOCK_HIGH = PI - GIMBAL_LOCK_TOLERANCE


class EulerWithGimbalLock(NamedTuple):
    """
    Euler angles and where they are at gimbal lock.

    ``angles`` is an array (3,) or (..., 3) in the order of the axes string;
    ``gimbal_lock`` is a bool for one rotation, a bool array (...) for a
    batch: True where the third angle was set to 0.
    """

    angles: np.ndarray
    gimbal_lock: Union[bool, np.ndarray]


def _abcd(x, y, z, w, conv: EulerConvention):
    """Return the four terms of the direct method; arithmetic only, for floats and arrays."""
    q = (x, y, z)
    s = conv.parity
    qi, qj, qk = q[conv.i], q[conv.j], q[conv.k]
    if conv.proper:
        return w, qi, qj, s * qk
    return w - qj, qi + s * qk, qj + w, s * qk - qi


def _third_sign(conv: EulerConvention) -> int:
    return 1 if conv.proper else conv.parity


def _locked_angles(a, b, c, d, at_zero, conv: EulerConvention, atan2):
    """
    Return (first, third) at gimbal lock: the angle that ends up third in the axes string is 0.

    At middle = 0 only first + third = 2 atan2(b, a) is defined; at middle = pi
    only third - first = 2 atan2(d, c).  ``+ 0.0`` keeps atan2 in (-pi, pi].
    """
    sign = _third_sign(conv)
    if conv.intrinsic:  # the extrinsic first angle becomes the third: it is the one set to 0
        y = (2.0 * a * b) * at_zero + (2.0 * c * d) * (1 - at_zero)
        x = (a * a - b * b) * at_zero + (c * c - d * d) * (1 - at_zero)
        return 0.0 * a + 0.0, atan2(sign * y + 0.0, x)
    y = (2.0 * a * b) * at_zero - (2.0 * c * d) * (1 - at_zero)
    x = (a * a - b * b) * at_zero + (c * c - d * d) * (1 - at_zero)
    return atan2(y + 0.0, x), 0.0 * a + 0.0


def _quat_to_euler_block(x, y, z, w, conv: EulerConvention):
    """Return ((first, second, third), locked, norm2) in radians for 1-D component arrays."""
    a, b, c, d = _abcd(x, y, z, w, conv)
    # In-place arithmetic on fresh temporaries: this is the batch hot path.
    ab2 = a * a
    ab2 += b * b
    cd2 = c * c
    cd2 += d * d
    middle = np.arctan2(np.sqrt(cd2), np.sqrt(ab2))
    middle *= 2.0
    ac, bd, bc, ad = a * c, b * d, b * c, a * d
    y_first = bc - ad
    y_first += 0.0
    first = np.arctan2(y_first, ac + bd)
    bc += ad
    if _third_sign(conv) != 1:
        np.negative(bc, out=bc)
    bc += 0.0
    ac -= bd
    third = np.arctan2(bc, ac)
    locked = middle < GIMBAL_LOCK_TOLERANCE
    locked |= middle > _LOCK_HIGH
    if locked.any():
        at = np.flatnonzero(locked)
        first[at], third[at] = _locked_angles(
            a[at], b[at], c[at], d[at], middle[at] < GIMBAL_LOCK_TOLERANCE, conv, np.arctan2
        )
    for angle in (first, third):  # see the single-item path of _quat_to_euler: (-pi, pi]
        np.copyto(angle, PI, where=(angle <= -PI) | (angle > PI))
    np.minimum(middle, PI, out=middle)
    norm2 = ab2
    norm2 += cd2
    if not conv.proper:
        middle -= HALF_PI
        norm2 *= 0.5
    angles = (third, middle, first) if conv.intrinsic else (first, middle, third)
    return angles, locked, norm2


def _euler_to_quat_kernel(a1, a2, a3, conv: EulerConvention, m: Backend):
    """Return (x, y, z, w), not normalized, of Euler angles in radians in conv's order."""
    if conv.intrinsic:
        a1, a3 = a3, a1
    ca, sa = m.cos(0.5 * a1), m.sin(0.5 * a1)
    cb, sb = m.cos(0.5 * a2), m.sin(0.5 * a2)
    cc, sc = m.cos(0.5 * a3), m.sin(0.5 * a3)
    s = conv.parity
    if conv.proper:
        cos_sum, sin_sum = cc * ca - sc * sa, cc * sa + sc * ca
        cos_diff, sin_diff = cc * ca + sc * sa, sc * ca - cc * sa
        w, qi, qj, qk = cb * cos_sum, cb * sin_sum, sb * cos_diff, s * sb * sin_diff
    else:
        cacb, sasb, casb, sacb = ca * cb, sa * sb, ca * sb, sa * cb
        w = cc * cacb + s * sc * sasb
        qi = cc * sacb - s * sc * casb
        qj = cc * casb + s * sc * sacb
        qk = sc * cacb - s * cc * sasb
    q = [0.0, 0.0, 0.0]
    q[conv.i], q[conv.j], q[conv.k] = qi, qj, qk
    return q[0], q[1], q[2], w


def _quat_to_euler(quat: Any, axes: str, degrees: bool, normalize: bool, invalid: str) -> tuple:
    """Return (angles, gimbal_lock) for quat_to_euler and quat_to_euler_with_gimbal_lock."""
    try:
        conv = CONVENTION_LOOKUP[axes]
    except (KeyError, TypeError):
        conv = euler_convention(axes)  # raises, naming the valid strings
    if invalid != 'raise':
        check_policy(invalid)
    kind = type(quat)
    if ((kind is tuple or kind is list) and len(quat) == 4) or (
        kind is np.ndarray and quat.shape == (4,) and quat.dtype.kind == 'f'
    ):
        x, y, z, w = quat.tolist() if kind is np.ndarray else quat
        fast = FAST_FLOAT_TYPES
        # Python floats (the node's case) short-circuit; other spellings are converted below.
        if (
            type(x) is float and type(y) is float and type(z) is float and type(w) is float
        ) or (
            type(x) in fast and type(y) in fast and type(z) in fast and type(w) in fast
        ):
            # The single-item kernel, inline (a call costs ~10% here): the node's per-message path.
            norm2 = x * x + y * y + z * z + w * w
            if not QUAT_NORM2_LOW <= norm2 <= QUAT_NORM2_HIGH and not quat_is_valid(
                norm2, normalize
            ):
                if invalid == 'raise':
                    raise ConversionError(describe_quat((x, y, z, w), normalize))
                return np.full(3, np.nan), False
            _name, _axes, i, j, k, sign, proper, intrinsic = conv
            q = (x, y, z)
            qi, qj, qk = q[i], q[j], q[k]
            if proper:  # as _abcd
                a, b, c, d = w, qi, qj, sign * qk
            else:
                a, b, c, d = w - qj, qi + sign * qk, qj + w, sign * qk - qi
            middle = 2.0 * atan2(hypot(c, d), hypot(a, b))
            locked = not GIMBAL_LOCK_TOLERANCE <= middle <= _LOCK_HIGH
            if locked:
                first, third = _locked_angles(
                    a, b, c, d, middle < GIMBAL_LOCK_TOLERANCE, conv, atan2
                )
            else:
                ac, bd, bc, ad = a * c, b * d, b * c, a * d
                first = atan2(bc - ad + 0.0, ac + bd)
                third = atan2((bc + ad if proper or sign == 1 else -(bc + ad)) + 0.0, ac - bd)
            # atan2 of a tiny negative sine and a negative cosine rounds to -pi (or, in some
            # libms, an ulp beyond +-pi): the canonical range is (-pi, pi].
            if not -PI < first <= PI:
                first = PI
            if not -PI < third <= PI:
                third = PI
            if middle > PI:
                middle = PI
            if not proper:
                middle -= HALF_PI
            if intrinsic:
                first, third = third, first
            if degrees:
                first, middle, third = first * _DEG, middle * _DEG, third * _DEG
            return new_array((first, middle, third)), locked
    q = float_array(quat, 'quaternion', (4,))
    if q.ndim == 1:  # one item written with ints or other numpy scalars: the same path as floats
        return _quat_to_euler(tuple(q.tolist()), conv.name, degrees, normalize, invalid)
    flat = q.reshape(-1, 4)
    rows = len(flat)
    out = np.empty((rows, 3))
    locked = np.empty(rows, dtype=bool)
    norm2 = np.empty(rows)
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        for start in range(0, rows, BLOCK_ROWS):
            stop = start + BLOCK_ROWS
            block = flat[start:stop]
            angles, locked[start:stop], norm2[start:stop] = _quat_to_euler_block(
                block[:, 0], block[:, 1], block[:, 2], block[:, 3], conv
            )
            for column, values in enumerate(angles):
                out[start:stop, column] = values
    bad = quat_norm_check(q, norm2.reshape(q.shape[:-1]), normalize, invalid)
    if degrees:
        out *= _DEG
    out = out.reshape(q.shape[:-1] + (3,))
    locked = locked.reshape(q.shape[:-1])
    if bad is not None:
        out[bad] = np.nan
        locked &= ~bad
    return out, locked


def quat_to_euler(
    quat: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    normalize: bool = False,
    invalid: str = 'raise',
) -> np.ndarray:
    """
    Convert quaternions (x, y, z, w) to Euler angles in the order of ``axes``.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w), the order of
        geometry_msgs/Quaternion; q and -q give the same angles.
    axes : str, optional
        One of the 24 axes strings (see docs/conventions.md), a scipy
        spelling ('xyz' extrinsic, 'XYZ' intrinsic) or 'rpy'.  Default
        'sxyz': roll, pitch, yaw about the fixed x, y, z axes.
    degrees : bool, optional
        Return degrees instead of radians.
    normalize : bool, optional
        Accept quaternions whose norm is further than QUAT_NORM_TOLERANCE
        from 1 (they are normalized; those within it always are).
    invalid : {'raise', 'nan'}, optional
        'raise' (default) raises for any invalid quaternion; 'nan' returns
        NaN angles for the invalid rows and converts the others.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        The angles (a1, a2, a3) in the order of ``axes``.  First and third
        angle in (-pi, pi]; the middle one in [-pi/2, pi/2] (Tait-Bryan) or
        [0, pi] (proper Euler).  At gimbal lock the third angle is 0.

    Raises
    ------
    ConversionError
        For an unknown axes string, a wrong shape, entries that are not real
        numbers, and (with invalid='raise') a quaternion that is zero, NaN,
        Inf or too far from unit norm.  The message names the value.

    See Also
    --------
    quat_to_euler_with_gimbal_lock : the same angles and the gimbal-lock flag.
    euler_to_quat : the inverse.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.quat_to_euler((0.0, 0.0, 0.7071067811865476, 0.7071067811865476), degrees=True)
    array([ 0.,  0., 90.])
    >>> rc.quat_to_euler([[0, 0, 0, 1], [1, 0, 0, 0]])
    array([[0.        , 0.        , 0.        ],
           [3.14159265, 0.        , 0.        ]])
    >>> rc.quat_to_euler([(0, 0, 0, 1), (0, 0, 0, 0)], invalid='nan')
    array([[ 0.,  0.,  0.],
           [nan, nan, nan]])

    """
    return _quat_to_euler(quat, axes, degrees, normalize, invalid)[0]


def quat_to_euler_with_gimbal_lock(
    quat: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    normalize: bool = False,
    invalid: str = 'raise',
) -> EulerWithGimbalLock:
    """
    Convert quaternions (x, y, z, w) to Euler angles and tell where they are at gimbal lock.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w).
    axes : str, optional
        The Euler convention, default 'sxyz' (see quat_to_euler).
    degrees : bool, optional
        Return degrees instead of radians.
    normalize : bool, optional
        Accept quaternions far from unit norm (see quat_to_euler).
    invalid : {'raise', 'nan'}, optional
        What an invalid quaternion gives: an error, or NaN angles (and
        gimbal_lock False).

    Returns
    -------
    EulerWithGimbalLock
        ``angles``: as quat_to_euler returns them.  ``gimbal_lock``: a bool
        for one rotation, a bool array of shape (...) for a batch; True where
        the middle angle is within GIMBAL_LOCK_TOLERANCE (1e-13 rad) of its
        singular value, so that the third angle was set to 0.

    Raises
    ------
    ConversionError
        As quat_to_euler.

    Examples
    --------
    >>> import math
    >>> import rotation_converter.core as rc
    >>> pitch_up = rc.euler_to_quat((0.1, math.pi / 2, 0.3))
    >>> angles, locked = rc.quat_to_euler_with_gimbal_lock(pitch_up)
    >>> locked
    True
    >>> print(angles.round(6))
    [-0.2       1.570796  0.      ]
    >>> rc.quat_to_euler_with_gimbal_lock([[0, 0, 0, 1], [0, 0.6, 0, 0.8]]).gimbal_lock
    array([False, False])

    """
    return new_tuple(EulerWithGimbalLock, _quat_to_euler(quat, axes, degrees, normalize, invalid))


def euler_to_quat(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert Euler angles in the order of ``axes`` to canonical unit quaternions (x, y, z, w).

    Parameters
    ----------
    angles : array_like, shape (3,) or (..., 3)
        The angles (a1, a2, a3) in the order of the axes string; any real
        values (they need not be in the canonical ranges).
    axes : str, optional
        The Euler convention, default 'sxyz' (see quat_to_euler).
    degrees : bool, optional
        The angles are in degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What a NaN or Inf angle gives: an error, or a NaN quaternion.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        Unit quaternions (x, y, z, w) with w >= 0 (canonical sign, see
        quat_canonical).

    Raises
    ------
    ConversionError
        For an unknown axes string, a wrong shape, entries that are not real
        numbers, and (with invalid='raise') NaN or Inf angles.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.euler_to_quat((0, 0, 90), degrees=True).round(6))
    [0.       0.       0.707107 0.707107]
    >>> rc.euler_to_quat([(0, 0, 0), (0, 0, 0)]).shape
    (2, 4)

    """
    try:
        conv = CONVENTION_LOOKUP[axes]
    except (KeyError, TypeError):
        conv = euler_convention(axes)  # raises, naming the valid strings
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(angles, 'Euler angles', 3)
    if type(item) is tuple and all(map(math.isfinite, item)):
        a1, a2, a3 = item
        if degrees:
            a1, a2, a3 = a1 * _RAD, a2 * _RAD, a3 * _RAD
        x, y, z, w = _euler_to_quat_kernel(a1, a2, a3, conv, SCALAR)
        return new_array(canonical_quat_scalar(x, y, z, w, x * x + y * y + z * z + w * w))
    e, bad = finite_array(item, 'Euler angles', (3,), invalid)
    if degrees:
        e = e * _RAD
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        x, y, z, w = _euler_to_quat_kernel(e[..., 0], e[..., 1], e[..., 2], conv, ARRAY)
        q = np.stack((x, y, z, w), axis=-1)
        out = canonical_unit_quat(q)
    if bad is not None:
        out[bad] = np.nan
    return out


def euler_to_matrix(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert Euler angles in the order of ``axes`` to rotation matrices.

    Parameters
    ----------
    angles : array_like, shape (3,) or (..., 3)
        The angles in the order of the axes string.
    axes : str, optional
        The Euler convention, default 'sxyz': R = Rz(yaw) Ry(pitch) Rx(roll).
    degrees : bool, optional
        The angles are in degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What a NaN or Inf angle gives: an error, or a NaN matrix.

    Returns
    -------
    numpy.ndarray of float64, shape (3, 3) or (..., 3, 3)
        Rotation matrices acting on column vectors (v' = R v).

    Raises
    ------
    ConversionError
        As euler_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.euler_to_matrix((0, 0, 90), degrees=True).round(6) + 0.0)
    [[ 0. -1.  0.]
     [ 1.  0.  0.]
     [ 0.  0.  1.]]

    """
    q = euler_to_quat(angles, axes, degrees, invalid=invalid)
    entries = _quat_to_matrix_kernel(q[..., 0], q[..., 1], q[..., 2], q[..., 3], 1.0)
    return np.stack(entries, axis=-1).reshape(q.shape[:-1] + (3, 3))


def matrix_to_euler(
    matrix: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
) -> np.ndarray:
    """
    Convert rotation matrices (v' = R v) to Euler angles in the order of ``axes``.

    Parameters
    ----------
    matrix : array_like, shape (3, 3) or (..., 3, 3)
        Rotation matrices (see matrix_to_quat for what counts as one).
    axes : str, optional
        The Euler convention, default 'sxyz' (see quat_to_euler).
    degrees : bool, optional
        Return degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What a matrix that is not a rotation gives: an error, or NaN angles.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        As quat_to_euler.  For the gimbal-lock flag, use
        ``quat_to_euler_with_gimbal_lock(matrix_to_quat(matrix), axes)``.

    Raises
    ------
    ConversionError
        As matrix_to_quat, and for an unknown axes string.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.matrix_to_euler([[0, -1, 0], [1, 0, 0], [0, 0, 1]], degrees=True)
    array([ 0.,  0., 90.])

    """
    q = matrix_to_quat(matrix, invalid=invalid)
    return quat_to_euler(q, axes, degrees, invalid='nan')


def euler_to_euler(
    angles: Any,
    from_axes: str,
    to_axes: str,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
) -> np.ndarray:
    """
    Re-express Euler angles given in ``from_axes`` in ``to_axes``.

    Parameters
    ----------
    angles : array_like, shape (3,) or (..., 3)
        The angles in the order of ``from_axes``.
    from_axes, to_axes : str
        The two Euler conventions (see quat_to_euler).
    degrees : bool, optional
        Angles in and out are in degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What a NaN or Inf angle gives: an error, or NaN angles.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        The same rotations as angles in the order of ``to_axes``, in the
        canonical ranges.

    Raises
    ------
    ConversionError
        As euler_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.euler_to_euler((10, 20, 30), 'sxyz', 'rzyx', degrees=True).round(6))
    [30. 20. 10.]

    """
    q = euler_to_quat(angles, from_axes, degrees, invalid=invalid)
    return quat_to_euler(q, to_axes, degrees, invalid='nan')


def gimbal_lock(
    quat: Any, axes: str = DEFAULT_AXES, *, normalize: bool = False
) -> Union[bool, np.ndarray]:
    """
    Tell whether each rotation (x, y, z, w) is at gimbal lock for ``axes``.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w).
    axes : str, optional
        The Euler convention, default 'sxyz'.
    normalize : bool, optional
        Accept quaternions far from unit norm (see quat_to_euler).

    Returns
    -------
    bool or numpy.ndarray of bool, shape (...)
        A bool for one rotation, an array for a batch: True where the middle
        angle is within GIMBAL_LOCK_TOLERANCE of its singular value.

    Raises
    ------
    ConversionError
        As quat_to_euler with invalid='raise'.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.gimbal_lock(rc.euler_to_quat((0, 90, 0), degrees=True))
    True
    >>> rc.gimbal_lock(rc.euler_to_quat((0, 90, 0), degrees=True), 'szyz')
    False

    """
    return _quat_to_euler(quat, axes, False, normalize, 'raise')[1]
