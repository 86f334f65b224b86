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

"""Test helpers: scipy as the independent oracle, and a rotation-space error metric."""

import warnings

import numpy as np
import rotation_converter.core as rc
from scipy.spatial.transform import Rotation

# 24 axes strings -> scipy's spelling (lowercase extrinsic, uppercase intrinsic).
SCIPY_SEQ = {name: (name[1:] if name[0] == 's' else name[1:].upper()) for name in rc.AXES_STRINGS}
ROUND_TRIP_TOLERANCE = 1e-12


def unit(v):
    """Return ``v`` (a quaternion or a vector) divided by its norm."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def rotation_distance(q1, q2):
    """Angle (rad) of the rotation between quaternions (x, y, z, w), computed by scipy."""
    return (
        Rotation.from_quat(np.asarray(q1)).inv() * Rotation.from_quat(np.asarray(q2))
    ).magnitude()


def random_quats(n, seed):
    """Draw ``n`` unit quaternions uniformly over SO(3), seeded."""
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def scipy_euler(q, axes):
    """
    Return scipy's Euler angles of quaternions for one of the core's axes strings.

    Scipy's gimbal lock warnings are silenced.
    """
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        return Rotation.from_quat(q).as_euler(SCIPY_SEQ[axes])


def angle_difference(a, b):
    """Elementwise |a - b| modulo 2 pi."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))
