"""One rotation in every representation at once: what the CLI and the node's service return."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ._inputs import float64_values
from .axis_angle import axis_angle_to_quat, quat_to_axis_angle, rotvec_to_quat
from .conventions import DEFAULT_AXES, euler_convention
from .errors import ConversionError
from .euler import euler_to_quat, quat_to_euler
from .quaternion import matrix_to_quat, quat_canonical, quat_to_matrix

# Input representation -> number of values it takes (axis_angle: axis x, y, z then angle; matrix: row-major).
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
    """One rotation as quaternion (x, y, z, w), matrix, Euler angles, axis-angle and rotation vector."""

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
        """Plain JSON-ready dict with the keys of the CLI's --json output."""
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
    """Canonical quaternion (x, y, z, w) of one rotation given as ``representation`` and its values."""
    size = REPRESENTATION_SIZES.get(representation) if isinstance(representation, str) else None
    if size is None:
        raise ConversionError(
            f'unknown representation {representation!r}: expected one of {", ".join(REPRESENTATIONS)}'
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
        return axis_angle_to_quat(values[:3], float(values[3]), degrees)
    if representation == 'rotation_vector':
        return rotvec_to_quat(values, degrees)
    return matrix_to_quat(np.reshape(array, (3, 3)))


def all_representations(
    quat: Any, axes: str = DEFAULT_AXES, degrees: bool = False
) -> Representations:
    """Every representation of one rotation (x, y, z, w); Euler in ``axes``; ``degrees`` for Euler and angle."""
    conv = euler_convention(axes)
    q = quat_canonical(quat)
    if q.shape != (4,):
        raise ConversionError(
            f'all_representations takes one rotation (x, y, z, w), got shape {q.shape[:-1] + (4,)}'
        )
    euler, locked = quat_to_euler(q, conv.name, degrees, return_gimbal_lock=True)
    axis, angle = quat_to_axis_angle(q, degrees)
    return Representations(
        quaternion=tuple(q.tolist()),
        matrix=tuple(tuple(row) for row in quat_to_matrix(q).tolist()),
        euler=tuple(euler.tolist()),
        axes=conv.name,
        degrees=bool(degrees),
        axis=tuple(axis.tolist()),
        angle=float(angle),
        rotation_vector=tuple((axis * angle).tolist()),
        gimbal_lock=bool(locked),
    )


def convert(
    representation: str,
    values: Sequence[float],
    axes: str = DEFAULT_AXES,
    degrees: bool = False,
    *,
    normalize: bool = False,
) -> Representations:
    """Every representation of one rotation given as ``representation`` (see REPRESENTATION_SIZES)."""
    return all_representations(
        quat_from_representation(representation, values, axes, degrees, normalize=normalize),
        axes,
        degrees,
    )
