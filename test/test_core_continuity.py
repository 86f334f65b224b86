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

"""rotation_converter.core.continuity: unwrapped angles, quaternion sign continuity, in chunks."""

import math

import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_converter.core.continuity import quat_sign_continuity, unwrap_angles

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126


def _wrap(angles, turn):
    return (angles + turn / 2) % turn - turn / 2


@pytest.mark.parametrize('degrees', [False, True])
def test_unwrap_removes_jumps_and_keeps_the_rotation(degrees):
    turn = 360.0 if degrees else 2 * math.pi
    truth = np.column_stack(
        (np.linspace(0, 3 * turn, 500), np.linspace(0, -2 * turn, 500), np.zeros(500))
    )
    wrapped = _wrap(truth, turn)
    out = unwrap_angles(wrapped, degrees)
    np.testing.assert_allclose(out, truth, atol=1e-9)
    assert np.all(np.abs(np.diff(out, axis=0)) < turn / 2)
    np.testing.assert_allclose(_wrap(out, turn), wrapped, atol=1e-9)


def test_unwrap_in_chunks_equals_unwrap_at_once():
    rng = np.random.default_rng(1)
    truth = np.cumsum(rng.uniform(-1.0, 1.0, (1000, 3)), axis=0)
    wrapped = _wrap(truth, 2 * math.pi)
    whole = unwrap_angles(wrapped)
    parts, previous = [], None
    for start in range(0, 1000, 137):
        part = unwrap_angles(wrapped[start:][:137], previous=previous)
        previous = part[-1]
        parts.append(part)
    np.testing.assert_allclose(np.concatenate(parts), whole, atol=1e-12)


def test_unwrap_skips_nan_rows_and_does_not_modify_the_input():
    angles = np.array([[3.0, 0.0, 0.0], [np.nan, np.nan, np.nan], [-3.0, 0.0, 0.0]])
    before = angles.copy()
    out = unwrap_angles(angles)
    np.testing.assert_array_equal(angles, before)
    assert np.isnan(out[1]).all()
    assert out[2, 0] == pytest.approx(-3.0 + 2 * math.pi)


def test_unwrap_first_row_moves_to_previous():
    out = unwrap_angles(np.array([[-3.1, 0.0, 0.0]]), previous=np.array([3.1, 0.0, 0.0]))
    assert out[0, 0] == pytest.approx(-3.1 + 2 * math.pi)


def test_sign_continuity_flips_to_follow_the_previous_row():
    rng = np.random.default_rng(2)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    steps = np.cumsum(rng.normal(scale=0.01, size=(200, 4)), axis=0) + np.array(
        [0.0, 0.0, 0.0, 1.0]
    )
    smooth = steps / np.linalg.norm(steps, axis=1, keepdims=True)
    flipped = smooth * rng.choice([-1.0, 1.0], size=(200, 1))
    before = flipped.copy()
    out = quat_sign_continuity(flipped)
    np.testing.assert_array_equal(flipped, before)
    assert np.all(np.einsum('ij,ij->i', out[1:], out[:-1]) >= 0)
    np.testing.assert_allclose(np.abs(out), np.abs(smooth))
    assert np.all(
        np.einsum('ij,ij->i', quat_sign_continuity(q)[1:], quat_sign_continuity(q)[:-1]) >= 0
    )


def test_sign_continuity_with_previous_and_nan_rows():
    q = np.array([[0.0, 0.0, 0.0, -1.0], [np.nan] * 4, [0.0, 0.0, 0.1, -0.995]])
    out = quat_sign_continuity(q, previous=np.array([0.0, 0.0, 0.0, 1.0]))
    assert out[0, 3] == 1.0 and out[2, 3] == pytest.approx(0.995)
    assert np.isnan(out[1]).all()


def test_one_quaternion_is_a_series_of_one_and_keeps_its_shape():
    # Streaming one sample at a time: (4,) in, (4,) out, the sign chosen against previous.
    out = quat_sign_continuity((0.0, 0.0, -0.6, -0.8), previous=(0.0, 0.0, 0.6, 0.8))
    assert out.shape == (4,) and out.tolist() == [0.0, 0.0, 0.6, 0.8]
    assert quat_sign_continuity([(0.0, 0.0, -0.6, -0.8)]).shape == (1, 4)
    with pytest.raises(rc.ConversionError, match=r'\(N, 4\) or \(4,\)'):
        quat_sign_continuity(np.zeros((2, 2, 4)))


def test_unwrap_names_bad_input():
    with pytest.raises(rc.ConversionError, match='not numeric'):
        unwrap_angles(['a', 'b'])
    with pytest.raises(rc.ConversionError, match=r'\(N,\) or \(N, k\)'):
        unwrap_angles(np.zeros((2, 2, 2)))
