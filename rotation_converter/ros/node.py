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
The rotation_converter node: orientations in, Euler angles and axis-angle out, a service.

Inputs: ``pose`` (PoseStamped), ``quaternion`` (QuaternionStamped),
``vector`` (Vector3Stamped holding a rotation vector or Euler angles, per
``vector_input``) and every topic of the ``inputs`` parameter, whose type is
discovered from the graph.  Each input ``<in>`` publishes ``<in>/<output>``
for the outputs of the ``outputs`` parameter, named after the input's
resolved (remapped) name and stamped with the input's header.  Every angle
follows ``degrees`` (rotation_converter.messages.vocabulary).  See docs/node.md.

This class only wires the components together: the parameter table
(settings), the inputs and their outputs (inputs, outputs, converter), the
hot loop that takes the input messages (hot_loop, on a thread of its own:
see main.py), the service (convert_service) and /diagnostics (diagnostics).
All math is in rotation_converter.core.
"""

from __future__ import annotations

import time
from typing import Any, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from . import diagnostics, qos, settings
from .convert_service import convert_callback
from .discovery import check_entries
from .hot_loop import HotLoop
from .inputs import DISCOVERY_PERIOD_S, Inputs, QUIET_PUBLISHER
from .interfaces import CONVERT_SERVICE, INTERFACES_HINT, load_interfaces
from ..messages.vocabulary import QUATERNION_STAMPED_TYPE, VECTOR3_STAMPED_TYPE

__all__ = ['NODE_NAME', 'RotationConverter']

NODE_NAME = 'rotation_converter'
DIAGNOSTICS_TICKS = 4  # diagnostics every 4 discovery periods: about once a second
DIAGNOSTICS_DEPTH = 10
ERROR_THROTTLE_S = 2.0
# How long a parameter change waits for the hot loop to take the new settings before it fails.
ADOPT_TIMEOUT_S = 5.0


class RotationConverter(Node):
    """
    Converts the orientation of each input topic to the requested outputs (see the module).

    The input messages are taken by ``hot_loop``, which must run on a thread
    of its own (hot_loop.running); everything else runs on the executor the
    node is added to.
    """

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__(NODE_NAME, **node_kwargs)
        interface_classes, convert_class, interfaces_error = load_interfaces()
        self._has_interfaces = interfaces_error is None
        if interfaces_error is not None:
            self.get_logger().error(f'{INTERFACES_HINT} ({interfaces_error})')
        classes = {
            VECTOR3_STAMPED_TYPE: Vector3Stamped,
            QUATERNION_STAMPED_TYPE: QuaternionStamped,
            **interface_classes,
        }
        self._callback_errors = 0
        self.hot_loop = HotLoop(self.context, self._internal_error)
        self.inputs: Optional[Inputs] = None

        self.add_pre_set_parameters_callback(settings.empty_arrays_as_strings)
        self.add_on_set_parameters_callback(self._set_parameters)
        settings.declare(self)
        self.settings = settings.read(self)

        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray,
            diagnostics.DIAGNOSTICS_TOPIC,
            DIAGNOSTICS_DEPTH,
            event_callbacks=QUIET_PUBLISHER,
        )
        self._last_counts: dict[str, tuple[int, int]] = {}
        self._last_report = time.monotonic()
        if convert_class is not None:
            self.create_service(
                convert_class,
                CONVERT_SERVICE,
                convert_callback(
                    convert_class, lambda: self.settings.euler_axes, self._internal_error
                ),
            )
        self.inputs = Inputs(
            self, self.hot_loop, classes, self._has_interfaces, self._internal_error
        )
        self.inputs.apply(self.settings, set())
        self._log_startup(convert_class is not None)
        # One timer for discovery and diagnostics: every entity costs the executor time.
        self._ticks = 0
        self.create_timer(DISCOVERY_PERIOD_S, self._on_tick)

    # ------------------------------------------------------------------ parameters

    def _set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """
        Check new values, then put them in force before the reply says successful.

        The inputs follow the new Settings and the call returns only once the
        hot loop has taken them (HotLoop.wait_adopted): every message taken
        after a successful reply is converted with the new values.  A loop that
        does not take them within ADOPT_TIMEOUT_S fails the call and the old
        values stay.
        """
        result = self._validate_parameters(parameters)
        if not result.successful or self.inputs is None:  # None: still declaring them
            return result
        names = {parameter.name for parameter in parameters}
        previous = self.settings
        try:
            self.settings = settings.read(self, parameters)
            generation = self.inputs.apply(self.settings, names)
        except Exception as error:
            self._internal_error('applying parameters', error)
            self.settings = previous
            return SetParametersResult(
                successful=False, reason=f'could not apply the new values: {error!r}'
            )
        if not self.hot_loop.wait_adopted(generation, ADOPT_TIMEOUT_S):
            self.settings = previous
            self.inputs.apply(previous, names)
            reason = (
                f'the input loop did not take the new values within {ADOPT_TIMEOUT_S} s '
                '(is it stuck?): the old values stay'
            )
            self.get_logger().error(f'parameters not changed: {reason}')
            return SetParametersResult(successful=False, reason=reason)
        self.get_logger().info(
            'parameters changed: ' + ', '.join(f'{p.name}={p.value!r}' for p in parameters)
        )
        return result

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        reasons = []
        try:
            for parameter in parameters:
                reason = settings.check(parameter.name, parameter.value)
                if reason is None and parameter.name == 'inputs':
                    entries = settings.parse_inputs(list(parameter.value or []))
                    reason = check_entries(self, entries)
                if reason:
                    reasons.append(reason)
        except Exception as error:
            reasons = [f'could not check the new values: {error!r}']
        return SetParametersResult(successful=not reasons, reason='; '.join(reasons))

    # ------------------------------------------------------------------ timer

    def _on_tick(self) -> None:
        try:
            self._ticks += 1
            self.inputs.discover()
            if self._ticks % DIAGNOSTICS_TICKS == 0:
                self._publish_diagnostics()
        except Exception as error:
            self._internal_error('discovering inputs', error)

    def _publish_diagnostics(self) -> None:
        now = time.monotonic()
        period, self._last_report = now - self._last_report, now
        reports = self.inputs.reports()
        values = tuple(
            (name, getattr(self.settings, name))
            for name in ('euler_axes', 'degrees', 'vector_input', 'covariance_interpretation')
        ) + (
            ('qos', self.settings.qos),
            ('output_qos', self.settings.output_qos),
            ('queue_depth', self.settings.queue_depth),
        )
        node = diagnostics.NodeReport(
            self.get_name(),
            self.get_fully_qualified_name(),
            values,
            self._has_interfaces,
            INTERFACES_HINT,
            self._callback_errors,
        )
        array = diagnostics.diagnostic_array(
            node, reports, self._last_counts, period, self.get_clock().now().seconds_nanoseconds()
        )
        self._last_counts = diagnostics.counts(reports)
        self._diagnostics_publisher.publish(array)

    # ------------------------------------------------------------------ logs

    def _log_startup(self, has_service: bool) -> None:
        """Log the resolved inputs and outputs, the QoS and the service."""
        s = self.settings
        waiting = (
            'each subscribed when a publisher appears, matching its QoS'
            if s.qos == qos.QOS_AUTO
            else f'qos {s.qos}; types from the graph subscribed when a publisher appears'
        )
        lines = [f'inputs ({waiting}):'] + [f'  {line}' for line in self.inputs.describe()]
        lines.append(
            f'outputs: {s.output_qos} (output_qos), keep last {s.queue_depth}; every angle in '
            f'{"degrees" if s.degrees else "radians"}, Euler axes {s.euler_axes}'
        )
        service = self.resolve_service_name(CONVERT_SERVICE) if has_service else 'none'
        lines.append(f'service: {service}; diagnostics: {diagnostics.DIAGNOSTICS_TOPIC}')
        self.get_logger().info('\n'.join(lines))

    def _internal_error(self, what: str, error: BaseException) -> None:
        self._callback_errors += 1
        self.get_logger().error(
            f'error while {what}: {error!r}', throttle_duration_sec=ERROR_THROTTLE_S
        )

    def destroy_node(self) -> None:
        """Stop the hot loop, then destroy the node and everything it made."""
        self.hot_loop.stop()
        super().destroy_node()
