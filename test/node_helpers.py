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
Helpers for the node tests: start the node as a subprocess, drive it from an rclpy probe node.

Everything is real rclpy over DDS (shared memory, private domain: see conftest).
"""

from contextlib import contextmanager
import os
import time

from conftest import installed_command, ManagedProcess

NODE_NAME = '/rotation_converter'
# How long a node subprocess may take to come up (imports, DDS discovery) on a busy 2-core machine.
START_TIMEOUT_S = 30.0
# How long a message, a reply or a graph change may take to arrive.
ARRIVAL_TIMEOUT_S = 10.0


def node_command():
    """Return the installed rotation_converter_node, found in the ament index as ros2 run does."""
    return installed_command('rotation_converter_node')


def installed_params_file():
    """Return the parameters file the package installs (share/rotation_converter/config)."""
    from ament_index_python.packages import get_package_share_directory

    return os.path.join(
        get_package_share_directory('rotation_converter'), 'config', 'rotation_converter.yaml')


def start_node(*ros_args, env=None, name='rotation_converter_node', executable=None, args=()):
    """Start the node from its installed entry point; close() it when done."""
    command = [*(node_command() if executable is None else [executable]), *args]
    if ros_args:
        command += ['--ros-args', *ros_args]
    return ManagedProcess(command, env=env, name=name)


@contextmanager
def probed_node(rclpy, name, *ros_args):
    """Start the node (``ros_args``) and a Probe named test_<name> of it; close both at the end."""
    node = start_node(*ros_args, name=name)
    probe = Probe(rclpy, f'test_{name}', node)
    try:
        yield probe
    finally:
        probe.close()
        node.close()


def reliable(depth=1000):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


class Probe:
    """A test-side rclpy node with a few conveniences; spins only when asked to."""

    def __init__(self, rclpy, name, node_process=None):
        self.rclpy = rclpy
        self.node = rclpy.create_node(name)
        self.node_process = node_process

    def close(self):
        self.node.destroy_node()

    def check_alive(self):
        if self.node_process is not None:
            code = self.node_process.poll()
            assert code is None, f'the node exited ({code}):\n{self.node_process.output()}'

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.rclpy.spin_once(self.node, timeout_sec=0.02)

    def spin_until(self, predicate, timeout=ARRIVAL_TIMEOUT_S, what='the condition'):
        """Spin until ``predicate()`` is true; fail with ``what`` and the node output otherwise."""
        deadline = time.monotonic() + timeout
        while True:
            value = predicate()
            if value:
                return value
            self.check_alive()
            if time.monotonic() >= deadline:
                output = self.node_process.output() if self.node_process else ''
                raise AssertionError(
                    f'timed out after {timeout} s waiting for {what}; node output:\n{output}'
                )
            self.rclpy.spin_once(self.node, timeout_sec=0.02)

    def collect(self, msg_type, topic, qos=None):
        """Subscribe and return the list that receives the messages."""
        received = _Collected()
        received.subscription = self.node.create_subscription(
            msg_type, topic, received.append, qos or reliable()
        )
        return received

    def publisher(self, msg_type, topic, qos=None):
        return self.node.create_publisher(msg_type, topic, qos or reliable())

    def wait_connected(self, publishers=(), subscriptions=(), timeout=START_TIMEOUT_S):
        """Wait until every publisher has a subscriber and every subscription a publisher."""

        def connected():
            return all(p.get_subscription_count() > 0 for p in publishers) and all(
                s.subscription.get_publisher_count() > 0 for s in subscriptions
            )

        self.spin_until(connected, timeout, 'publishers and subscriptions to connect to the node')

    def call(self, client, request, timeout=ARRIVAL_TIMEOUT_S):
        self.spin_until(
            lambda: client.wait_for_service(timeout_sec=0.05),
            START_TIMEOUT_S,
            f'service {client.srv_name}',
        )
        future = client.call_async(request)
        self.spin_until(future.done, timeout, f'an answer from {client.srv_name}')
        return future.result()

    def set_parameters(self, *parameters, node_name=NODE_NAME):
        """Call SetParameters on <node>/set_parameters as `ros2 param set` does; return results."""
        from rcl_interfaces.srv import SetParameters

        client = self._client(SetParameters, f'{node_name}/set_parameters')
        request = SetParameters.Request(parameters=[p.to_parameter_msg() for p in parameters])
        return self.call(client, request).results

    def set_parameters_async(self, *parameters, node_name=NODE_NAME):
        """Send SetParameters without waiting for the answer; return the future."""
        from rcl_interfaces.srv import SetParameters

        client = self._client(SetParameters, f'{node_name}/set_parameters')
        self.spin_until(
            lambda: client.wait_for_service(timeout_sec=0.05),
            START_TIMEOUT_S,
            f'service {client.srv_name}',
        )
        request = SetParameters.Request(parameters=[p.to_parameter_msg() for p in parameters])
        return client.call_async(request)

    def get_parameters(self, *names, node_name=NODE_NAME):
        """Get parameters as `ros2 param get` does: rclpy.parameter.Parameter objects by name."""
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import Parameter, parameter_value_to_python

        client = self._client(GetParameters, f'{node_name}/get_parameters')
        values = self.call(client, GetParameters.Request(names=list(names))).values
        return {
            name: (Parameter.Type(value.type), parameter_value_to_python(value))
            for name, value in zip(names, values)
        }

    def _client(self, srv_type, name):
        key = ('_client', srv_type, name)
        if key not in self.__dict__:
            self.__dict__[key] = self.node.create_client(srv_type, name)
        return self.__dict__[key]


class _Collected(list):
    """The messages a subscription received, with the subscription."""

    subscription = None

    def wait_count(self, probe, count, timeout=ARRIVAL_TIMEOUT_S):
        probe.spin_until(
            lambda: len(self) >= count,
            timeout,
            f'{count} messages on {self.subscription.topic_name} (have {len(self)})',
        )
        return self
