"""Orientation covariance to Euler-angle covariance: Sigma_euler = J Sigma J^T, for all 24 conventions.

ROS stores the rotational covariance of a pose (PoseWithCovariance rows and
columns 3..5, Imu.orientation_covariance) as "rotation about X, Y, Z", which
producers read in different ways; ``interpretation`` chooses:

- ``fixed_axes`` (default; the literal reading of geometry_msgs): a small
  rotation d about the fixed axes, applied on the left: R' = exp([d]x) R.
- ``body_axes``: about the body's own axes, on the right: R' = R exp([d]x).
- ``rpy``: already a covariance of sxyz roll, pitch, yaw (as robot_localization
  reads it); it is only re-expressed in the requested convention and units.

The input is always in rad^2; with degrees=True the output is in deg^2.  A
covariance whose first entry is -1 (ROS: "no estimate") or that is all zeros
(ROS: "unknown") is not available and comes out NaN, never as zero
uncertainty; so does one with a NaN or Inf entry (some drivers publish NaN for
"unknown").  A covariance that is not symmetric, has a negative variance or a
correlation beyond +-1 is an error (or NaN with invalid="nan").  At and near gimbal lock the first and third angles are not
differentiable: their variances come out inf, their covariances NaN, and the
flag is set; the middle angle's variance stays finite.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._inputs import check_policy, float64_values, float_array
from .conventions import DEFAULT_AXES, EulerConvention, euler_convention
from .errors import ConversionError
from .euler import quat_to_euler
from .quaternion import quat_to_matrix

INTERPRETATIONS = ('fixed_axes', 'body_axes', 'rpy')
# Where |det J^-1| (|cos| of a Tait-Bryan middle angle, |sin| of a proper one) is below this,
# the Jacobian exceeds 1e6 and the first-order propagation is meaningless: inf is returned.
COVARIANCE_GIMBAL_TOLERANCE = 1e-6
NOT_AVAILABLE_MARKER = -1.0  # ROS: covariance[0] == -1 means "no estimate"
# Relative to the largest entry: how far from symmetric (and beyond |correlation| 1) a covariance may be.
COVARIANCE_SYMMETRY_TOLERANCE = 1e-6
_DEG2 = (180.0 / math.pi) ** 2
_EYE = np.eye(3)


def _rotate(vectors: np.ndarray, axis: int, angle: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) rotated by ``angle`` (...) about the coordinate axis ``axis`` (0 = x)."""
    c, s = np.cos(angle)[..., np.newaxis], np.sin(angle)[..., np.newaxis]
    e = _EYE[axis]
    along = vectors[..., axis : axis + 1] * e
    return vectors * c + np.cross(e, vectors) * s + along * (1.0 - c)


def _angular_rate_columns(
    angles: np.ndarray, conv: EulerConvention
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m1, m2, m3): the fixed-axis rotation d produced by a unit change of each angle (d = M da)."""
    first, second, third = ('xyz'.index(letter) for letter in conv.axes)
    a1, a2, a3 = angles[..., 0], angles[..., 1], angles[..., 2]
    shape = angles.shape[:-1] + (3,)
    e1, e2, e3 = (np.broadcast_to(_EYE[n], shape) for n in (first, second, third))
    if conv.intrinsic:  # R = R1(a1) R2(a2) R3(a3)
        return e1, _rotate(e2, first, a1), _rotate(_rotate(e3, second, a2), first, a1)
    return (
        _rotate(_rotate(e1, second, a2), third, a3),
        _rotate(e2, third, a3),
        e3,
    )  # R = R3(a3) R2(a2) R1(a1)


def _jacobian(angles: np.ndarray, conv: EulerConvention) -> tuple[np.ndarray, np.ndarray]:
    """(J, singular): J (..., 3, 3) = d(angles)/d(fixed-axis rotation), and where it is unbounded.

    J = M^-1 with M = [m1 m2 m3]; m2 is orthogonal to m1 and m3 and unit, so
    the middle row is m2 itself and only the other two divide by det M.
    """
    m1, m2, m3 = _angular_rate_columns(angles, conv)
    det = np.einsum('...i,...i->...', m1, np.cross(m2, m3))
    singular = np.abs(det) < COVARIANCE_GIMBAL_TOLERANCE
    safe = np.where(singular, 1.0, det)[..., np.newaxis]
    return np.stack((np.cross(m2, m3) / safe, m2, np.cross(m1, m2) / safe), axis=-2), singular


def covariance_available(covariance: Any) -> np.ndarray:
    """Per row, whether a 3x3 (or 9-entry) covariance is an estimate: not -1-marked, not all zero, finite."""
    cov = _as_3x3(covariance)
    flat = cov.reshape(cov.shape[:-2] + (9,))
    return (
        (flat[..., 0] != NOT_AVAILABLE_MARKER)
        & np.any(flat != 0.0, axis=-1)
        & np.isfinite(flat).all(axis=-1)
    )


def _as_3x3(covariance: Any) -> np.ndarray:
    array = float64_values(covariance, 'covariance')
    if array.shape[-1:] == (9,):
        return array.reshape(array.shape[:-1] + (3, 3))
    return float_array(array, 'covariance', (3, 3))


def _covariance_defects(cov: np.ndarray) -> np.ndarray:
    """Per row, why a covariance is not one: '' if it is symmetric with |c_ij| <= sqrt(c_ii c_jj)."""
    diagonal = np.diagonal(cov, axis1=-2, axis2=-1)
    scale = np.abs(cov).max(axis=(-2, -1))
    asymmetric = (
        np.abs(cov - np.swapaxes(cov, -1, -2)).max(axis=(-2, -1))
        > COVARIANCE_SYMMETRY_TOLERANCE * scale
    )
    with np.errstate(invalid='ignore'):
        bound = np.sqrt(diagonal[..., :, np.newaxis] * diagonal[..., np.newaxis, :])
    too_correlated = (np.abs(cov) > bound * (1.0 + COVARIANCE_SYMMETRY_TOLERANCE) + 1e-300).any(
        axis=(-2, -1)
    )
    defects = np.full(cov.shape[:-2], '', dtype=object)
    defects[too_correlated] = 'has a correlation beyond +-1: not positive semi-definite'
    defects[asymmetric] = 'is not symmetric'
    defects[(diagonal < 0.0).any(axis=-1)] = 'has a negative variance'
    return defects


def euler_covariance(
    quat: Any,
    covariance: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    interpretation: str = 'fixed_axes',
    normalize: bool = False,
    invalid: str = 'raise',
    return_gimbal_lock: bool = False,
) -> tuple:
    """(angles (..., 3), covariance (..., 3, 3)) of Euler angles in ``axes`` from (x, y, z, w) and a rad^2 covariance.

    ``covariance`` is (..., 3, 3) or (..., 9) row-major; see the module doc for
    ``interpretation``, units, "not available" and gimbal lock (flag returned
    third with ``return_gimbal_lock=True``).
    """
    conv = euler_convention(axes)
    check_policy(invalid)
    if interpretation not in INTERPRETATIONS:
        raise ConversionError(
            f'interpretation={interpretation!r}: expected one of {", ".join(INTERPRETATIONS)}'
        )
    cov = _as_3x3(covariance)
    angles = np.asarray(quat_to_euler(quat, conv.name, normalize=normalize, invalid=invalid))
    try:
        shape = np.broadcast_shapes(angles.shape[:-1], cov.shape[:-2])
    except ValueError:
        raise ConversionError(
            f'quaternions of shape {np.shape(quat)} and covariances of shape {cov.shape} do not match'
        ) from None
    angles = np.broadcast_to(angles, shape + (3,))
    cov = np.broadcast_to(cov, shape + (3, 3))
    available = covariance_available(cov)
    defects = np.where(available, _covariance_defects(cov), '')
    broken = defects != ''
    if broken.any():
        if invalid == 'raise':
            index = tuple(int(i) for i in np.argwhere(broken)[0]) if broken.ndim else ()
            raise ConversionError(
                f'covariance {cov[index].tolist()} {defects[index]}: not a covariance matrix'
            )
        available = available & ~broken
    with np.errstate(all='ignore'):
        jacobian, singular = _jacobian(angles, conv)
        if interpretation == 'body_axes':
            jacobian = jacobian @ quat_to_matrix(quat, normalize=normalize, invalid='nan')
        elif interpretation == 'rpy':  # d = M_rpy d(rpy), so d(angles)/d(rpy) = J M_rpy
            rpy = np.asarray(quat_to_euler(quat, 'sxyz', normalize=normalize, invalid='nan'))
            rates = np.stack(_angular_rate_columns(rpy, euler_convention('sxyz')), axis=-1)
            jacobian = jacobian @ np.broadcast_to(rates, shape + (3, 3))
        out = jacobian @ cov @ np.swapaxes(jacobian, -1, -2)
    out = np.array(out)  # writable, never a view of the caller's data
    if singular.any():
        out[singular] = _singular_covariance(out[singular])
    out[~available] = np.nan
    out[np.isnan(angles).any(axis=-1)] = np.nan
    result_angles = angles * (180.0 / math.pi) if degrees else np.array(angles)
    if degrees:
        out *= _DEG2
    locked = singular & ~np.isnan(angles).any(axis=-1)
    if shape == ():
        locked = bool(locked)
    return (result_angles, out, locked) if return_gimbal_lock else (result_angles, out)


def _singular_covariance(cov: np.ndarray) -> np.ndarray:
    """At gimbal lock: first and third variances inf, their covariances NaN, the middle variance kept."""
    out = np.full_like(cov, np.nan)
    out[..., 0, 0] = np.inf
    out[..., 2, 2] = np.inf
    out[..., 1, 1] = cov[..., 1, 1]
    return out
