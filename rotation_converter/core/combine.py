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
Combining rotations: the relative rotation, slerp (between two and over time stamps), the mean.

Quaternions are (x, y, z, w); composition is quat_multiply (q1 * q2: rotate by
q2, then by q1) and the inverse quat_inverse, in quaternion.py.  Results here
are unit quaternions in the canonical form (w >= 0, see quat_canonical).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional

import numpy as np

from ._inputs import float64_values, quat_array
from .errors import ConversionError
from .quaternion import canonical_unit_quat, quat_conjugate, quat_multiply

__all__ = ['quat_angle', 'quat_mean', 'quat_relative', 'quat_slerp', 'quat_slerp_at']


def _unit_quats(quat: Any, normalize: bool) -> np.ndarray:
    """Return quaternions (..., 4) as unit quaternions; ConversionError names an invalid one."""
    q, norm2, _bad = quat_array(quat, normalize, 'raise')
    return q / np.sqrt(norm2)[..., np.newaxis]


def quat_angle(quat: Any, degrees: bool = False, *, normalize: bool = False) -> Any:
    """
    Return the rotation angle of quaternions (x, y, z, w): 2 atan2(|(x, y, z)|, |w|).

    Parameters
    ----------
    quat : array_like, shape (4,) or (..., 4)
        Rotations as quaternions (x, y, z, w).
    degrees : bool, optional
        The angle in degrees instead of radians.
    normalize : bool, optional
        Accept quaternions whose norm is far from 1.

    Returns
    -------
    float, or numpy.ndarray of float64 of shape (...)
        The angle in [0, pi] (or [0, 180] degrees), the same for q and -q;
        exact for small angles (atan2, not acos).

    Raises
    ------
    ConversionError
        For a wrong shape, entries that are not real numbers, or an
        invalid quaternion.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> round(rc.quat_angle(rc.euler_to_quat((0, 0, -90), degrees=True), degrees=True), 9)
    90.0

    """
    q = _unit_quats(quat, normalize)
    angle = 2.0 * np.arctan2(np.linalg.norm(q[..., :3], axis=-1), np.abs(q[..., 3]))
    if degrees:
        angle = np.degrees(angle)
    return float(angle) if angle.ndim == 0 else angle


def quat_relative(q_from: Any, q_to: Any, *, normalize: bool = False) -> np.ndarray:
    """
    Return the rotation from one orientation to another: q_from^-1 * q_to.

    Parameters
    ----------
    q_from, q_to : array_like, shape (4,) or (..., 4)
        Orientations (x, y, z, w); the leading shapes broadcast.
    normalize : bool, optional
        Accept quaternions whose norm is far from 1.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        D with R_to = R_from * D (D is q_to's frame expressed in q_from's
        frame), canonical.

    Raises
    ------
    ConversionError
        For wrong or non-broadcasting shapes, non-numeric entries or an
        invalid quaternion.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> a = rc.euler_to_quat((0, 0, 30), degrees=True)
    >>> b = rc.euler_to_quat((0, 0, 75), degrees=True)
    >>> rc.quat_to_euler(rc.quat_relative(a, b), degrees=True).round(9)
    array([ 0.,  0., 45.])

    """
    a = _unit_quats(q_from, normalize)
    b = _unit_quats(q_to, normalize)
    return canonical(quat_multiply(quat_conjugate(a), b))


def _power(relative: np.ndarray, fraction: np.ndarray) -> np.ndarray:
    """Return unit quaternions r^fraction of unit r with w >= 0 (the shorter arc), exactly."""
    half = np.arctan2(np.linalg.norm(relative[..., :3], axis=-1), relative[..., 3])
    # sin(f * half) / sin(half) without 0/0: f * sinc(f * half / pi) / sinc(half / pi).
    scale = fraction * np.sinc(fraction * half / math.pi) / np.sinc(half / math.pi)
    vector = relative[..., :3] * scale[..., np.newaxis]
    return np.concatenate((vector, np.cos(fraction * half)[..., np.newaxis]), axis=-1)


def canonical(q: np.ndarray) -> np.ndarray:
    """Return canonical_unit_quat of quaternions (4,) or (..., 4)."""
    return canonical_unit_quat(q.reshape(-1, 4)).reshape(q.shape)


def slerp_unit(q0: np.ndarray, q1: np.ndarray, fraction: np.ndarray) -> np.ndarray:
    """Slerp of unit quaternions at the fraction (broadcast), on the shorter arc; canonical."""
    relative = canonical(quat_multiply(quat_conjugate(q0), q1))
    return canonical(quat_multiply(q0, _power(relative, fraction)))


def quat_slerp(q0: Any, q1: Any, fraction: Any, *, normalize: bool = False) -> np.ndarray:
    """
    Interpolate between two rotations at constant angular rate, on the shorter arc.

    Parameters
    ----------
    q0, q1 : array_like, shape (4,) or (..., 4)
        The rotations at fraction 0 and 1, quaternions (x, y, z, w).
    fraction : float or array_like of shape (...)
        Where between them: 0 gives q0, 1 gives q1 (other values
        extrapolate); q0, q1 and fraction broadcast together.
    normalize : bool, optional
        Accept quaternions whose norm is far from 1.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        q0 * (q0^-1 q1)^fraction, canonical; q1 and -q1 give the same result
        (the shorter arc).

    Raises
    ------
    ConversionError
        For wrong or non-broadcasting shapes, non-numeric entries, an
        invalid quaternion or a non-finite fraction.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> a = rc.euler_to_quat((0, 0, 10), degrees=True)
    >>> b = rc.euler_to_quat((0, 0, 50), degrees=True)
    >>> rc.quat_to_euler(rc.quat_slerp(a, b, 0.25), degrees=True).round(9)
    array([ 0.,  0., 20.])

    """
    a = _unit_quats(q0, normalize)
    b = _unit_quats(q1, normalize)
    f = float64_values(fraction, 'fraction')
    if not np.isfinite(f).all():
        raise ConversionError(f'fraction must be finite, got {fraction!r}')
    try:
        shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1], f.shape)
    except ValueError:
        raise ConversionError(
            f'quaternions of shapes {a.shape} and {b.shape} and fraction of shape {f.shape} '
            'do not broadcast together'
        ) from None
    return slerp_unit(a, b, np.broadcast_to(f, shape))


class Bracket(NamedTuple):
    """
    Where stamps fall in a sorted series: the sample before, the fraction to the next, inside.

    ``lower`` (M,) int: index of the sample at or before each stamp (clipped
    to [0, N - 2]); ``fraction`` (M,) in [0, 1] inside the range; ``exact``:
    the stamp equals a sample's stamp (no interpolation needed); ``gap``: the
    time between the two bracketing samples; ``inside``: within [t[0], t[-1]].
    """

    lower: np.ndarray
    fraction: np.ndarray
    exact: np.ndarray
    gap: np.ndarray
    inside: np.ndarray


def bracket(stamps: np.ndarray, at: np.ndarray) -> Bracket:
    """Locate ``at`` in strictly sorted ``stamps`` (N >= 1), both float64 arrays (see Bracket)."""
    if len(stamps) == 1:
        zero = np.zeros(len(at), dtype=np.int64)
        exact = at == stamps[0]
        return Bracket(zero, np.zeros(len(at)), exact, np.zeros(len(at)), exact)
    upper = np.searchsorted(stamps, at, side='right')
    lower = np.clip(upper - 1, 0, len(stamps) - 2)
    t0, t1 = stamps[lower], stamps[lower + 1]
    gap = t1 - t0
    fraction = np.clip((at - t0) / gap, 0.0, 1.0)
    exact = (at == t0) | (at == t1)
    fraction = np.where(at == t0, 0.0, np.where(at == t1, 1.0, fraction))
    inside = (at >= stamps[0]) & (at <= stamps[-1])
    return Bracket(lower, fraction, exact, gap, inside)


def sorted_stamps(stamps: Any, what: str) -> tuple[np.ndarray, np.ndarray]:
    """Return stamps (N,) as float64 and the stable order that sorts them; errors name ``what``."""
    t = float64_values(stamps, what)
    if t.ndim != 1:
        raise ConversionError(f'{what} must have shape (N,), got shape {t.shape}')
    if not np.isfinite(t).all():
        first = int(np.flatnonzero(~np.isfinite(t))[0])
        raise ConversionError(f'{what} must be finite: entry {first} is {t[first]!r}')
    return t, np.argsort(t, kind='stable')


def quat_slerp_at(
    stamps: Any, quat: Any, at: Any, *, normalize: bool = False
) -> np.ndarray:
    """
    Interpolate a time series of rotations at other time stamps (slerp between neighbours).

    Parameters
    ----------
    stamps : array_like, shape (N,)
        The series' time stamps (any unit, e.g. seconds), in any order;
        no two equal.
    quat : array_like, shape (N, 4)
        The series' rotations (x, y, z, w).
    at : float or array_like of shape (M,)
        Where to evaluate it, in the unit of ``stamps``.
    normalize : bool, optional
        Accept quaternions whose norm is far from 1.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (M, 4)
        At each stamp: the slerp between the samples before and after it, on
        the shorter arc, canonical; a sample itself where a stamp equals its
        stamp; NaN outside [min(stamps), max(stamps)].

    Raises
    ------
    ConversionError
        For wrong shapes, lengths that differ, non-finite stamps, two equal
        stamps, an empty series or an invalid quaternion.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> q = rc.euler_to_quat([(0, 0, 0), (0, 0, 90)], degrees=True)
    >>> at = rc.quat_slerp_at([0.0, 1.0], q, [0.5, 2.0])
    >>> rc.quat_to_euler(at, degrees=True, invalid='nan').round(9)
    array([[ 0.,  0., 45.],
           [nan, nan, nan]])

    """
    t, order = sorted_stamps(stamps, 'stamps')
    q = _unit_quats(quat, normalize)
    if q.ndim != 2 or len(q) != len(t):
        raise ConversionError(
            f'quat must have shape (N, 4) with N = {len(t)} stamps, got shape {q.shape}'
        )
    if not len(t):
        raise ConversionError('stamps is empty: nothing to interpolate')
    t, q = t[order], q[order]
    if (np.diff(t) == 0.0).any():
        twice = float(t[1:][np.diff(t) == 0.0][0])
        raise ConversionError(f'stamps must differ: {twice!r} is given twice')
    where = float64_values(at, 'at')
    if where.ndim > 1:
        raise ConversionError(f'at must be a number or have shape (M,), got shape {where.shape}')
    flat = where.reshape(-1)
    found = bracket(t, flat)
    upper = np.minimum(found.lower + 1, len(t) - 1)
    out = slerp_unit(q[found.lower], q[upper], found.fraction)
    out[~found.inside] = np.nan
    return out.reshape(where.shape + (4,))


def quat_mean(
    quat: Any, weights: Optional[Any] = None, *, normalize: bool = False
) -> np.ndarray:
    """
    Return the chordal L2 mean of rotations: the top eigenvector of sum q q^T.

    Parameters
    ----------
    quat : array_like, shape (N, 4) or (..., N, 4)
        Rotations (x, y, z, w); q and -q count the same.
    weights : array_like, shape (N,) or (..., N), optional
        Non-negative weights, not all zero (default: all equal).
    normalize : bool, optional
        Accept quaternions whose norm is far from 1.

    Returns
    -------
    numpy.ndarray of float64, shape (4,) or (..., 4)
        The rotation R minimizing sum w_i |R - R_i|_F^2 (Frobenius norm of
        the matrices), canonical.  It is the eigenvector of the largest
        eigenvalue of M = sum w_i q_i q_i^T (Markley et al. 2007).

    Raises
    ------
    ConversionError
        For wrong shapes, an empty set, an invalid quaternion, or weights
        that are negative, not finite, all zero or of another shape.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> q = rc.euler_to_quat([(0, 0, 10), (0, 0, 20), (0, 0, -30)], degrees=True)
    >>> rc.quat_to_euler(rc.quat_mean(q, [1, 1, 0]), degrees=True).round(9)
    array([ 0.,  0., 15.])

    """
    q = _unit_quats(quat, normalize)
    if q.ndim < 2 or q.shape[-2] == 0:
        raise ConversionError(f'quat must have shape (N, 4) with N >= 1, got shape {q.shape}')
    if weights is None:
        w = np.ones(q.shape[:-1])
    else:
        w = float64_values(weights, 'weights')
        if w.shape != q.shape[:-1]:
            raise ConversionError(
                f'weights must have shape {q.shape[:-1]} (one per quaternion), got {w.shape}'
            )
        if not (np.isfinite(w).all() and (w >= 0.0).all()):
            raise ConversionError('weights must be finite and non-negative')
        if (w.sum(axis=-1) == 0.0).any():
            raise ConversionError('weights are all zero: the mean is undefined')
    matrix = np.einsum('...n,...ni,...nj->...ij', w, q, q)
    _values, vectors = np.linalg.eigh(matrix)
    return canonical(vectors[..., :, -1])
