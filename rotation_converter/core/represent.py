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

"""One rotation in every representation at once: what the CLI and the node's service return."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ._inputs import float64_values
from .axis_angle import axis_angle_to_quat, quat_to_axis_angle, rotation_vector_to_quat
from .conventions import DEFAULT_AXES, euler_convention
from .errors import ConversionError
from .euler import euler_to_quat, quat_to_euler_with_gimbal_lock
from .quaternion import matrix_to_quat, quat_canonical, quat_to_matrix

__all__ = [
    'REPRESENTATIONS',
    'REPRESENTATION_SIZES',
    'Representations',
    'all_representations',
    'convert',
    'quat_from_representation',
]

# Input representation -> how many numbers it takes (axis_angle: axis x, y, z then the angle;
# matrix: row-major).
REPRESENTATION_SIZES: dict[str, int] = {
    'quaternion': 4,
    'euler': 3,
    'axis_angle': 4,
    'rotation_vector': 3,
    'matrix': 9,
}
REPRESENTATIONS: tuple[str, ...] = tuple(REPRESENTATION_SIZES)


@dataclass(frozen=True)
class Representations:
    """
    One rotation in every representation, as Python floats and tuples.

    ``quaternion`` (x, y, z, w) is canonical (w >= 0); ``matrix`` is three
    rows; ``euler`` is in the order of ``axes``; ``euler`` and ``angle`` are
    in degrees when ``degrees``, as is the length of ``rotation_vector``;
    ``gimbal_lock`` tells whether the third Euler angle was set to 0.
    """

    quaternion: tuple[float, float, float, float]
    matrix: tuple[tuple[float, float, float], ...]
    euler: tuple[float, float, float]
    axes: str
    degrees: bool
    axis: tuple[float, float, float]
    angle: float
    rotation_vector: tuple[float, float, float]
    gimbal_lock: bool

    def as_dict(self) -> dict[str, Any]:
        """Return a plain JSON-ready dict with the keys of the command line's --json output."""
        return {
            'quaternion': list(self.quaternion),
            'matrix': [list(row) for row in self.matrix],
            'euler': list(self.euler),
            'axes': self.axes,
            'degrees': self.degrees,
            'axis': list(self.axis),
            'angle': self.angle,
            'rotation_vector': list(self.rotation_vector),
            'gimbal_lock': self.gimbal_lock,
        }


def quat_from_representation(
    representation: str,
    values: Sequence[float],
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    normalize: bool = False,
) -> np.ndarray:
    """
    Convert one rotation given as ``representation`` and its numbers to a quaternion.

    Parameters
    ----------
    representation : {'quaternion', 'euler', 'axis_angle', 'rotation_vector', 'matrix'}
        What ``values`` are.
    values : sequence of float
        4 numbers x, y, z, w; 3 Euler angles in the order of ``axes``; 4
        numbers axis x, y, z and the angle; 3 rotation-vector components;
        or 9 matrix entries, row-major.
    axes : str, optional
        The Euler convention of Euler input, default 'sxyz'.
    degrees : bool, optional
        Euler angles, the axis-angle angle and the rotation vector's length
        are in degrees.
    normalize : bool, optional
        Accept a quaternion whose norm is far from 1.

    Returns
    -------
    numpy.ndarray of float64, shape (4,)
        The canonical unit quaternion (x, y, z, w), w >= 0.

    Raises
    ------
    ConversionError
        For an unknown representation, the wrong count of numbers, and
        values that are not a valid rotation.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> print(rc.quat_from_representation('euler', [0, 0, 90], degrees=True).round(6))
    [0.       0.       0.707107 0.707107]

    """
    size = REPRESENTATION_SIZES.get(representation) if isinstance(representation, str) else None
    if size is None:
        raise ConversionError(
            f'unknown representation {representation!r}: '
            f'expected one of {", ".join(REPRESENTATIONS)}'
        )
    array = float64_values(values, representation)
    if array.shape != (size,):
        raise ConversionError(
            f'{representation} takes {size} numbers, got shape {array.shape}: {values!r}'
        )
    values = array.tolist()
    if representation == 'quaternion':
        return quat_canonical(values, normalize=normalize)
    if representation == 'euler':
        return euler_to_quat(values, axes, degrees)
    if representation == 'axis_angle':
        return axis_angle_to_quat(values[:3], values[3], degrees)
    if representation == 'rotation_vector':
        return rotation_vector_to_quat(values, degrees)
    return matrix_to_quat(np.reshape(array, (3, 3)))


def all_representations(
    quat: Any, axes: str = DEFAULT_AXES, degrees: bool = False
) -> Representations:
    """
    Express one rotation (x, y, z, w) in every representation.

    Parameters
    ----------
    quat : array_like, shape (4,)
        One rotation as a quaternion (x, y, z, w), within
        QUAT_NORM_TOLERANCE of unit norm.
    axes : str, optional
        The Euler convention of the Euler angles, default 'sxyz'.
    degrees : bool, optional
        Euler angles, the angle and the rotation vector's length in degrees.

    Returns
    -------
    Representations
        Python floats and tuples, ready for JSON (``as_dict()``) or a
        message.

    Raises
    ------
    ConversionError
        For a batch, an unknown axes string or an invalid quaternion.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> result = rc.all_representations((0, 0, 0.6, 0.8), degrees=True)
    >>> result.axis, round(result.angle, 6), result.gimbal_lock
    ((0.0, 0.0, 1.0), 73.739795, False)

    """
    conv = euler_convention(axes)
    q = quat_canonical(quat)
    if q.shape != (4,):
        raise ConversionError(
            f'all_representations takes one rotation (x, y, z, w), got shape {q.shape[:-1] + (4,)}'
        )
    euler, locked = quat_to_euler_with_gimbal_lock(q, conv.name, degrees)
    axis, angle = quat_to_axis_angle(q, degrees)
    return Representations(
        quaternion=tuple(q.tolist()),
        matrix=tuple(tuple(row) for row in quat_to_matrix(q).tolist()),
        euler=tuple(euler.tolist()),
        axes=conv.name,
        degrees=bool(degrees),
        axis=tuple(axis.tolist()),
        angle=angle,
        rotation_vector=tuple((axis * angle).tolist()),
        gimbal_lock=locked,
    )


def convert(
    representation: str,
    values: Sequence[float],
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    normalize: bool = False,
) -> Representations:
    """
    Express one rotation, given as ``representation`` and its numbers, in every representation.

    Parameters
    ----------
    representation, values, axes, degrees, normalize
        As quat_from_representation; ``axes`` and ``degrees`` apply to the
        input and to the output.

    Returns
    -------
    Representations
        As all_representations.

    Raises
    ------
    ConversionError
        As quat_from_representation.

    Examples
    --------
    >>> import rotation_converter.core as rc
    >>> rc.convert('quaternion', [0, 0, 0.7071068, 0.7071068], degrees=True).euler
    (0.0, 0.0, 90.0)
    >>> rc.convert('euler', [10, 20, 30], 'rzyx', degrees=True).as_dict()['axes']
    'rzyx'

    """
    return all_representations(
        quat_from_representation(representation, values, axes, degrees, normalize=normalize),
        axes,
        degrees,
    )
