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
The ~/convert service (rotation_converter_interfaces/srv/Convert) against the core.

One node subprocess for the module.  Also the rclpy equivalent of the
README's `ros2 service call /rotation_converter/convert ...` example.
"""

import itertools
import math

from node_helpers import Probe, start_node
import numpy as np
import pytest
from rotation_converter import core, messages

SERVICE = '/rotation_converter/convert'
CONVENTIONS = ['sxyz', 'rzyx', 'szxz', 'rxyx', 'ryzx', 'ZYX', 'rpy']
TOLERANCE = 1e-9
SERVICE_BATCH = 8


@pytest.fixture(scope='module')
def service(rclpy):
    from rotation_converter_interfaces.srv import Convert

    node = start_node(name='node_service')
    probe = Probe(rclpy, 'test_node_service', node)
    try:
        yield probe, probe.node.create_client(Convert, SERVICE), Convert
    finally:
        probe.close()
        node.close()


def request_for(Convert, representation, values, axes, degrees):
    request = Convert.Request(representation=representation, euler_axes=axes, degrees=degrees)
    if representation == 'quaternion':
        request.quaternion.x, request.quaternion.y, request.quaternion.z, request.quaternion.w = (
            values
        )
    elif representation == 'euler':
        request.euler.x, request.euler.y, request.euler.z = values
    elif representation == 'axis_angle':
        request.axis.x, request.axis.y, request.axis.z = values[:3]
        request.angle = values[3]
    elif representation == 'rotation_vector':
        request.rotation_vector.x, request.rotation_vector.y, request.rotation_vector.z = values
    else:
        request.matrix = [float(v) for v in values]
    return request


def inputs_of(reference):
    """Each representation's input numbers for one rotation (core.Representations)."""
    return {
        'quaternion': list(reference.quaternion),
        'euler': list(reference.euler),
        'axis_angle': list(reference.axis) + [reference.angle],
        'rotation_vector': list(reference.rotation_vector),
        'matrix': [v for row in reference.matrix for v in row],
    }


def response_values(response):
    return {
        'quaternion': [
            response.quaternion.x,
            response.quaternion.y,
            response.quaternion.z,
            response.quaternion.w,
        ],
        'euler': [response.euler.x, response.euler.y, response.euler.z],
        'axis': [response.axis.x, response.axis.y, response.axis.z],
        'angle': [response.angle],
        'rotation_vector': [
            response.rotation_vector.x,
            response.rotation_vector.y,
            response.rotation_vector.z,
        ],
        'matrix': list(response.matrix),
        'gimbal_lock': [response.gimbal_lock],
    }


def core_values(result):
    return {
        'quaternion': list(result.quaternion),
        'euler': list(result.euler),
        'axis': list(result.axis),
        'angle': [result.angle],
        'rotation_vector': list(result.rotation_vector),
        'matrix': [v for row in result.matrix for v in row],
        'gimbal_lock': [result.gimbal_lock],
    }


def test_readme_example_yaw_90_degrees(service):
    """
    Call the service as the README's example does: a 90 degree yaw, answered in degrees.

    `ros2 service call /rotation_converter/convert rotation_converter_interfaces/srv/Convert
    "{representation: quaternion, quaternion: {z: 0.7071068, w: 0.7071068}, degrees: true}"`.
    """
    probe, client, Convert = service
    request = Convert.Request(representation='quaternion', degrees=True)
    request.quaternion.z, request.quaternion.w = 0.7071068, 0.7071068
    response = probe.call(client, request)
    assert response.success and response.message == ''
    assert [response.euler.x, response.euler.y, response.euler.z] == pytest.approx(
        [0, 0, 90], abs=1e-5
    )
    assert [response.axis.x, response.axis.y, response.axis.z, response.angle] == pytest.approx(
        [0, 0, 1, 90], abs=1e-5
    )
    assert [response.rotation_vector.z] == pytest.approx([90], abs=1e-5)
    assert list(response.matrix) == pytest.approx([0, -1, 0, 1, 0, 0, 0, 0, 1], abs=1e-6)
    assert not response.gimbal_lock


def test_every_representation_pair_conventions_and_degrees(service):
    """Each input representation gives every output as the core does: several axes, both units."""
    probe, client, Convert = service
    rng = np.random.default_rng(4)
    quats = rng.normal(size=(3, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    rotations = [tuple(q) for q in quats] + [
        (0.0, 0.0, 0.0, 1.0),
        (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)),
    ]
    pending = []
    for q, axes, degrees in itertools.product(rotations, CONVENTIONS, (False, True)):
        reference = core.convert('quaternion', q, axes, degrees)
        for representation, values in inputs_of(reference).items():
            request = request_for(Convert, representation, values, axes, degrees)
            expected = core.convert(representation, values, axes, degrees)
            pending.append(((representation, q, axes, degrees), request, expected, reference))
    # In batches: the service queues (keep last, depth 10 by default) would drop a flood.
    responses = []
    for start in range(0, len(pending), SERVICE_BATCH):
        futures = [
            client.call_async(request)
            for _, request, _, _ in pending[start:start + SERVICE_BATCH]
        ]
        probe.spin_until(lambda: all(f.done() for f in futures), what=f'{len(futures)} answers')
        responses += [f.result() for f in futures]
    for (case, _, expected, reference), response in zip(pending, responses):
        assert response.success, (case, response.message)
        got = response_values(response)
        for name, values in core_values(expected).items():
            if name == 'gimbal_lock':
                assert got[name] == values, case
            else:
                assert got[name] == pytest.approx(values, abs=TOLERANCE), (case, name)
        # Any input of the same rotation gives the same rotation back.
        assert got['quaternion'] == pytest.approx(list(reference.quaternion), abs=1e-7), case
        assert got['matrix'] == pytest.approx(core_values(reference)['matrix'], abs=1e-7), case


def test_empty_euler_axes_means_the_node_parameter(service):
    probe, client, Convert = service
    request = request_for(Convert, 'quaternion', [0.1, 0.2, 0.3, 0.927361849549570], '', False)
    response = probe.call(client, request)
    assert response.success, response.message
    expected = core.convert('quaternion', [0.1, 0.2, 0.3, 0.927361849549570], 'sxyz')
    assert response_values(response)['euler'] == pytest.approx(list(expected.euler), abs=TOLERANCE)


BAD_REQUESTS = [
    ('unknown representation', 'spinor', [0.0] * 4, 'sxyz', 'unknown representation'),
    ('zero quaternion', 'quaternion', [0.0, 0.0, 0.0, 0.0], 'sxyz', 'not a rotation'),
    ('NaN quaternion', 'quaternion', [math.nan, 0.0, 0.0, 1.0], 'sxyz', 'NaN'),
    ('non-unit quaternion', 'quaternion', [0.0, 0.0, 0.0, 2.0], 'sxyz', 'norm'),
    ('huge quaternion', 'quaternion', [1e300, 1e300, 0.0, 1.0], 'sxyz', 'quaternion'),
    ('Inf Euler angle', 'euler', [math.inf, 0.0, 0.0], 'sxyz', 'NaN or Inf'),
    ('unknown axes', 'euler', [0.1, 0.2, 0.3], 'xyzzy', 'unknown Euler axes'),
    ('zero matrix', 'matrix', [0.0] * 9, 'sxyz', 'not a rotation'),
    ('reflection', 'matrix', [1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0], 'sxyz', 'reflection'),
    ('zero axis, nonzero angle', 'axis_angle', [0.0, 0.0, 0.0, 1.0], 'sxyz', 'axis'),
    ('NaN rotation vector', 'rotation_vector', [0.0, math.nan, 0.0], 'sxyz', 'NaN'),
]


@pytest.mark.parametrize(
    'what,representation,values,axes,needle', BAD_REQUESTS, ids=[b[0] for b in BAD_REQUESTS]
)
def test_bad_requests_fail_with_a_message(service, what, representation, values, axes, needle):
    probe, client, Convert = service
    request = Convert.Request(representation=representation, euler_axes=axes)
    if representation in ('quaternion', 'spinor'):
        request.quaternion.x, request.quaternion.y, request.quaternion.z, request.quaternion.w = (
            values
        )
    else:
        request = request_for(Convert, representation, values, axes, False)
    response = probe.call(client, request)
    assert not response.success, what
    assert needle in response.message, (what, response.message)
    assert list(response.matrix) == [0.0] * 9
    # And the service keeps serving.
    ok = probe.call(
        client, request_for(Convert, 'rotation_vector', [0.0, 0.0, 0.5], 'sxyz', False)
    )
    assert ok.success, ok.message


def test_request_and_response_layout_is_the_contract():
    """
    Check the Convert.srv layout.

    messages.convert_request_values reads a request in the order the core expects, the default
    Euler axes are sxyz, and the response has exactly the fields listed here.
    """
    from rotation_converter_interfaces.srv import Convert

    request = request_for(Convert, 'axis_angle', [0.0, 0.0, 1.0, 0.5], 'rzyx', True)
    assert messages.convert_request_values(request) == ('axis_angle', [0.0, 0.0, 1.0, 0.5])
    assert Convert.Request().euler_axes == 'sxyz'
    assert set(Convert.Response.get_fields_and_field_types()) == {
        'success',
        'message',
        'quaternion',
        'euler',
        'axis',
        'angle',
        'rotation_vector',
        'matrix',
        'gimbal_lock',
    }
