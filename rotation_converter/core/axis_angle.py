"""Axis-angle (unit axis, angle in [0, pi]) and rotation vectors (axis * angle, Rodrigues)."""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from ._inputs import (
    ARRAY,
    BLOCK_ROWS,
    FAST_FLOAT_TYPES,
    SCALAR,
    Backend,
    axis_angle_arrays,
    check_policy,
    describe_axis,
    float_array,
    quat_norm_check,
    rotvec_array,
    scalar_components,
)
from .conventions import DEFAULT_AXES
from .errors import ConversionError
from .euler import EulerResult, euler_to_quat, quat_to_euler
from .quaternion import (
    _quat_to_matrix_kernel,
    canonical_unit_quat,
    canonical_quat_scalar,
    canonical_sign,
    matrix_to_quat,
    validated_quat_scalar,
)
from .tolerances import AXIS_MIN_NORM, SMALL_ANGLE

_DEG = 180.0 / math.pi
_RAD = math.pi / 180.0
AxisAngle = tuple  # (axis (..., 3), angle (...))
# Below this norm the squares of a vector's components lose precision to underflow.
_UNDERFLOW_NORM = 1e-150


def _half_angle_sinc(theta, m: Backend):
    """sin(theta/2)/theta, exact also at and near theta = 0."""
    series = 0.5 - theta * theta / 48.0
    safe = m.select(theta > SMALL_ANGLE, theta, 1.0)
    return m.select(theta > SMALL_ANGLE, m.sin(0.5 * safe) / safe, series)


def _unit_quat_to_axis_angle_scalar(
    x: float, y: float, z: float, w: float
) -> tuple[float, float, float, float]:
    """(ax, ay, az, angle) of a canonical unit quaternion; the identity has axis (1, 0, 0)."""
    norm = math.hypot(x, y, z)
    if norm == 0.0:
        return 1.0, 0.0, 0.0, 0.0
    return x / norm, y / norm, z / norm, 2.0 * math.atan2(norm, w)


def _axis_angle_block(x, y, z, w):
    """(vx, vy, vz, |v|, angle, norm2) of 1-D component arrays: v is the vector part of the canonical q."""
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
    quat: Any, normalize: bool, invalid: str, width: int, fill
) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """Run ``fill(block_out, *_axis_angle_block(...))`` over quaternions in blocks: (out, angle, bad)."""
    q = float_array(quat, 'quaternion', (4,))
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


def _fill_rotvec(out, vx, vy, vz, vnorm, angle) -> None:
    zero = vnorm == 0.0
    scale = angle / np.where(zero, 1.0, vnorm) if zero.any() else angle / vnorm
    out[:, 0], out[:, 1], out[:, 2] = vx * scale + 0.0, vy * scale + 0.0, vz * scale + 0.0


def quat_to_axis_angle(
    quat: Any, degrees: bool = False, *, normalize: bool = False, invalid: str = 'raise'
) -> AxisAngle:
    """(axis (..., 3), angle (...)) of quaternions (x, y, z, w): unit axis, angle in [0, pi] (or degrees).

    The identity gives axis (1, 0, 0); at exactly pi the axis is the canonical quaternion's vector part.
    """
    check_policy(invalid)
    fast = scalar_components(quat, 4)
    if fast is not None:
        q, norm2 = validated_quat_scalar(fast, normalize, invalid)
        ax, ay, az, angle = _unit_quat_to_axis_angle_scalar(*canonical_quat_scalar(*q, norm2))
        return np.array((ax, ay, az)), angle * _DEG if degrees else angle
    axis, angle, _bad = _quat_blocks(quat, normalize, invalid, 3, _fill_axis)
    return axis, angle * _DEG if degrees else angle


def quat_to_rotvec(
    quat: Any, degrees: bool = False, *, normalize: bool = False, invalid: str = 'raise'
) -> np.ndarray:
    """Rotation vectors (..., 3) = unit axis * angle (angle in [0, pi]) of quaternions (x, y, z, w)."""
    check_policy(invalid)
    fast = scalar_components(quat, 4)
    if fast is not None:
        axis, angle = quat_to_axis_angle(fast, degrees, normalize=normalize, invalid=invalid)
        return axis * angle
    rotvec, _angle, _bad = _quat_blocks(quat, normalize, invalid, 3, _fill_rotvec)
    return rotvec * _DEG if degrees else rotvec


def _axis_angle_to_quat_kernel(ux, uy, uz, angle, m: Backend):
    """(x, y, z, w) of a unit axis and an angle in radians."""
    s = m.sin(0.5 * angle)
    return ux * s, uy * s, uz * s, m.cos(0.5 * angle)


def axis_angle_to_quat(
    axis: Any, angle: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """Canonical unit quaternions (..., 4) (x, y, z, w) from axes (..., 3) (any non-zero length) and angles (...)."""
    check_policy(invalid)
    fast = scalar_components(axis, 3)
    if fast is not None and type(angle) in FAST_FLOAT_TYPES:
        theta = angle * _RAD if degrees else angle
        norm = math.hypot(*fast)
        if (
            math.isfinite(norm)
            and math.isfinite(theta)
            and (norm >= AXIS_MIN_NORM or theta == 0.0)
        ):
            if norm < AXIS_MIN_NORM:
                return np.array((0.0, 0.0, 0.0, 1.0))
            ax, ay, az = (v / norm for v in fast)
            x, y, z, w = _axis_angle_to_quat_kernel(ax, ay, az, theta, SCALAR)
            return np.array(canonical_quat_scalar(x, y, z, w, x * x + y * y + z * z + w * w))
        if invalid == 'raise':
            raise ConversionError(describe_axis(fast, theta))
        return np.full(4, np.nan)
    a, theta, norm, bad = axis_angle_arrays(axis, angle, invalid)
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


def rotvec_to_quat(rotvec: Any, degrees: bool = False, *, invalid: str = 'raise') -> np.ndarray:
    """Canonical unit quaternions (..., 4) (x, y, z, w) from rotation vectors (..., 3) (axis * angle)."""
    check_policy(invalid)
    fast = scalar_components(rotvec, 3)
    if fast is not None:
        rx, ry, rz = (v * _RAD for v in fast) if degrees else fast
        theta = math.sqrt(rx * rx + ry * ry + rz * rz)
        if math.isfinite(theta):
            k = _half_angle_sinc(theta, SCALAR)
            w = math.cos(0.5 * theta)
            x, y, z = rx * k, ry * k, rz * k
            return np.array(canonical_quat_scalar(x, y, z, w, x * x + y * y + z * z + w * w))
    r, theta, bad = rotvec_array(rotvec, invalid)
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


def axis_angle_to_matrix(
    axis: Any, angle: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """Rotation matrices (..., 3, 3) from axes (..., 3) and angles (...)."""
    return _unit_quat_to_matrix(axis_angle_to_quat(axis, angle, degrees, invalid=invalid))


def rotvec_to_matrix(rotvec: Any, degrees: bool = False, *, invalid: str = 'raise') -> np.ndarray:
    """Rotation matrices (..., 3, 3) from rotation vectors (..., 3)."""
    return _unit_quat_to_matrix(rotvec_to_quat(rotvec, degrees, invalid=invalid))


def _unit_quat_to_matrix(q: np.ndarray) -> np.ndarray:
    entries = _quat_to_matrix_kernel(q[..., 0], q[..., 1], q[..., 2], q[..., 3], 1.0)
    return np.stack(entries, axis=-1).reshape(q.shape[:-1] + (3, 3))


def matrix_to_axis_angle(
    matrix: Any, degrees: bool = False, *, invalid: str = 'raise'
) -> AxisAngle:
    """(axis, angle) of rotation matrices; exact near 0 and pi (through Shepperd's quaternion and atan2)."""
    return quat_to_axis_angle(matrix_to_quat(matrix, invalid=invalid), degrees, invalid='nan')


def matrix_to_rotvec(matrix: Any, degrees: bool = False, *, invalid: str = 'raise') -> np.ndarray:
    """Rotation vectors (..., 3) of rotation matrices (..., 3, 3)."""
    return quat_to_rotvec(matrix_to_quat(matrix, invalid=invalid), degrees, invalid='nan')


def euler_to_axis_angle(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> AxisAngle:
    """(axis, angle) from Euler angles (..., 3) in the order of ``axes``; ``degrees`` applies to both."""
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
    return_gimbal_lock: bool = False,
) -> EulerResult:
    """Euler angles (..., 3) in the order of ``axes`` from axes and angles; ``degrees`` applies to both."""
    q = axis_angle_to_quat(axis, angle, degrees, invalid=invalid)
    return quat_to_euler(q, axes, degrees, invalid='nan', return_gimbal_lock=return_gimbal_lock)


def euler_to_rotvec(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """Rotation vectors (..., 3) from Euler angles (..., 3); ``degrees`` applies to both."""
    return quat_to_rotvec(
        euler_to_quat(angles, axes, degrees, invalid=invalid), degrees, invalid='nan'
    )


def rotvec_to_euler(
    rotvec: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
    return_gimbal_lock: bool = False,
) -> EulerResult:
    """Euler angles (..., 3) in the order of ``axes`` from rotation vectors (..., 3); ``degrees`` applies to both."""
    q = rotvec_to_quat(rotvec, degrees, invalid=invalid)
    return quat_to_euler(q, axes, degrees, invalid='nan', return_gimbal_lock=return_gimbal_lock)
