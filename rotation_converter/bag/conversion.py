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
Chunk conversion: raw rotations of a series to the requested representation, through the core only.

One numpy call per chunk and representation; invalid samples (NaN, Inf,
zero or non-unit quaternions) come out as NaN rows and are counted.  With
``covariance``, core.euler_covariance propagates the rotational covariance
of each chunk to the Euler angles (NaN where not available, inf variances at
gimbal lock; see docs/conventions.md).
``--unwrap`` state (the last row of each series) is carried across chunks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .reading import Rows, SeriesKey
from .. import core
from ..core.continuity import quat_sign_continuity, unwrap_angles
from ..messages.vocabulary import QUATERNION
# The shared names, under the names the bag tool's modules import from here.
from ..messages.vocabulary import REPRESENTATIONS as TARGETS  # noqa: F401
from ..messages.vocabulary import VECTOR_INPUTS  # noqa: F401

QUATERNION_COLUMNS = ('qx', 'qy', 'qz', 'qw')
AXIS_ANGLE_COLUMNS = ('axis_x', 'axis_y', 'axis_z', 'angle')
ROTATION_VECTOR_COLUMNS = ('rotation_vector_x', 'rotation_vector_y', 'rotation_vector_z')
MATRIX_COLUMNS = tuple(f'm{row}{col}' for row in range(3) for col in range(3))
STD_SUFFIX = '_std'
EULER_ANGLES = 3


@dataclass(frozen=True)
class Options:
    """
    How to convert: target representation, Euler axes, units, continuity and input interpretation.

    ``degrees`` applies to Euler angles, angles and rotation vectors, in and
    out (as in ``rotation_converter convert``); ``vector_input`` says what
    Vector3 topics hold; ``normalize`` accepts quaternions whose norm is far from 1;
    ``covariance`` adds the Euler angles' covariance and standard deviations
    where the type carries one, read per ``covariance_interpretation``
    (fixed_axes, body_axes or rpy, as core.euler_covariance).
    """

    to: str = 'euler'
    axes: str = core.DEFAULT_AXES
    degrees: bool = False
    unwrap: bool = False
    normalize: bool = False
    vector_input: Optional[str] = None
    covariance: bool = False
    covariance_interpretation: str = 'fixed_axes'


def std_columns(options: Options) -> tuple[str, ...]:
    """
    Names of the standard-deviation columns, or none without ``covariance``.

    '<angle name>_std': roll_std, pitch_std, yaw_std for sxyz.
    """
    if not options.covariance:
        return ()
    return tuple(name + STD_SUFFIX for name in core.euler_angle_names(options.axes))


def value_columns(options: Options) -> tuple[str, ...]:
    """Names of the value columns of ``options.to`` (Euler: the angle names of the axes)."""
    if options.to == 'euler':
        return tuple(core.euler_angle_names(options.axes))
    return {
        'axis_angle': AXIS_ANGLE_COLUMNS,
        'rotation_vector': ROTATION_VECTOR_COLUMNS,
        'quaternion': QUATERNION_COLUMNS,
        'matrix': MATRIX_COLUMNS,
    }[options.to]


@dataclass(frozen=True)
class Converted:
    """
    One chunk of one series after conversion.

    ``euler`` and ``gimbal_lock`` are set for Euler output or when asked for;
    ``axis`` and ``angle`` (for AxisAngleStamped, in the units of ``degrees``) only when asked for;
    ``covariance`` (N, 3, 3) and ``std`` (N, 3) of the Euler angles, in their
    units (squared), with --covariance (NaN when the series has none or it is
    not available, inf variances at gimbal lock).
    """

    rows: Rows
    values: np.ndarray
    bad: np.ndarray
    gimbal_lock: Optional[np.ndarray]
    euler: Optional[np.ndarray]
    axis: Optional[np.ndarray]
    angle: Optional[np.ndarray]
    covariance: Optional[np.ndarray] = None
    std: Optional[np.ndarray] = None


@dataclass
class Converter:
    """Converts chunks of every series, keeping each series' last row for --unwrap."""

    options: Options
    _last_euler: dict[SeriesKey, np.ndarray] = field(default_factory=dict)
    _last_quat: dict[SeriesKey, np.ndarray] = field(default_factory=dict)

    def quaternions(self, rows: Rows) -> np.ndarray:
        """Return a chunk as canonical unit quaternions, shape (N, 4); NaN rows where invalid."""
        opts = self.options
        if rows.source.kind == QUATERNION:
            return core.quat_canonical(rows.values, normalize=opts.normalize, invalid='nan')
        if opts.vector_input == 'euler':
            return core.euler_to_quat(rows.values, opts.axes, opts.degrees, invalid='nan')
        return core.rotation_vector_to_quat(rows.values, opts.degrees, invalid='nan')

    def convert(
        self, rows: Rows, *, want_euler: bool = False, want_axis_angle: bool = False
    ) -> Converted:
        """Convert one chunk of one series to ``options.to`` (and Euler/axis-angle when wanted)."""
        opts = self.options
        quat = self.quaternions(rows)
        bad = ~np.isfinite(quat).all(axis=1)
        euler = locked = axis = angle = None
        if opts.to == 'euler' or want_euler:
            euler, locked = core.quat_to_euler_with_gimbal_lock(
                quat, opts.axes, opts.degrees, invalid='nan'
            )
            if opts.unwrap and len(euler):
                euler = unwrap_angles(euler, opts.degrees, previous=self._last_euler.get(rows.key))
                self._remember(self._last_euler, rows.key, euler)
        covariance = std = None
        if opts.covariance:
            covariance, std = self.euler_covariance(rows, quat)
        if want_axis_angle:
            axis, angle = core.quat_to_axis_angle(quat, opts.degrees, invalid='nan')
        if opts.to == 'euler':
            values = euler
        elif opts.to == 'axis_angle':
            values = np.column_stack(core.quat_to_axis_angle(quat, opts.degrees, invalid='nan'))
        elif opts.to == 'rotation_vector':
            values = core.quat_to_rotation_vector(quat, opts.degrees, invalid='nan')
        elif opts.to == 'quaternion':
            values = quat
            if opts.unwrap and len(quat):
                values = quat_sign_continuity(quat, previous=self._last_quat.get(rows.key))
                self._remember(self._last_quat, rows.key, values)
        else:
            values = core.quat_to_matrix(quat, invalid='nan').reshape(-1, 9)
        return Converted(rows, values, bad, locked, euler, axis, angle, covariance, std)

    def euler_covariance(self, rows: Rows, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """
        Return (covariance (N, 3, 3), standard deviations (N, 3)) of the chunk's Euler angles.

        In the angles' units (squared for the covariance).
        """
        opts = self.options
        if rows.covariance is None:
            covariance = np.full((len(quat), EULER_ANGLES, EULER_ANGLES), np.nan)
        else:
            _angles, covariance = core.euler_covariance(
                quat,
                rows.covariance,
                opts.axes,
                opts.degrees,
                interpretation=opts.covariance_interpretation,
                invalid='nan',
            )
        with np.errstate(invalid='ignore'):
            std = np.sqrt(np.diagonal(covariance, axis1=-2, axis2=-1))
        return covariance, std

    @staticmethod
    def _remember(store: dict, key: SeriesKey, values: np.ndarray) -> None:
        finite = np.flatnonzero(np.isfinite(values).all(axis=1))
        if finite.size:
            store[key] = values[finite[-1]].copy()
