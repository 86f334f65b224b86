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
Axis-angle (unit axis, angle in [0, pi]) and rotation vectors (axis * angle, Rodrigues).

Every function is named after ``rotation_vector``, as the representation is.
The older names (``quat_to_rotvec``, ``rotvec_to_quat``, ``matrix_to_rotvec``,
``rotvec_to_matrix``, ``euler_to_rotvec``, ``rotvec_to_euler``) are aliases
of the same functions, kept for one release (ROTVEC_ALIASES).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional, Union

import numpy as np

from ._inputs import (
    ARRAY,
    axis_angle_arrays,
    Backend,
    BLOCK_ROWS,
    check_policy,
    describe_axis,
    item_or_batch,
    new_array,
    new_tuple,
    one_number,
    quat_norm_check,
    rotation_vector_array,
    SCALAR,
)
from .conventions import DEFAULT_AXES
from .errors import ConversionError
from .euler import euler_to_quat, quat_to_euler
from .quaternion import (
    _quat_to_matrix_kernel,
    canonical_quat_scalar,
    canonical_sign,
    canonical_unit_quat,
    flips_to_canonical,
    matrix_to_quat,
    validated_quat_scalar,
)
from .tolerances import AXIS_MIN_NORM, SMALL_ANGLE

# The names of the rotation-vector functions before they were spelled out (one release).
ROTVEC_ALIASES_NAMES = (
    'euler_to_rotvec',
    'matrix_to_rotvec',
    'quat_to_rotvec',
    'rotvec_to_euler',
    'rotvec_to_matrix',
    'rotvec_to_quat',
)

__all__ = [
    'ROTVEC_ALIASES',
    'ROTVEC_ALIASES_NAMES',
    'AxisAngle',
    'axis_angle_to_euler',
    'axis_angle_to_matrix',
    'axis_angle_to_quat',
    'axis_angle_to_rotation_vector',
    'euler_to_axis_angle',
    'euler_to_rotation_vector',
    'matrix_to_axis_angle',
    'matrix_to_rotation_vector',
    'quat_to_axis_angle',
    'quat_to_rotation_vector',
    'rotation_vector_to_axis_angle',
    'rotation_vector_to_euler',
    'rotation_vector_to_matrix',
    'rotation_vector_to_quat',
    *ROTVEC_ALIASES_NAMES,
]

_DEG = 180.0 / math.pi
_RAD = math.pi / 180.0
# Below this norm the squares of a vector's components lose precision to underflow.
_UNDERFLOW_NORM = 1e-150


class AxisAngle(NamedTuple):
    """
    Rotations as a unit axis and an angle.

    ``axis`` is an array (3,) or (..., 3); ``angle`` is a float for one
    rotation, an array (...) for a batch, in [0, pi] (or degrees).
    """

    axis: np.ndarray
    angle: Union[float, np.ndarray]


def _half_angle_sinc(theta, m: Backend):
    """Return sin(theta/2)/theta, exact also at and near theta = 0."""
    series = 0.5 - theta * theta / 48.0
    safe = m.select(theta > SMALL_ANGLE, theta, 1.0)
    return m.select(theta > SMALL_ANGLE, m.sin(0.5 * safe) / safe, series)


def _axis_angle_scalar(
    x: float, y: float, z: float, w: float
) -> tuple[float, float, float, float]:
    """
    Return (ax, ay, az, angle) of one quaternion of any norm; the identity has axis (1, 0, 0).

    The axis is that of the canonical quaternion (see flips_to_canonical), as
    in _axis_angle_block: the vector part over its norm, which needs no
    normalized q.
    """
    norm = math.hypot(x, y, z)
    if norm == 0.0:
        return 1.0, 0.0, 0.0, 0.0
    angle = 2.0 * math.atan2(norm, abs(w))
    if w < 0.0 or (w == 0.0 and flips_to_canonical(x, y, z, w)):
        norm = -norm
    return x / norm + 0.0, y / norm + 0.0, z / norm + 0.0, angle


def _axis_angle_block(x, y, z, w):
    """Return (vx, vy, vz, |v|, angle, norm2) of component arrays; v: the canonical vector part."""
    sign = canonical_sign(x, y, z, w)
    vx, vy, vz = x * sign, y * sign, z * sign
    vnorm2 = vx * vx + vy * vy + vz * vz
    vnorm = np.sqrt(vnorm2)
    tiny = vnorm < _UNDERFLOW_NORM
    if tiny.any():  # squares underflow: take those norms without squaring
        vnorm[tiny] = np.hypot(np.hypot(vx[tiny], vy[tiny]), vz[tiny])
    angle = np.arctan2(vnorm, np.abs(w))
    angle *= 2.0
    return vx, vy, vz, vnorm, angle, vnorm2 + w * w


def _quat_blocks(
    q: np.ndarray, normalize: bool, invalid: str, width: int, fill
) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """Run ``fill(block_out, *_axis_angle_block(...))`` over quaternions (..., 4) in blocks."""
    flat = q.reshape(-1, 4)
    rows = len(flat)
    out = np.empty((rows, width))
    angle = np.empty(rows)
    norm2 = np.empty(rows)
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        for start in range(0, rows, BLOCK_ROWS):
            stop = start + BLOCK_ROWS
            block = flat[start:stop]
            vx, vy, vz, vnorm, angle[start:stop], norm2[start:stop] = _axis_angle_block(
                block[:, 0], block[:, 1], block[:, 2], block[:, 3]
            )
            fill(out[start:stop], vx, vy, vz, vnorm, angle[start:stop])
    shape = q.shape[:-1]
    bad = quat_norm_check(q, norm2.reshape(shape), normalize, invalid)
    out = out.reshape(shape + (width,))
    angle = angle.reshape(shape)
    if bad is not None:
        out[bad] = np.nan
        angle[bad] = np.nan
    return out, angle, bad


def _fill_axis(out, vx, vy, vz, vnorm, angle) -> None:
    zero = vnorm == 0.0
    inv = 1.0 / np.where(zero, 1.0, vnorm) if zero.any() else 1.0 / vnorm
    out[:, 0], out[:, 1], out[:, 2] = vx * inv + 0.0, vy * inv + 0.0, vz * inv + 0.0
    out[zero] = (1.0, 0.0, 0.0)


def _fill_rotation_vector(out, vx, vy, vz, vnorm, angle) -> None:
    zero = vnorm == 0.0
    scale = angle / np.where(zero, 1.0, vnorm) if zero.any() else angle / vnorm
    out[:, 0], out[:, 1], out[:, 2] = vx * scale + 0.0, vy * scale + 0.0, vz * scale + 0.0


def quat_to_axis_angle(
    quat: Any, degrees: bool = False, *, normalize: bool = False, invalid: str = 'raise'
) -> AxisAngle:
    """
    Convert quaternions (x, y, z, w) to a unit axis and an angle.

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w).
    degrees : bool, optional
        Return the angle in degrees instead of radians.
    normalize : bool, optional
        Accept quaternions whose norm is further than QUAT_NORM_TOLERANCE
        from 1.
    invalid : {'raise', 'nan'}, optional
        What an invalid quaternion gives: an error, or NaN axis and angle.

    Returns
    -------
    AxisAngle
        ``axis``: unit axes, an array (3,) or (..., 3).  ``angle``: in
        [0, pi] (or [0, 180] degrees), a float for one rotation, an array of
        shape (...) for a batch.  The identity gives axis (1, 0, 0); at
        exactly pi the axis is the canonical quaternion's vector part.

    Raises
    ------
    ConversionError
        As quat_canonical.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> axis, angle = rc.quat_to_axis_angle((0, 0, 0.6, 0.8), degrees=True)
    >>> axis
    array([0., 0., 1.])
    >>> round(angle, 6)
    73.739795
    >>> rc.quat_to_axis_angle([(0, 0, 0, 1), (0, 1, 0, 0)]).angle
    array([0.        , 3.14159265])

    """
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(quat, 'quaternion', 4)
    if type(item) is tuple:
        ax, ay, az, angle = _axis_angle_scalar(*validated_quat_scalar(item, normalize, invalid)[0])
        return new_tuple(AxisAngle, (new_array((ax, ay, az)), angle * _DEG if degrees else angle))
    axis, angle, _bad = _quat_blocks(item, normalize, invalid, 3, _fill_axis)
    return AxisAngle(axis, angle * _DEG if degrees else angle)


def quat_to_rotation_vector(
    quat: Any, degrees: bool = False, *, normalize: bool = False, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert quaternions (x, y, z, w) to rotation vectors (unit axis times angle).

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w).
    degrees : bool, optional
        Return the vectors' length (the angle) in degrees instead of radians.
    normalize : bool, optional
        Accept quaternions whose norm is further than QUAT_NORM_TOLERANCE
        from 1.
    invalid : {'raise', 'nan'}, optional
        What an invalid quaternion gives: an error, or a NaN vector.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        axis * angle with the angle in [0, pi]: the shortest rotation vector.

    Raises
    ------
    ConversionError
        As quat_canonical.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.quat_to_rotation_vector((0, 0, 0.7071067811865476, 0.7071067811865476)).round(6))
    [0.       0.       1.570796]

    """
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(quat, 'quaternion', 4)
    if type(item) is tuple:
        ax, ay, az, angle = _axis_angle_scalar(*validated_quat_scalar(item, normalize, invalid)[0])
        if degrees:
            angle *= _DEG
        return new_array((ax * angle, ay * angle, az * angle))
    rotation_vector, _angle, _bad = _quat_blocks(
        item, normalize, invalid, 3, _fill_rotation_vector
    )
    return rotation_vector * _DEG if degrees else rotation_vector


def _axis_angle_to_quat_kernel(ux, uy, uz, angle, m: Backend):
    """Return (x, y, z, w) of a unit axis and an angle in radians."""
    s = m.sin(0.5 * angle)
    return ux * s, uy * s, uz * s, m.cos(0.5 * angle)


def axis_angle_to_quat(
    axis: Any, angle: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert axes and angles to canonical unit quaternions (x, y, z, w).

    Parameters
    ----------
    axis : array_like, shape (3,) or (..., 3)
        Rotation axes of any non-zero length (they are normalized); a zero
        axis is accepted with a zero angle only (the identity).
    angle : float or array_like, shape (...)
        Rotation angles about the axes (right-handed); broadcast against the
        axes' leading shape.
    degrees : bool, optional
        The angles are in degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What an invalid pair gives: an error, or a NaN quaternion.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        Unit quaternions with w >= 0 (see quat_canonical).

    Raises
    ------
    ConversionError
        For wrong or mismatched shapes, entries that are not real numbers,
        and (with invalid='raise') NaN or Inf values or a zero axis with a
        non-zero angle.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.axis_angle_to_quat((0, 0, 2), 90, degrees=True).round(6))
    [0.       0.       0.707107 0.707107]

    """
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(axis, 'axis', 3)
    theta = one_number(angle, 'angle') if type(item) is tuple else None
    if theta is not None:
        if degrees:
            theta = theta * _RAD
        norm = math.hypot(*item)
        if (
            math.isfinite(norm)
            and math.isfinite(theta)
            and (norm >= AXIS_MIN_NORM or theta == 0.0)
        ):
            if norm < AXIS_MIN_NORM:
                return new_array((0.0, 0.0, 0.0, 1.0))
            ax, ay, az = (v / norm for v in item)
            x, y, z, w = _axis_angle_to_quat_kernel(ax, ay, az, theta, SCALAR)
            return new_array(canonical_quat_scalar(x, y, z, w, x * x + y * y + z * z + w * w))
        if invalid == 'raise':
            raise ConversionError(describe_axis(item, theta))
        return np.full(4, np.nan)
    a, theta, norm, bad = axis_angle_arrays(item, angle, invalid)
    if degrees:
        theta = theta * _RAD
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        usable = norm >= AXIS_MIN_NORM
        u = a / np.where(usable, norm, 1.0)[..., np.newaxis]
        u[~usable] = (1.0, 0.0, 0.0)  # a zero axis only passes validation with a zero angle
        x, y, z, w = _axis_angle_to_quat_kernel(u[..., 0], u[..., 1], u[..., 2], theta, ARRAY)
        q = np.stack((x, y, z, w), axis=-1)
        out = canonical_unit_quat(q)
    if bad is not None:
        out[bad] = np.nan
    return out


def rotation_vector_to_quat(
    rotation_vector: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert rotation vectors (axis times angle) to canonical unit quaternions (x, y, z, w).

    Parameters
    ----------
    rotation_vector : array_like, shape (3,) or (..., 3)
        Rotation vectors: the direction is the axis, the length the angle;
        any length (2 pi is the identity again).
    degrees : bool, optional
        The vectors' length is in degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What a NaN or Inf vector (or one whose norm overflows) gives: an
        error, or a NaN quaternion.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        Unit quaternions with w >= 0 (see quat_canonical); rotations of
        1e-12 rad keep full precision.

    Raises
    ------
    ConversionError
        For a wrong shape, entries that are not real numbers, and (with
        invalid='raise') NaN or Inf entries or a norm that overflows.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.rotation_vector_to_quat((0, 0, 90), degrees=True).round(6))
    [0.       0.       0.707107 0.707107]

    """
    if invalid != 'raise':
        check_policy(invalid)
    item = item_or_batch(rotation_vector, 'rotation vector', 3)
    if type(item) is tuple:
        rx, ry, rz = (v * _RAD for v in item) if degrees else item
        theta = math.sqrt(rx * rx + ry * ry + rz * rz)
        if math.isfinite(theta):
            k = _half_angle_sinc(theta, SCALAR)
            w = math.cos(0.5 * theta)
            x, y, z = rx * k, ry * k, rz * k
            return new_array(canonical_quat_scalar(x, y, z, w, x * x + y * y + z * z + w * w))
    r, theta, bad = rotation_vector_array(item, invalid)
    with np.errstate(all='ignore'):  # bad rows are masked below, not warned about
        if degrees:
            r = r * _RAD
            theta = theta * _RAD
        if bad is not None:
            r = np.where(bad[..., np.newaxis], 0.0, r)
            theta = np.where(bad, 0.0, theta)
        q = np.concatenate(
            (
                r * _half_angle_sinc(theta, ARRAY)[..., np.newaxis],
                np.cos(0.5 * theta)[..., np.newaxis],
            ),
            axis=-1,
        )
        out = canonical_unit_quat(q)
    if bad is not None:
        out[bad] = np.nan
    return out


def _unit_quat_to_matrix(q: np.ndarray) -> np.ndarray:
    entries = _quat_to_matrix_kernel(q[..., 0], q[..., 1], q[..., 2], q[..., 3], 1.0)
    return np.stack(entries, axis=-1).reshape(q.shape[:-1] + (3, 3))


def axis_angle_to_matrix(
    axis: Any, angle: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert axes and angles to rotation matrices (v' = R v).

    Parameters
    ----------
    axis, angle, degrees, invalid
        As axis_angle_to_quat.

    Returns
    -------
    numpy.ndarray of float64, shape (3, 3) or (..., 3, 3)
        Rotation matrices acting on column vectors.

    Raises
    ------
    ConversionError
        As axis_angle_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.axis_angle_to_matrix((0, 0, 1), 90, degrees=True).round(6) + 0.0)
    [[ 0. -1.  0.]
     [ 1.  0.  0.]
     [ 0.  0.  1.]]

    """
    return _unit_quat_to_matrix(axis_angle_to_quat(axis, angle, degrees, invalid=invalid))


def rotation_vector_to_matrix(
    rotation_vector: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert rotation vectors to rotation matrices (v' = R v).

    Parameters
    ----------
    rotation_vector, degrees, invalid
        As rotation_vector_to_quat.

    Returns
    -------
    numpy.ndarray of float64, shape (3, 3) or (..., 3, 3)
        Rotation matrices acting on column vectors.

    Raises
    ------
    ConversionError
        As rotation_vector_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.rotation_vector_to_matrix([(0, 0, 0), (0, 0, 1)]).shape
    (2, 3, 3)

    """
    return _unit_quat_to_matrix(rotation_vector_to_quat(rotation_vector, degrees, invalid=invalid))


def matrix_to_axis_angle(
    matrix: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> AxisAngle:
    """
    Convert rotation matrices (v' = R v) to a unit axis and an angle.

    Exact near 0 and pi: the angle comes from Shepperd's quaternion through
    atan2, never from acos of the trace.

    Parameters
    ----------
    matrix : array_like, shape (3, 3) or (..., 3, 3)
        Rotation matrices (see matrix_to_quat).
    degrees : bool, optional
        Return the angle in degrees instead of radians.
    invalid : {'raise', 'nan'}, optional
        What a matrix that is not a rotation gives: an error, or NaN.

    Returns
    -------
    AxisAngle
        As quat_to_axis_angle.

    Raises
    ------
    ConversionError
        As matrix_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> axis, angle = rc.matrix_to_axis_angle([[1, 0, 0], [0, -1, 0], [0, 0, -1]])
    >>> axis, round(angle, 6)
    (array([1., 0., 0.]), 3.141593)

    """
    return quat_to_axis_angle(matrix_to_quat(matrix, invalid=invalid), degrees, invalid='nan')


def matrix_to_rotation_vector(
    matrix: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert rotation matrices (v' = R v) to rotation vectors.

    Parameters
    ----------
    matrix, degrees, invalid
        As matrix_to_axis_angle.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        As quat_to_rotation_vector.

    Raises
    ------
    ConversionError
        As matrix_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.matrix_to_rotation_vector([[0, -1, 0], [1, 0, 0], [0, 0, 1]], degrees=True)
    array([ 0.,  0., 90.])

    """
    return quat_to_rotation_vector(matrix_to_quat(matrix, invalid=invalid), degrees, invalid='nan')


def euler_to_axis_angle(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> AxisAngle:
    """
    Convert Euler angles in the order of ``axes`` to a unit axis and an angle.

    Parameters
    ----------
    angles, axes, invalid
        As euler_to_quat.
    degrees : bool, optional
        The Euler angles, and the angle returned, are in degrees.

    Returns
    -------
    AxisAngle
        As quat_to_axis_angle.

    Raises
    ------
    ConversionError
        As euler_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> axis, angle = rc.euler_to_axis_angle((0, 0, 90), degrees=True)
    >>> axis, round(angle, 6)
    (array([0., 0., 1.]), 90.0)

    """
    return quat_to_axis_angle(
        euler_to_quat(angles, axes, degrees, invalid=invalid), degrees, invalid='nan'
    )


def axis_angle_to_euler(
    axis: Any,
    angle: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
) -> np.ndarray:
    """
    Convert axes and angles to Euler angles in the order of ``axes``.

    Parameters
    ----------
    axis, angle, invalid
        As axis_angle_to_quat.
    axes : str, optional
        The Euler convention, default 'sxyz' (see quat_to_euler).
    degrees : bool, optional
        The angle given, and the Euler angles returned, are in degrees.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        As quat_to_euler.  For the gimbal-lock flag, use
        ``quat_to_euler_with_gimbal_lock(axis_angle_to_quat(axis, angle), axes)``.

    Raises
    ------
    ConversionError
        As axis_angle_to_quat, and for an unknown axes string.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.axis_angle_to_euler((0, 0, 1), 90, degrees=True)
    array([ 0.,  0., 90.])

    """
    q = axis_angle_to_quat(axis, angle, degrees, invalid=invalid)
    return quat_to_euler(q, axes, degrees, invalid='nan')


def euler_to_rotation_vector(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert Euler angles in the order of ``axes`` to rotation vectors.

    Parameters
    ----------
    angles, axes, invalid
        As euler_to_quat.
    degrees : bool, optional
        The Euler angles, and the vectors' length, are in degrees.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        As quat_to_rotation_vector.

    Raises
    ------
    ConversionError
        As euler_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.euler_to_rotation_vector((0, 0, 90), degrees=True)
    array([ 0.,  0., 90.])

    """
    return quat_to_rotation_vector(
        euler_to_quat(angles, axes, degrees, invalid=invalid), degrees, invalid='nan'
    )


def rotation_vector_to_euler(
    rotation_vector: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
) -> np.ndarray:
    """
    Convert rotation vectors to Euler angles in the order of ``axes``.

    Parameters
    ----------
    rotation_vector, invalid
        As rotation_vector_to_quat.
    axes : str, optional
        The Euler convention, default 'sxyz' (see quat_to_euler).
    degrees : bool, optional
        The vectors' length, and the Euler angles returned, are in degrees.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        As quat_to_euler.

    Raises
    ------
    ConversionError
        As rotation_vector_to_quat, and for an unknown axes string.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.rotation_vector_to_euler((0, 0, 90), degrees=True)
    array([ 0.,  0., 90.])

    """
    q = rotation_vector_to_quat(rotation_vector, degrees, invalid=invalid)
    return quat_to_euler(q, axes, degrees, invalid='nan')


def axis_angle_to_rotation_vector(
    axis: Any, angle: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """
    Convert axes and angles to rotation vectors (unit axis times angle).

    Parameters
    ----------
    axis, angle, degrees, invalid
        As axis_angle_to_quat; ``degrees`` applies to the angles given and
        to the vectors' length returned.

    Returns
    -------
    numpy.ndarray of float64, shape (3,) or (..., 3)
        The shortest rotation vector of the same rotation: its length is the
        angle brought into [0, pi] (an angle of 270 deg about z gives 90 deg
        about -z); the identity gives (0, 0, 0).

    Raises
    ------
    ConversionError
        As axis_angle_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.axis_angle_to_rotation_vector((0, 0, 2), 90, degrees=True).round(6)
    array([ 0.,  0., 90.])

    """
    return quat_to_rotation_vector(
        axis_angle_to_quat(axis, angle, degrees, invalid=invalid), degrees, invalid='nan'
    )


def rotation_vector_to_axis_angle(
    rotation_vector: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> AxisAngle:
    """
    Convert rotation vectors (axis times angle) to a unit axis and an angle.

    Parameters
    ----------
    rotation_vector, degrees, invalid
        As rotation_vector_to_quat; ``degrees`` applies to the vectors'
        length given and to the angles returned.

    Returns
    -------
    AxisAngle
        As quat_to_axis_angle: the angle in [0, pi] (or [0, 180] degrees), so
        a vector longer than pi gives the same rotation about the opposite
        axis; the zero vector gives axis (1, 0, 0) and angle 0.

    Raises
    ------
    ConversionError
        As rotation_vector_to_quat.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.rotation_vector_to_axis_angle((0, 0, 270), degrees=True).axis
    array([ 0.,  0., -1.])

    """
    return quat_to_axis_angle(
        rotation_vector_to_quat(rotation_vector, degrees, invalid=invalid), degrees, invalid='nan'
    )


# The older names, kept for one release (see the module's docstring).
euler_to_rotvec = euler_to_rotation_vector
matrix_to_rotvec = matrix_to_rotation_vector
quat_to_rotvec = quat_to_rotation_vector
rotvec_to_euler = rotation_vector_to_euler
rotvec_to_matrix = rotation_vector_to_matrix
rotvec_to_quat = rotation_vector_to_quat
ROTVEC_ALIASES = {name: globals()[name] for name in ROTVEC_ALIASES_NAMES}
