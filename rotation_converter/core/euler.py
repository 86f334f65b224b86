"""Euler angles in all 24 conventions, through one code path for every axes string.

Angles are given in the order of the axes string; radians unless degrees=True.
quat -> Euler is the direct method of Bernardes and Viollet (PLOS ONE, 2022):
the middle angle comes from atan2 of two norms, so it is exact near the
singularity instead of an ill-conditioned asin/acos.
"""

from __future__ import annotations

import math
from typing import Any, Union

import numpy as np

from math import atan2, hypot

from ._inputs import (
    ARRAY,
    all_floats,
    BLOCK_ROWS,
    SCALAR,
    Backend,
    check_policy,
    describe_quat,
    finite_array,
    float_array,
    quat_is_valid,
    quat_norm_check,
    scalar_components,
)
from .conventions import CONVENTION_LOOKUP, DEFAULT_AXES, EulerConvention, euler_convention
from .errors import ConversionError
from .quaternion import (
    _quat_to_matrix_kernel,
    canonical_unit_quat,
    canonical_quat_scalar,
    matrix_to_quat,
)
from .tolerances import GIMBAL_LOCK_TOLERANCE, HALF_PI, PI, QUAT_NORM2_HIGH, QUAT_NORM2_LOW

_DEG = 180.0 / math.pi
_RAD = math.pi / 180.0
_LOCK_HIGH = PI - GIMBAL_LOCK_TOLERANCE
_NAN = float('nan')

EulerResult = Union[np.ndarray, tuple]


def _abcd(x, y, z, w, conv: EulerConvention):
    """The four terms of the direct method; arithmetic only, so for floats and arrays alike."""
    q = (x, y, z)
    s = conv.parity
    qi, qj, qk = q[conv.i], q[conv.j], q[conv.k]
    if conv.proper:
        return w, qi, qj, s * qk
    return w - qj, qi + s * qk, qj + w, s * qk - qi


def _third_sign(conv: EulerConvention) -> int:
    return 1 if conv.proper else conv.parity


def _locked_angles(a, b, c, d, at_zero, conv: EulerConvention, atan2):
    """(first, third) at gimbal lock: the angle that ends up third in the axes string is 0.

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
    """((first, second, third), locked, norm2) in radians for 1-D arrays of components."""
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
    for angle in (first, third):  # see quat_to_euler's single-item path: into (-pi, pi]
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
    """Unnormalized-free (x, y, z, w) of Euler angles in radians, in the order of conv's axes string."""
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


def quat_to_euler(
    quat: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    normalize: bool = False,
    invalid: str = 'raise',
    return_gimbal_lock: bool = False,
) -> EulerResult:
    """Euler angles (..., 3) in the order of ``axes`` (default sxyz: roll, pitch, yaw) from (x, y, z, w).

    Ranges: first and third angle in (-pi, pi]; middle in [-pi/2, pi/2]
    (Tait-Bryan) or [0, pi] (proper Euler).  At gimbal lock the third angle
    is 0; with ``return_gimbal_lock=True`` the result is (angles, locked).
    """
    conv = CONVENTION_LOOKUP.get(axes) if type(axes) is str else None
    if conv is None:
        conv = euler_convention(
            axes
        )  # aliases are in the lookup too: this raises, naming the valid strings
    if invalid != 'raise':
        check_policy(invalid)
    kind = type(quat)
    if ((kind is tuple or kind is list) and len(quat) == 4) or (
        kind is np.ndarray and quat.shape == (4,) and quat.dtype.kind == 'f'
    ):
        x, y, z, w = quat.tolist() if kind is np.ndarray else quat
        # Python floats (the node's case) short-circuit; other types take the array path, exactly.
        if (
            type(x) is float and type(y) is float and type(z) is float and type(w) is float
        ) or all_floats(x, y, z, w):
            # The single-item kernel, inline (a call costs ~10% here): the node's per-message path.
            norm2 = x * x + y * y + z * z + w * w
            if not QUAT_NORM2_LOW <= norm2 <= QUAT_NORM2_HIGH and not quat_is_valid(
                norm2, normalize
            ):
                if invalid == 'raise':
                    raise ConversionError(describe_quat((x, y, z, w), normalize))
                angles = np.full(3, np.nan)
                return (angles, False) if return_gimbal_lock else angles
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
            angles = np.array((first, middle, third))
            return (angles, locked) if return_gimbal_lock else angles
    q = float_array(quat, 'quaternion', (4,))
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
    if not return_gimbal_lock:
        return out
    return out, (bool(locked) if locked.ndim == 0 else locked)


def euler_to_quat(
    angles: Any, axes: str = DEFAULT_AXES, degrees: bool = False, *, invalid: str = 'raise'
) -> np.ndarray:
    """Canonical unit quaternions (..., 4) (x, y, z, w) from Euler angles (..., 3) in the order of ``axes``."""
    conv = euler_convention(axes)
    check_policy(invalid)
    fast = scalar_components(angles, 3)
    if fast is not None and all(map(math.isfinite, fast)):
        a1, a2, a3 = fast
        if degrees:
            a1, a2, a3 = a1 * _RAD, a2 * _RAD, a3 * _RAD
        x, y, z, w = _euler_to_quat_kernel(a1, a2, a3, conv, SCALAR)
        return np.array(canonical_quat_scalar(x, y, z, w, x * x + y * y + z * z + w * w))
    e, bad = finite_array(angles, 'Euler angles', (3,), invalid)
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
    """Rotation matrices (..., 3, 3) from Euler angles (..., 3); sxyz gives R = Rz(yaw) Ry(pitch) Rx(roll)."""
    q = euler_to_quat(angles, axes, degrees, invalid=invalid)
    entries = _quat_to_matrix_kernel(q[..., 0], q[..., 1], q[..., 2], q[..., 3], 1.0)
    return np.stack(entries, axis=-1).reshape(q.shape[:-1] + (3, 3))


def matrix_to_euler(
    matrix: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
    return_gimbal_lock: bool = False,
) -> EulerResult:
    """Euler angles (..., 3) in the order of ``axes`` from rotation matrices (..., 3, 3); see quat_to_euler."""
    q = matrix_to_quat(matrix, invalid=invalid)
    return quat_to_euler(q, axes, degrees, invalid='nan', return_gimbal_lock=return_gimbal_lock)


def euler_to_euler(
    angles: Any,
    from_axes: str,
    to_axes: str,
    degrees: bool = False,
    *,
    invalid: str = 'raise',
    return_gimbal_lock: bool = False,
) -> EulerResult:
    """Re-express Euler angles (..., 3) given in ``from_axes`` in ``to_axes`` (same units)."""
    q = euler_to_quat(angles, from_axes, degrees, invalid=invalid)
    return quat_to_euler(q, to_axes, degrees, invalid='nan', return_gimbal_lock=return_gimbal_lock)


def gimbal_lock(
    quat: Any, axes: str = DEFAULT_AXES, *, normalize: bool = False
) -> Union[bool, np.ndarray]:
    """Whether each rotation (x, y, z, w) is at gimbal lock for ``axes`` (see GIMBAL_LOCK_TOLERANCE)."""
    return quat_to_euler(quat, axes, normalize=normalize, return_gimbal_lock=True)[1]
