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

"""Named thresholds of the conversion core; docs/conventions.md documents each one."""

import math

__all__ = [
    'AXIS_MIN_NORM',
    'GIMBAL_LOCK_TOLERANCE',
    'MATRIX_ORTHONORMAL_TOLERANCE',
    'QUAT_MIN_NORM',
    'QUAT_NORM_TOLERANCE',
]

# A quaternion whose norm is within this of 1 is normalized silently (the tf2 rule
# rejects |norm^2 - 1| > 0.01, about the same); beyond it, it is rejected unless the
# caller passes normalize=True.
QUAT_NORM_TOLERANCE = 1e-2
# Below this norm a quaternion is "zero": rejected always, even with normalize=True.
QUAT_MIN_NORM = 1e-9
# A rotation axis shorter than this is "zero": accepted only with a zero angle.
AXIS_MIN_NORM = 1e-9
# A matrix is a rotation when its columns c0, c1, c2 satisfy |c0.c0 - 1|, |c1.c1 - 1|,
# |c0.c1| and |c0 x c1 - c2| (each entry) all at most this: orthonormal and right-handed
# (det = +1) to first order, so a reflection (det < 0) is never within it.
MATRIX_ORTHONORMAL_TOLERANCE = 1e-6
# The middle Euler angle is "at gimbal lock" when within this many radians of its
# singular value (+-pi/2 for Tait-Bryan, 0 or pi for proper Euler); to first order,
# |cos(middle)| (Tait-Bryan) or |sin(middle)| (proper) below it.  Zeroing the third
# angle there moves the rotation by at most twice this angle (2e-13 rad), so round
# trips stay below 1e-12; exact gimbal-lock inputs land within ~1e-16 of it.
GIMBAL_LOCK_TOLERANCE = 1e-13
# Below this rotation angle sin(theta/2)/theta is taken from its Taylor series.
SMALL_ANGLE = 1e-4

QUAT_NORM2_LOW = (1.0 - QUAT_NORM_TOLERANCE) ** 2
QUAT_NORM2_HIGH = (1.0 + QUAT_NORM_TOLERANCE) ** 2
QUAT_MIN_NORM2 = QUAT_MIN_NORM**2
PI = math.pi
HALF_PI = 0.5 * math.pi
