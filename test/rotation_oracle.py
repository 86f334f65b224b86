"""Test helpers: scipy as the independent oracle, and a rotation-space error metric."""

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

import rotation_converter.core as rc

# 24 axes strings -> scipy's spelling (lowercase extrinsic, uppercase intrinsic).
SCIPY_SEQ = {name: (name[1:] if name[0] == 's' else name[1:].upper()) for name in rc.AXES_STRINGS}
ROUND_TRIP_TOLERANCE = 1e-12


def rotation_distance(q1, q2):
    """Angle (rad) of the rotation between quaternions (x, y, z, w), computed by scipy."""
    return (
        Rotation.from_quat(np.asarray(q1)).inv() * Rotation.from_quat(np.asarray(q2))
    ).magnitude()


def random_quats(n, seed):
    """n unit quaternions drawn uniformly over SO(3), seeded."""
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def scipy_euler(q, axes):
    """scipy's Euler angles of quaternions for one of our axes strings (gimbal warnings silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        return Rotation.from_quat(q).as_euler(SCIPY_SEQ[axes])


def angle_difference(a, b):
    """Elementwise |a - b| modulo 2 pi."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))
