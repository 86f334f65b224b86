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
Without rotation_converter_interfaces the node still converts to the standard-typed outputs.

The node runs from its entry point with a sitecustomize (on PYTHONPATH) whose
meta-path finder makes ``rotation_converter_interfaces`` unimportable, as on a
machine where that package was never built.
"""

import os

from node_helpers import node_and_probe
import pytest
from rotation_converter import core

BLOCKER = '''
import sys


class _BlockInterfaces:
    """Pretend rotation_converter_interfaces is not installed."""

    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == 'rotation_converter_interfaces':
            raise ModuleNotFoundError(f'No module named {name!r}', name=name)
        return None


sys.meta_path.insert(0, _BlockInterfaces())
'''
QUAT = (0.0, 0.6, 0.0, 0.8)


@pytest.fixture(scope='module')
def node_without_interfaces(rclpy, tmp_path_factory):
    site = tmp_path_factory.mktemp('no_interfaces')
    (site / 'sitecustomize.py').write_text(BLOCKER)
    pythonpath = os.pathsep.join(filter(None, [str(site), os.environ.get('PYTHONPATH')]))
    env = {'PYTHONPATH': pythonpath}
    with node_and_probe(rclpy, env=env, name='node_no_interfaces') as (node, probe):
        yield probe, node


def test_standard_outputs_still_work(node_without_interfaces):
    from geometry_msgs.msg import PoseStamped, QuaternionStamped, Vector3Stamped

    probe, _ = node_without_interfaces
    pose = probe.publisher(PoseStamped, 'pose')
    vector = probe.publisher(Vector3Stamped, 'vector')
    euler = probe.collect(Vector3Stamped, '/pose/euler')
    vector_quaternion = probe.collect(QuaternionStamped, '/vector/quaternion')
    probe.wait_connected([pose, vector], [euler, vector_quaternion])
    msg = PoseStamped()
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = QUAT
    pose.publish(msg)
    v = euler.wait_count(probe, 1)[0].vector
    assert [v.x, v.y, v.z] == pytest.approx(list(core.quat_to_euler(QUAT)))
    rotvec = Vector3Stamped()
    rotvec.vector.y = 0.5
    vector.publish(rotvec)
    q = vector_quaternion.wait_count(probe, 1)[0].quaternion
    expected = core.rotation_vector_to_quat((0.0, 0.5, 0.0))
    assert [q.x, q.y, q.z, q.w] == pytest.approx(list(expected))


def test_axis_angle_and_service_are_skipped_with_one_error(node_without_interfaces):
    probe, node = node_without_interfaces
    probe.spin_until(
        lambda: '/pose/euler' in dict(probe.node.get_topic_names_and_types()),
        what='the node to publish /pose/euler',
    )
    graph = dict(probe.node.get_topic_names_and_types())
    assert not any(name.endswith('/axis_angle') for name in graph), graph
    services = dict(probe.node.get_service_names_and_types())
    assert '/rotation_converter/convert' not in services
    assert (
        '/rotation_converter/get_parameters' in services
    )  # the node is up; only convert is missing
    output = node.output()
    assert output.count('rotation_converter_interfaces is not importable') == 1, output
    assert 'colcon build' in output and output.count('[ERROR]') == 1, output
