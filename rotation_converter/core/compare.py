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

r"""
Comparing two orientation sources: pairs by time, raw error, constant offset, residual, drift.

For each pair i of a reference R_ref,i and an estimate R_est,i:

- raw: D_i = R_ref,i^-1 R_est,i, its angle theta_i = 2 atan2(|v|, |w|);
- offset: R_off, the chordal L2 mean of the D_i (quat_mean), so that
  R_est ~ R_ref R_off: the estimate's frame in the reference's frame (a
  mounting error);
- residual: E_i = R_est,i R_off^-1 R_ref,i^-1, the error left in the world
  frame, as Euler angles and as an angle;
- drift: the least-squares slope of each (unwrapped) residual Euler angle
  over the estimate's stamps, per minute;
- NEES (with covariances on both sides): e_i^T (S_ref,i + S_est,i)^-1 e_i,
  e_i the rotation vector of E_i in radians.

Statistics of a set of values a_i: rmse sqrt(mean a^2), mean, median, max,
min and std (population, ddof 0), as trajectory evaluation tools (evo's APE
rotation angle, unaligned) report them.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional

import numpy as np

from ._inputs import float64_values, float_array, quat_norm_check
from .axis_angle import quat_to_axis_angle, quat_to_rotation_vector
from .combine import bracket, quat_mean, slerp_unit, sorted_stamps
from .continuity import unwrap_angles
from .conventions import DEFAULT_AXES, euler_angle_names, euler_convention
from .covariance import covariance_available
from .errors import ConversionError
from .euler import quat_to_euler
from .quaternion import canonical_unit_quat, quat_conjugate, quat_multiply

__all__ = [
    'DEFAULT_MAX_GAP',
    'UNPAIRED_REASONS',
    'Comparison',
    'Offset',
    'Statistics',
    'compare_orientations',
    'statistics',
]

DEFAULT_MAX_GAP = 0.01  # seconds
SECONDS_PER_MINUTE = 60.0
# Why a sample is in no pair (Comparison.unpaired), per source.
INVALID = 'invalid'  # a NaN row, or a rotation that is not one (rejected by the bag tool)
OUTSIDE_OVERLAP = 'outside_overlap'  # outside the other source's time range
BEYOND_MAX_GAP = 'beyond_max_gap'  # inside it, but no partner (or reference gap) within max_gap
NOT_USED = 'not_used'  # a sample of the denser source no pair chose (or interpolated from)
REPEATED_STAMP = 'repeated_stamp'  # a later sample with the stamp of an earlier one: left out
UNPAIRED_REASONS = (INVALID, REPEATED_STAMP, OUTSIDE_OVERLAP, BEYOND_MAX_GAP, NOT_USED)
STATISTICS = ('rmse', 'mean', 'median', 'max', 'min', 'std')


class Statistics(NamedTuple):
    """rmse, mean, median, max, min and std (population) of a set of values, floats."""

    rmse: float
    mean: float
    median: float
    max: float  # noqa: A003 - the statistic's name, as reports and JSON keys spell it
    min: float  # noqa: A003
    std: float


class Offset(NamedTuple):
    """
    The constant rotation R_off with R_est ~ R_ref R_off, in four forms, and how constant it is.

    ``quaternion`` (4,) (x, y, z, w) canonical; ``euler`` (3,) in the
    comparison's axes; ``axis`` (3,) unit and ``angle``; ``spread``: the rms
    angle between the per-pair rotations D_i and R_off (equal to the residual
    angle's rmse: the angle of a rotation does not depend on the frame).
    """

    quaternion: np.ndarray
    euler: np.ndarray
    axis: np.ndarray
    angle: float
    spread: float


class Comparison(NamedTuple):
    """
    What compare_orientations found; angles in ``unit`` (deg or rad), Euler angles in ``axes``.

    Per pair (P pairs, in time order): ``t_ref``, ``t_est`` stamps (the
    reference's equals the estimate's when interpolated), ``raw_angle`` (P,),
    ``residual_euler`` (P, 3), ``residual_angle`` (P,), ``nees`` (P,) or None
    (NaN where a covariance is missing).  Summaries: ``raw`` (Statistics of
    raw_angle), ``offset`` (Offset), ``residual`` {angle name or 'angle':
    Statistics}, ``drift`` {angle name: slope per minute}, ``nees_stats``
    (Statistics over the pairs with both covariances) or None.
    ``unpaired`` {'reference' | 'estimate': {reason: count}} (reasons:
    UNPAIRED_REASONS); ``angle_names``: the axes' angle names.
    """

    axes: str
    degrees: bool
    unit: str
    angle_names: tuple[str, str, str]
    interpolate: bool
    max_gap: float
    pairs: int
    unpaired: dict[str, dict[str, int]]
    t_ref: np.ndarray
    t_est: np.ndarray
    raw_angle: np.ndarray
    raw: Statistics
    offset: Offset
    residual_euler: np.ndarray
    residual_angle: np.ndarray
    residual: dict[str, Statistics]
    drift: dict[str, float]
    nees: Optional[np.ndarray] = None
    nees_stats: Optional[Statistics] = None

    def as_dict(self) -> dict[str, Any]:
        """Return the summary as JSON-ready Python values (no per-pair arrays)."""
        offset = self.offset
        summary: dict[str, Any] = {
            'axes': self.axes,
            'angle_names': list(self.angle_names),
            'unit': self.unit,
            'interpolate': self.interpolate,
            'max_gap_s': self.max_gap,
            'pairs': self.pairs,
            'unpaired': self.unpaired,
            'raw': {'angle': self.raw._asdict()},
            'offset': {
                'quaternion': offset.quaternion.tolist(),
                'euler': dict(zip(self.angle_names, offset.euler.tolist())),
                'axis_angle': {'axis': offset.axis.tolist(), 'angle': offset.angle},
                'spread': offset.spread,
            },
            'residual': {name: stats._asdict() for name, stats in self.residual.items()},
            'drift': dict(self.drift),
            'drift_unit': f'{self.unit}/min',
        }
        if self.nees_stats is not None:
            summary['nees'] = {
                'pairs': int(np.isfinite(self.nees).sum()),
                'expected': 3.0,
                **self.nees_stats._asdict(),
            }
        return summary


def statistics(values: Any) -> Statistics:
    """
    Return rmse, mean, median, max, min and std (ddof 0) of values (NaN ignored).

    Parameters
    ----------
    values : array_like, shape (N,)
        The values; NaN entries are left out.

    Returns
    -------
    Statistics
        Python floats; all NaN when no value is finite.

    Raises
    ------
    ValueError
        For values that are not numbers.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.statistics([3.0, -4.0]).rmse
    3.5355339059327378

    """
    a = np.asarray(values, dtype=np.float64).reshape(-1)
    a = a[~np.isnan(a)]
    if not a.size:
        return Statistics(*(math.nan,) * len(STATISTICS))
    return Statistics(
        float(np.sqrt(np.mean(a * a))),
        float(np.mean(a)),
        float(np.median(a)),
        float(np.max(a)),
        float(np.min(a)),
        float(np.std(a)),
    )


class _Source(NamedTuple):
    """One side, valid rows only, sorted by stamp: stamps, unit quaternions, covariances."""

    t: np.ndarray
    q: np.ndarray
    cov: Optional[np.ndarray]
    invalid: int
    repeated: int


def _source(
    what: str, stamps: Any, quat: Any, covariance: Any, normalize: bool
) -> _Source:
    t, order = sorted_stamps(stamps, f't_{what}')
    q = float_array(quat, f'q_{what}', (4,))
    if q.shape != (len(t), 4):
        raise ConversionError(
            f'q_{what} must have shape (N, 4) with N = {len(t)} stamps (t_{what}), '
            f'got shape {q.shape}'
        )
    cov = None
    if covariance is not None:
        cov = float64_values(covariance, f'cov_{what}')
        if cov.ndim != 2 or cov.shape[1] != 9:
            cov = float_array(cov, f'cov_{what}', (3, 3))
        cov = cov.reshape(-1, 3, 3)
        if len(cov) != len(t):
            raise ConversionError(
                f'cov_{what} must have one 3x3 covariance per stamp ({len(t)}), got {len(cov)}'
            )
    valid = np.isfinite(q).all(axis=1)
    kept = order[valid[order]]
    first = np.ones(len(kept), dtype=bool)  # the first of equal stamps
    first[1:] = np.diff(t[kept]) != 0.0
    kept = kept[first]
    t, q = t[kept], q[kept]
    norm2 = np.einsum('ij,ij->i', q, q)
    quat_norm_check(q, norm2, normalize, 'raise')
    q = q / np.sqrt(norm2)[:, np.newaxis]
    return _Source(
        t, q, None if cov is None else cov[kept], int((~valid).sum()), int((~first).sum())
    )


def _counts(side: _Source, outside: int, beyond: int, not_used: int) -> dict[str, int]:
    return dict(zip(UNPAIRED_REASONS, (side.invalid, side.repeated, outside, beyond, not_used)))


def _no_pairs(
    ref: _Source, est: _Source, max_gap: float, nearest_gap: float, interpolate: bool
) -> ConversionError:
    if not len(ref.t) or not len(est.t):
        empty = 'reference' if not len(ref.t) else 'estimate'
        return ConversionError(f'the {empty} has no valid sample: nothing to compare')
    span_ref = f'[{ref.t[0]:.9g}, {ref.t[-1]:.9g}] s'
    span_est = f'[{est.t[0]:.9g}, {est.t[-1]:.9g}] s'
    if ref.t[-1] + max_gap < est.t[0] or est.t[-1] + max_gap < ref.t[0]:
        return ConversionError(
            f'no overlap in time: the reference spans {span_ref}, the estimate {span_est}'
        )
    if interpolate:
        return ConversionError(
            f'no estimate stamp lies between reference samples at most max_gap {max_gap:g} s '
            f'apart (the reference samples around them are {nearest_gap:.6g} s apart or more): '
            'give a larger max_gap'
        )
    return ConversionError(
        f'no pair within max_gap {max_gap:g} s (the closest is {nearest_gap:.6g} s): '
        'give a larger max_gap'
    )


def _nearest(lead: np.ndarray, other: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the index in ``other`` of the stamp nearest each of ``lead`` (ties: the earlier)."""
    upper = np.clip(np.searchsorted(other, lead, side='left'), 1, len(other) - 1)
    lower = upper - 1
    if len(other) == 1:
        zero = np.zeros(len(lead), dtype=np.int64)
        return zero, np.abs(lead - other[0])
    before = np.abs(lead - other[lower])
    after = np.abs(other[upper] - lead)
    take_after = after < before
    index = np.where(take_after, upper, lower)
    return index, np.where(take_after, after, before)


def _pair_nearest(ref: _Source, est: _Source, max_gap: float):
    """Pair by nearest stamp (the source with fewer samples leads); see compare_orientations."""
    ref_leads = len(ref.t) <= len(est.t)
    lead, other = (ref, est) if ref_leads else (est, ref)
    index, distance = _nearest(lead.t, other.t)
    kept = distance <= max_gap
    inside = (lead.t >= other.t[0]) & (lead.t <= other.t[-1])
    lead_counts = _counts(lead, int((~kept & ~inside).sum()), int((~kept & inside).sum()), 0)
    used = np.unique(index[kept])
    other_counts = _counts(other, 0, 0, len(other.t) - len(used))
    lead_index = np.flatnonzero(kept)
    other_index = index[kept]
    nearest_gap = float(distance.min()) if len(distance) else math.inf
    if ref_leads:
        pairs = (lead_index, other_index)
        unpaired = {'reference': lead_counts, 'estimate': other_counts}
    else:
        pairs = (other_index, lead_index)
        unpaired = {'reference': other_counts, 'estimate': lead_counts}
    ref_index, est_index = pairs
    q_ref = ref.q[ref_index]
    cov_ref = None if ref.cov is None else ref.cov[ref_index]
    return ref.t[ref_index], q_ref, cov_ref, est_index, unpaired, nearest_gap


def _pair_interpolated(ref: _Source, est: _Source, max_gap: float):
    """Slerp the reference at each estimate stamp; see compare_orientations."""
    found = bracket(ref.t, est.t)
    within = found.exact | (found.gap <= max_gap)
    kept = found.inside & within
    est_index = np.flatnonzero(kept)
    lower = found.lower[kept]
    upper = np.minimum(lower + 1, len(ref.t) - 1)
    fraction = found.fraction[kept]
    q_ref = slerp_unit(ref.q[lower], ref.q[upper], fraction)
    cov_ref = None
    if ref.cov is not None:
        f = fraction[:, np.newaxis, np.newaxis]
        cov_ref = (1.0 - f) * ref.cov[lower] + f * ref.cov[upper]
        # a blend with a 'not available' marker (-1) or all zeros is not available either
        missing = ~(covariance_available(ref.cov[lower]) & covariance_available(ref.cov[upper]))
        cov_ref[missing] = np.nan
    used = np.zeros(len(ref.t), dtype=bool)
    used[lower[fraction < 1.0]] = True
    used[upper[fraction > 0.0]] = True
    unpaired = {
        'reference': _counts(ref, 0, 0, int((~used).sum())),
        'estimate': _counts(
            est, int((~found.inside).sum()), int((found.inside & ~within).sum()), 0
        ),
    }
    gaps = found.gap[found.inside]
    nearest_gap = float(gaps.min()) if gaps.size else math.inf
    return est.t[est_index], q_ref, cov_ref, est_index, unpaired, nearest_gap


def _angle(q: np.ndarray, degrees: bool) -> np.ndarray:
    angle = 2.0 * np.arctan2(np.linalg.norm(q[:, :3], axis=1), np.abs(q[:, 3]))
    return np.degrees(angle) if degrees else angle


def _slope_per_minute(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Least-squares slopes of each column of values (P, k) over t (P,), per minute."""
    if len(t) < 2 or t[-1] == t[0]:
        return np.full(values.shape[1], math.nan)
    centered = t - t.mean()
    slopes = centered @ (values - values.mean(axis=0)) / (centered @ centered)
    return slopes * SECONDS_PER_MINUTE


def _nees(error: np.ndarray, cov_ref: np.ndarray, cov_est: np.ndarray) -> np.ndarray:
    """e^T (S_ref + S_est)^-1 e per pair; NaN where a covariance is missing or singular."""
    available = covariance_available(cov_ref) & covariance_available(cov_est)
    out = np.full(len(error), math.nan)
    total = cov_ref[available] + cov_est[available]
    e = error[available]
    det = np.linalg.det(total) if len(total) else np.zeros(0)
    ok = np.isfinite(det) & (det > 0.0)
    solved = np.linalg.solve(total[ok], e[ok][..., np.newaxis])[..., 0]
    values = np.full(len(e), math.nan)
    values[ok] = np.einsum('ij,ij->i', e[ok], solved)
    out[available] = values
    return out


def compare_orientations(
    t_ref: Any,
    q_ref: Any,
    t_est: Any,
    q_est: Any,
    *,
    max_gap: float = DEFAULT_MAX_GAP,
    interpolate: bool = False,
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    cov_ref: Any = None,
    cov_est: Any = None,
    normalize: bool = False,
) -> Comparison:
    r"""
    Compare an estimate's orientations with a reference's: raw error, offset, residual, drift.

    Pairing.  Default (nearest): each sample of the source with fewer
    samples (the reference on a tie) pairs with the other source's sample
    nearest in time (the earlier on a tie), kept when they are at most
    ``max_gap`` apart; a sample of the other source may serve two pairs.
    With ``interpolate``: the reference is slerped at each estimate stamp
    inside its time range whose two neighbouring reference samples are at
    most ``max_gap`` apart (a stamp equal to a reference stamp needs no
    neighbour).  NaN rows are left out as invalid.

    Formulas (see the module's docstring): D_i = R_ref^-1 R_est, raw angle
    |D_i|; R_off = chordal L2 mean of the D_i; E_i = R_est R_off^-1 R_ref^-1;
    drift = least-squares slope of each unwrapped residual Euler angle over
    t_est, per minute; NEES = e_i^T (S_ref + S_est)^-1 e_i with e_i the
    rotation vector of E_i (radians) and S the 3x3 covariances, about the
    fixed axes (ROS), of independent errors.

    Parameters
    ----------
    t_ref, t_est : array_like, shape (N,), (M,)
        Stamps in seconds, any order; of samples with equal stamps in one
        source only the first is used (the others count as repeated_stamp).
    q_ref, q_est : array_like, shape (N, 4), (M, 4)
        Orientations (x, y, z, w) of the reference and the estimate in the
        same world frame; NaN rows are invalid samples.
    max_gap : float, optional
        Seconds (default 0.01): see Pairing.
    interpolate : bool, optional
        Slerp the reference at the estimate's stamps instead of pairing
        nearest samples.
    axes : str, optional
        Euler convention of every Euler angle reported (default 'sxyz').
    degrees : bool, optional
        Every angle (and drift per minute) in degrees instead of radians.
    cov_ref, cov_est : array_like, shape (N, 3, 3) or (N, 9), optional
        Rotational covariances in rad^2 about the fixed axes; with both, the
        NEES is computed (NaN for a pair where either is not available:
        -1 first entry, all zeros, NaN).
    normalize : bool, optional
        Accept quaternions whose norm is far from 1.

    Returns
    -------
    Comparison
        The pairs, what was left unpaired and why, and the statistics.

    Raises
    ------
    ConversionError
        For wrong shapes, non-finite stamps, a negative or
        non-finite max_gap, unknown axes, an invalid quaternion, no valid
        sample, no overlap in time, or no pair within max_gap.

    Examples
    --------
    >>> import numpy as np
    >>> import rotation_converter.core as rc
    >>> t = np.arange(0.0, 60.0, 0.1)
    >>> q_ref = rc.euler_to_quat(np.column_stack((0 * t, 0 * t, 0.05 * t)))
    >>> mount = rc.euler_to_quat((180, 0, -90), degrees=True)
    >>> c = rc.compare_orientations(t, q_ref, t, rc.quat_multiply(q_ref, mount), degrees=True)
    >>> c.pairs, c.offset.euler.round(6), round(c.raw.mean, 6)
    (600, array([180.,   0., -90.]), 180.0)

    """
    conv = euler_convention(axes)
    gap = float(max_gap)
    if not (math.isfinite(gap) and gap >= 0.0):
        raise ConversionError(f'max_gap must be a non-negative number of seconds, got {max_gap!r}')
    ref = _source('ref', t_ref, q_ref, cov_ref, normalize)
    est = _source('est', t_est, q_est, cov_est, normalize)
    if not len(ref.t) or not len(est.t):
        raise _no_pairs(ref, est, gap, math.inf, interpolate)
    pair = _pair_interpolated if interpolate else _pair_nearest
    t_pair_ref, q_pair_ref, c_pair_ref, est_index, unpaired, nearest_gap = pair(ref, est, gap)
    if not len(est_index):
        raise _no_pairs(ref, est, gap, nearest_gap, interpolate)
    t_pair_est, q_pair_est = est.t[est_index], est.q[est_index]
    relative = canonical_unit_quat(quat_multiply(quat_conjugate(q_pair_ref), q_pair_est))
    raw_angle = _angle(relative, degrees)
    offset = quat_mean(relative)
    residual_q = canonical_unit_quat(
        quat_multiply(
            quat_multiply(q_pair_est, quat_conjugate(offset)), quat_conjugate(q_pair_ref)
        )
    )
    residual_euler = quat_to_euler(residual_q, conv.name, degrees)
    residual_angle = _angle(residual_q, degrees)
    names = euler_angle_names(conv.name)
    residual = {name: statistics(residual_euler[:, i]) for i, name in enumerate(names)}
    residual['angle'] = statistics(residual_angle)
    slopes = _slope_per_minute(t_pair_est, unwrap_angles(residual_euler, degrees))
    axis, angle = quat_to_axis_angle(offset, degrees)
    nees = nees_stats = None
    if c_pair_ref is not None and est.cov is not None:
        nees = _nees(quat_to_rotation_vector(residual_q), c_pair_ref, est.cov[est_index])
        nees_stats = statistics(nees)
    return Comparison(
        axes=conv.name,
        degrees=degrees,
        unit='deg' if degrees else 'rad',
        angle_names=names,
        interpolate=interpolate,
        max_gap=gap,
        pairs=len(est_index),
        unpaired=unpaired,
        t_ref=t_pair_ref,
        t_est=t_pair_est,
        raw_angle=raw_angle,
        raw=statistics(raw_angle),
        offset=Offset(
            offset,
            quat_to_euler(offset, conv.name, degrees),
            axis,
            float(angle),
            residual['angle'].rmse,
        ),
        residual_euler=residual_euler,
        residual_angle=residual_angle,
        residual=residual,
        drift={name: float(s) for name, s in zip(names, slopes)},
        nees=nees,
        nees_stats=nees_stats,
    )
