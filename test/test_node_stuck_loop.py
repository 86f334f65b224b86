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
The reply to a parameter change waits for the hot loop, and fails when the loop is stuck.

In-process, with real rclpy: the node's hot loop runs on its thread; a
subscription of the loop whose callback blocks until released makes it
stuck, as a callback that never returns would.
"""

import threading

import pytest


@pytest.fixture
def node_with_loop(rclpy, monkeypatch):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rotation_converter.ros import node as node_module
    from rotation_converter.ros.hot_loop import running

    monkeypatch.setattr(node_module, 'ADOPT_TIMEOUT_S', 1.0)  # the test need not wait 5 s
    # qos reliable: the default inputs are subscribed at once, without a publisher.
    node = node_module.RotationConverter(parameter_overrides=[Parameter('qos', value='reliable')])
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        with running(node.hot_loop):
            yield node, executor
    finally:
        node.destroy_node()


def test_the_reply_waits_until_the_loop_has_taken_the_new_values(node_with_loop):
    node, _ = node_with_loop
    from rclpy.parameter import Parameter

    for value in ('rzyx', 'sxyz', 'rxyz'):
        before = node.hot_loop.generation
        (result,) = node.set_parameters([Parameter('euler_axes', value=value)])
        assert result.successful, result.reason
        assert node.hot_loop.generation > before  # new converters were handed over
        # In force: the loop uses nothing older than what the change handed it.
        assert node.hot_loop.adopted == node.hot_loop.generation


def test_a_stuck_loop_fails_the_change_and_the_old_values_stay(node_with_loop, rclpy):
    from geometry_msgs.msg import PoseStamped
    from rclpy.parameter import Parameter
    from rotation_converter.ros.hot_loop import HotEntry

    node, _ = node_with_loop
    release, entered = threading.Event(), threading.Event()

    def stuck(raw):
        entered.set()
        release.wait()

    subscription = node.create_subscription(
        PoseStamped, 'stuck_loop', stuck, 10, callback_group=node.hot_loop.group, raw=True
    )
    node.hot_loop.replace([HotEntry(subscription, stuck)])
    publisher = node.create_publisher(PoseStamped, 'stuck_loop', 10)
    try:
        while not entered.wait(0.05):
            publisher.publish(PoseStamped())
        (result,) = node.set_parameters([Parameter('degrees', value=True)])
        assert not result.successful
        assert 'did not take the new values within 1.0 s' in result.reason, result.reason
        assert node.get_parameter('degrees').value is False
        assert node.settings.degrees is False
    finally:
        release.set()
    (result,) = node.set_parameters([Parameter('degrees', value=True)])
    assert result.successful, result.reason  # free again: the change goes through
    assert node.settings.degrees is True
