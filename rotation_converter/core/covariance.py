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
Orientation covariance to Euler-angle covariance: Sigma_euler = J Sigma J^T, all 24 conventions.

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
correlation beyond +-1 is an error (or NaN with invalid="nan").  At and near
gimbal lock the first and third angles are not differentiable: their
variances come out inf, their covariances NaN, and the gimbal-lock flag of
euler_covariance_with_gimbal_lock is set; the middle angle's variance stays
finite.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Union

import numpy as np

from ._inputs import check_policy, float64_values, float_array
from .conventions import DEFAULT_AXES, euler_convention, EulerConvention
from .errors import ConversionError
from .euler import quat_to_euler
from .quaternion import quat_to_matrix

__all__ = [
    'COVARIANCE_GIMBAL_TOLERANCE',
    'EulerCovariance',
    'EulerCovarianceWithGimbalLock',
    'INTERPRETATIONS',
    'covariance_available',
    'euler_covariance',
    'euler_covariance_with_gimbal_lock',
]

INTERPRETATIONS = ('fixed_axes', 'body_axes', 'rpy')
# Where |det J^-1| (|cos| of a Tait-Bryan middle angle, |sin| of a proper one) is below this,
# the Jacobian exceeds 1e6 and the first-order propagation is meaningless: inf is returned.
COVARIANCE_GIMBAL_TOLERANCE = 1e-6
NOT_AVAILABLE_MARKER = -1.0  # ROS: covariance[0] == -1 means "no estimate"
# Relative to the largest entry: how far from symmetric (and beyond |correlation| 1) a
# covariance may be.
COVARIANCE_SYMMETRY_TOLERANCE = 1e-6
_DEG = 180.0 / math.pi
_DEG2 = _DEG**2
_EYE = np.eye(3)


class EulerCovariance(NamedTuple):
    """
    Euler angles and their covariance.

    ``angles`` is an array (3,) or (..., 3) in the order of the axes string;
    ``covariance`` an array (3, 3) or (..., 3, 3) in rad^2 (deg^2 with
    degrees=True), NaN where not available, inf variances at gimbal lock.
    """

    angles: np.ndarray
    covariance: np.ndarray


class EulerCovarianceWithGimbalLock(NamedTuple):
    """
    Euler angles, their covariance, and where the propagation meets gimbal lock.

    ``angles`` and ``covariance`` as in EulerCovariance; ``gimbal_lock`` is a
    bool for one rotation, a bool array (...) for a batch: True where
    |det J^-1| < COVARIANCE_GIMBAL_TOLERANCE, so the first and third
    variances are inf.
    """

    angles: np.ndarray
    covariance: np.ndarray
    gimbal_lock: Union[bool, np.ndarray]


def _rotate(vectors: np.ndarray, axis: int, angle: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) rotated by ``angle`` (...) about the coordinate axis ``axis`` (0 = x)."""
    c, s = np.cos(angle)[..., np.newaxis], np.sin(angle)[..., np.newaxis]
    e = _EYE[axis]
    along = vectors[..., axis, np.newaxis] * e
    return vectors * c + np.cross(e, vectors) * s + along * (1.0 - c)


def _angular_rate_columns(
    angles: np.ndarray, conv: EulerConvention
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (m1, m2, m3): the fixed-axis rotation produced by a unit change of each angle."""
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
    """
    Return (J, singular): J (..., 3, 3) = d(angles)/d(fixed-axis rotation), and where unbounded.

    J = M^-1 with M = [m1 m2 m3]; m2 is orthogonal to m1 and m3 and unit, so
    the middle row is m2 itself and only the other two divide by det M.
    """
    m1, m2, m3 = _angular_rate_columns(angles, conv)
    det = np.einsum('...i,...i->...', m1, np.cross(m2, m3))
    singular = np.abs(det) < COVARIANCE_GIMBAL_TOLERANCE
    safe = np.where(singular, 1.0, det)[..., np.newaxis]
    return np.stack((np.cross(m2, m3) / safe, m2, np.cross(m1, m2) / safe), axis=-2), singular


def covariance_available(covariance: Any) -> np.ndarray:
    """
    Tell whether each covariance is an estimate: not -1-marked, not all zero, finite.

    Parameters
    ----------
    covariance : array_like, shape (3, 3), (9,), (..., 3, 3) or (..., 9)
        Orientation covariances, 9 numbers row-major or 3x3.

    Returns
    -------
    bool or numpy.ndarray of bool, shape (...)
        A bool for one covariance, an array for a batch.  False for the ROS
        markers of "no estimate" (first entry -1, sensor_msgs/Imu) and
        "unknown" (all zeros), and for any NaN or Inf entry.

    Raises
    ------
    ConversionError
        For a wrong shape or entries that are not real numbers.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.covariance_available([-1, 0, 0, 0, 0, 0, 0, 0, 0])
    False
    >>> rc.covariance_available([[0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01], [0] * 9])
    array([ True, False])

    """
    available = _available(_as_3x3(covariance))
    return bool(available) if available.ndim == 0 else available


def _available(cov: np.ndarray) -> np.ndarray:
    """Return the bool array (...) of covariance_available for covariances (..., 3, 3)."""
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
    """Say per row why a covariance is not one: '' if symmetric with |c_ij| <= sqrt(c_ii c_jj)."""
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
) -> EulerCovariance:
    """
    Propagate an orientation covariance to the covariance of Euler angles.

    Sigma_euler = J Sigma J^T, with J the Jacobian of the angles with
    respect to a small rotation (first order).

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Orientations as quaternions (x, y, z, w).
    covariance : array_like, shape (3, 3), (9,), (..., 3, 3) or (..., 9)
        Rotational covariances in rad^2, 3x3 or 9 numbers row-major (the
        layout of Imu.orientation_covariance); the leading shapes of
        ``quat`` and ``covariance`` broadcast.
    axes : str, optional
        The Euler convention, default 'sxyz' (see quat_to_euler).
    degrees : bool, optional
        Return the angles in degrees and the covariance in deg^2.
    interpretation : {'fixed_axes', 'body_axes', 'rpy'}, optional
        What the covariance is of: a small rotation about the fixed axes
        (default, R' = exp([d]x) R), about the body axes (R' = R exp([d]x)),
        or sxyz roll, pitch, yaw directly.
    normalize : bool, optional
        Accept quaternions far from unit norm (see quat_to_euler).
    invalid : {'raise', 'nan'}, optional
        What an invalid quaternion or covariance gives: an error, or NaN.

    Returns
    -------
    EulerCovariance
        ``angles``: as quat_to_euler, (3,) or (..., 3).  ``covariance``:
        (3, 3) or (..., 3, 3) in rad^2 (deg^2), in the order of ``axes``.
        NaN where the covariance is not available (first entry -1, all
        zeros, any NaN); at gimbal lock (|det J^-1| below
        COVARIANCE_GIMBAL_TOLERANCE) the first and third variances are inf,
        their covariances NaN, the middle variance finite.

    Raises
    ------
    ConversionError
        As quat_to_euler; for an unknown interpretation, shapes that do not
        broadcast, and (with invalid='raise') a covariance that is not
        symmetric, has a negative variance or a correlation beyond +-1.

    See Also
    --------
    euler_covariance_with_gimbal_lock : the same and the gimbal-lock flag.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> yaw_90 = rc.euler_to_quat((0, 0, 90), degrees=True)
    >>> angles, cov = rc.euler_covariance(yaw_90, [[0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.03]])
    >>> print(cov.round(6) + 0.0)
    [[0.02 0.   0.  ]
     [0.   0.01 0.  ]
     [0.   0.   0.03]]
    >>> print(rc.euler_covariance(yaw_90, [-1, 0, 0, 0, 0, 0, 0, 0, 0]).covariance)
    [[nan nan nan]
     [nan nan nan]
     [nan nan nan]]

    """
    angles, out, _locked = _euler_covariance(
        quat, covariance, axes, degrees, interpretation, normalize, invalid
    )
    return EulerCovariance(angles, out)


def euler_covariance_with_gimbal_lock(
    quat: Any,
    covariance: Any,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    interpretation: str = 'fixed_axes',
    normalize: bool = False,
    invalid: str = 'raise',
) -> EulerCovarianceWithGimbalLock:
    """
    Propagate an orientation covariance to Euler angles and tell where that meets gimbal lock.

    Parameters
    ----------
    quat, covariance, axes, degrees, interpretation, normalize, invalid
        As euler_covariance.

    Returns
    -------
    EulerCovarianceWithGimbalLock
        ``angles`` and ``covariance`` as euler_covariance returns them;
        ``gimbal_lock`` a bool for one rotation, a bool array (...) for a
        batch: True where |cos a2| (Tait-Bryan) or |sin a2| (proper Euler)
        is below COVARIANCE_GIMBAL_TOLERANCE (1e-6), so the first and third
        variances are inf.

    Raises
    ------
    ConversionError
        As euler_covariance.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> pitch_90 = rc.euler_to_quat((0, 90, 0), degrees=True)
    >>> sigma = [0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01]
    >>> result = rc.euler_covariance_with_gimbal_lock(pitch_90, sigma)
    >>> result.gimbal_lock
    True
    >>> print(result.covariance.round(6))
    [[ inf  nan  nan]
     [ nan 0.01  nan]
     [ nan  nan  inf]]

    """
    return EulerCovarianceWithGimbalLock(
        *_euler_covariance(quat, covariance, axes, degrees, interpretation, normalize, invalid)
    )


def _euler_covariance(
    quat: Any,
    covariance: Any,
    axes: str,
    degrees: bool,
    interpretation: str,
    normalize: bool,
    invalid: str,
) -> tuple:
    """Return (angles, covariance, gimbal_lock) for the two public functions."""
    conv = euler_convention(axes)
    check_policy(invalid)
    if interpretation not in INTERPRETATIONS:
        raise ConversionError(
            f'interpretation={interpretation!r}: expected one of {", ".join(INTERPRETATIONS)}'
        )
    cov = _as_3x3(covariance)
    angles = quat_to_euler(quat, conv.name, normalize=normalize, invalid=invalid)
    try:
        shape = np.broadcast_shapes(angles.shape[:-1], cov.shape[:-2])
    except ValueError:
        raise ConversionError(
            f'quaternions of shape {np.shape(quat)} and covariances of shape {cov.shape} '
            'do not match'
        ) from None
    angles = np.broadcast_to(angles, shape + (3,))
    cov = np.broadcast_to(cov, shape + (3, 3))
    available = _available(cov)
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
            rpy = quat_to_euler(quat, 'sxyz', normalize=normalize, invalid='nan')
            rates = np.stack(_angular_rate_columns(rpy, euler_convention('sxyz')), axis=-1)
            jacobian = jacobian @ np.broadcast_to(rates, shape + (3, 3))
        out = jacobian @ cov @ np.swapaxes(jacobian, -1, -2)
    out = np.array(out)  # writable, never a view of the caller's data
    if singular.any():
        out[singular] = _singular_covariance(out[singular])
    out[~available] = np.nan
    out[np.isnan(angles).any(axis=-1)] = np.nan
    result_angles = angles * _DEG if degrees else np.array(angles)
    if degrees:
        out *= _DEG2
    locked = singular & ~np.isnan(angles).any(axis=-1)
    return result_angles, out, (bool(locked) if shape == () else locked)


def _singular_covariance(cov: np.ndarray) -> np.ndarray:
    """Return covariances at gimbal lock: first and third variances inf, their covariances NaN."""
    out = np.full_like(cov, np.nan)
    out[..., 0, 0] = np.inf
    out[..., 2, 2] = np.inf
    out[..., 1, 1] = cov[..., 1, 1]
    return out
