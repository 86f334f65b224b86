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
The conversion core: every rotation representation, numpy only, no ROS.

Conventions: quaternions are (x, y, z, w) as in geometry_msgs; matrices act
on column vectors (v' = R v); Euler angles are in the order of the axes
string (default 'sxyz': roll, pitch, yaw about fixed axes, R = Rz Ry Rx);
angles are radians unless degrees=True.

Types of results: every function takes one item (shape (n,), however it is
written: a tuple or list of floats or ints, numpy scalars, an array) or a
batch (..., n), and returns numpy float64 arrays of the same leading shape.
A value that is one number per item (an axis-angle's angle, a gimbal-lock
flag) is a Python float or bool for one item and an array of the batch's
shape for a batch.  Several values come as a NamedTuple (AxisAngle,
EulerWithGimbalLock, EulerCovariance, ...); no flag changes what is returned.

Rotation vectors: every function says ``rotation_vector``; the older
``rotvec`` names are aliases of the same functions for one release
(ROTVEC_ALIASES: old name -> function).
"""

from .axis_angle import (
    axis_angle_to_euler,
    axis_angle_to_matrix,
    axis_angle_to_quat,
    axis_angle_to_rotation_vector,
    AxisAngle,
    euler_to_axis_angle,
    euler_to_rotation_vector,
    euler_to_rotvec,
    matrix_to_axis_angle,
    matrix_to_rotation_vector,
    matrix_to_rotvec,
    quat_to_axis_angle,
    quat_to_rotation_vector,
    quat_to_rotvec,
    rotation_vector_to_axis_angle,
    rotation_vector_to_euler,
    rotation_vector_to_matrix,
    rotation_vector_to_quat,
    ROTVEC_ALIASES,
    rotvec_to_euler,
    rotvec_to_matrix,
    rotvec_to_quat,
)
from .combine import quat_angle, quat_mean, quat_relative, quat_slerp, quat_slerp_at
from .compare import (
    compare_orientations,
    Comparison,
    DEFAULT_MAX_GAP,
    Offset,
    Statistics,
    statistics,
    UNPAIRED_REASONS,
)
from .continuity import quat_sign_continuity, unwrap_angles
from .conventions import (
    ALIASES,
    AXES_STRINGS,
    CONVENTIONS,
    DEFAULT_AXES,
    euler_angle_names,
    euler_convention,
    EulerConvention,
)
from .covariance import (
    covariance_available,
    COVARIANCE_GIMBAL_TOLERANCE,
    euler_covariance,
    euler_covariance_with_gimbal_lock,
    EulerCovariance,
    EulerCovarianceWithGimbalLock,
    INTERPRETATIONS,
)
from .errors import ConversionError
from .euler import (
    euler_to_euler,
    euler_to_matrix,
    euler_to_quat,
    EulerWithGimbalLock,
    gimbal_lock,
    matrix_to_euler,
    quat_to_euler,
    quat_to_euler_with_gimbal_lock,
)
from .quaternion import (
    matrix_to_quat,
    quat_canonical,
    quat_conjugate,
    quat_inverse,
    quat_multiply,
    quat_normalize,
    quat_to_matrix,
)
from .represent import (
    all_representations,
    convert,
    quat_from_representation,
    REPRESENTATIONS,
    Representations,
)
from .tolerances import (
    AXIS_MIN_NORM,
    GIMBAL_LOCK_TOLERANCE,
    MATRIX_ORTHONORMAL_TOLERANCE,
    QUAT_MIN_NORM,
    QUAT_NORM_TOLERANCE,
)

__all__ = [
    'ALIASES',
    'AXES_STRINGS',
    'AxisAngle',
    'AXIS_MIN_NORM',
    'Comparison',
    'CONVENTIONS',
    'COVARIANCE_GIMBAL_TOLERANCE',
    'ConversionError',
    'DEFAULT_AXES',
    'DEFAULT_MAX_GAP',
    'EulerConvention',
    'EulerCovariance',
    'EulerCovarianceWithGimbalLock',
    'EulerWithGimbalLock',
    'GIMBAL_LOCK_TOLERANCE',
    'INTERPRETATIONS',
    'MATRIX_ORTHONORMAL_TOLERANCE',
    'Offset',
    'QUAT_MIN_NORM',
    'QUAT_NORM_TOLERANCE',
    'REPRESENTATIONS',
    'ROTVEC_ALIASES',
    'Representations',
    'Statistics',
    'UNPAIRED_REASONS',
    'all_representations',
    'axis_angle_to_euler',
    'axis_angle_to_matrix',
    'axis_angle_to_quat',
    'axis_angle_to_rotation_vector',
    'compare_orientations',
    'convert',
    'covariance_available',
    'euler_angle_names',
    'euler_convention',
    'euler_covariance',
    'euler_covariance_with_gimbal_lock',
    'euler_to_axis_angle',
    'euler_to_euler',
    'euler_to_matrix',
    'euler_to_quat',
    'euler_to_rotation_vector',
    'euler_to_rotvec',
    'gimbal_lock',
    'matrix_to_axis_angle',
    'matrix_to_euler',
    'matrix_to_quat',
    'matrix_to_rotation_vector',
    'matrix_to_rotvec',
    'quat_angle',
    'quat_canonical',
    'quat_conjugate',
    'quat_from_representation',
    'quat_inverse',
    'quat_mean',
    'quat_multiply',
    'quat_normalize',
    'quat_relative',
    'quat_sign_continuity',
    'quat_slerp',
    'quat_slerp_at',
    'quat_to_axis_angle',
    'quat_to_euler',
    'quat_to_euler_with_gimbal_lock',
    'quat_to_matrix',
    'quat_to_rotation_vector',
    'quat_to_rotvec',
    'rotation_vector_to_axis_angle',
    'rotation_vector_to_euler',
    'rotation_vector_to_matrix',
    'rotation_vector_to_quat',
    'rotvec_to_euler',
    'rotvec_to_matrix',
    'rotvec_to_quat',
    'statistics',
    'unwrap_angles',
]
