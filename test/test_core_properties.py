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

"""Property tests (hypothesis): round trips in every direction stay exact in rotation space."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
import rotation_converter.core as rc
from rotation_oracle import angle_difference, rotation_distance, ROUND_TRIP_TOLERANCE, unit

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

components = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False)
quats = st.tuples(components, components, components, components).filter(
    lambda q: math.hypot(*q) > 1e-3
)
angles = st.floats(min_value=-math.pi, max_value=math.pi, allow_nan=False)
axes_strings = st.sampled_from(rc.AXES_STRINGS)
# Angles that land on or next to a singular middle value, where bugs live.
middles = st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]).flatmap(
    lambda m: st.sampled_from([m, m + 1e-9, m - 1e-9, m + 1e-14, m - 1e-14, m + 0.3])
)


@settings(max_examples=400, deadline=None)
@given(quats, axes_strings)
def test_quat_euler_quat(q, axes):
    q = unit(q)
    assert (
        rotation_distance(q, rc.euler_to_quat(rc.quat_to_euler(q, axes), axes))
        < ROUND_TRIP_TOLERANCE
    )


@settings(max_examples=400, deadline=None)
@given(angles, middles, angles, axes_strings)
def test_euler_quat_euler_is_the_same_rotation(a, b, c, axes):
    q = rc.euler_to_quat((a, b, c), axes)
    out, locked = rc.quat_to_euler_with_gimbal_lock(q, axes)
    assert rotation_distance(q, rc.euler_to_quat(out, axes)) < ROUND_TRIP_TOLERANCE
    if locked:
        assert out[2] == 0.0
    m = rc.euler_to_matrix((a, b, c), axes)
    assert (
        rotation_distance(q, rc.euler_to_quat(rc.matrix_to_euler(m, axes), axes))
        < ROUND_TRIP_TOLERANCE
    )


@settings(max_examples=400, deadline=None)
@given(quats)
def test_quat_matrix_quat(q):
    q = unit(q)
    back = rc.matrix_to_quat(rc.quat_to_matrix(q))
    assert rotation_distance(q, back) < ROUND_TRIP_TOLERANCE
    assert back[3] >= 0.0


@settings(max_examples=400, deadline=None)
@given(quats)
def test_quat_axis_angle_quat_and_rotvec(q):
    q = unit(q)
    axis, angle = rc.quat_to_axis_angle(q)
    assert 0.0 <= angle <= math.pi
    assert rotation_distance(q, rc.axis_angle_to_quat(axis, angle)) < ROUND_TRIP_TOLERANCE
    back = rc.rotation_vector_to_quat(rc.quat_to_rotation_vector(q))
    assert rotation_distance(q, back) < ROUND_TRIP_TOLERANCE
    m = rc.quat_to_matrix(q)
    axis_m, angle_m = rc.matrix_to_axis_angle(m)
    assert rotation_distance(q, rc.axis_angle_to_quat(axis_m, angle_m)) < ROUND_TRIP_TOLERANCE


@settings(max_examples=300, deadline=None)
@given(
    st.tuples(angles, angles, angles).filter(lambda r: 1e-300 < math.hypot(*r) < math.pi - 1e-6)
)
def test_rotvec_quat_rotvec_is_identity_inside_the_ball_of_radius_pi(r):
    np.testing.assert_allclose(
        rc.quat_to_rotation_vector(rc.rotation_vector_to_quat(r)), r, rtol=1e-12, atol=1e-15
    )


@settings(max_examples=200, deadline=None)
@given(st.lists(quats, min_size=1, max_size=20), axes_strings)
def test_batch_equals_single_items(qs, axes):
    batch = rc.quat_to_euler(np.array(qs), axes, normalize=True)
    for row, q in enumerate(qs):
        # compared modulo 2 pi: at the +-pi branch cut a 1-ulp difference may land on either side
        assert (
            angle_difference(rc.quat_to_euler(q, axes, normalize=True), batch[row]).max() <= 1e-15
        )
