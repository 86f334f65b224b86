"""The rotation_converter node: orientations in, Euler angles and axis-angle out, a Convert service.

Inputs: ``pose`` (PoseStamped), ``quaternion`` (QuaternionStamped), ``vector``
(Vector3Stamped holding a rotation vector or Euler angles, per
``vector_input``) and every topic of the ``inputs`` parameter, whose type is
discovered from the graph.  Each input ``<in>`` publishes ``<in>/<output>``
for the outputs of the ``outputs`` parameter, named after the input's
resolved (remapped) name and stamped with the input's header.  Euler angles
follow ``euler_axes`` and ``degrees``; axis-angle angles and rotation vectors
are always radians (AxisAngleStamped says so).  All math is in
rotation_converter.core; message layouts are in rotation_converter.messages.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from importlib import import_module
from typing import Any, Callable, Optional, Sequence

import rclpy
from rcl_interfaces.msg import (
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.utilities import remove_ros_args

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Quaternion, QuaternionStamped, Vector3, Vector3Stamped
from std_msgs.msg import Header

from . import messages, qos
from .core import (
    ALIASES,
    AXES_STRINGS,
    ConversionError,
    DEFAULT_AXES,
    convert,
    euler_convention,
    euler_to_quat,
    quat_to_axis_angle,
    quat_to_euler,
    quat_to_rotvec,
    quat_canonical,
    rotvec_to_quat,
)

NODE_NAME = 'rotation_converter'
# The default inputs and their fixed types; ``inputs`` adds topics of discovered types.
DEFAULT_INPUTS: dict[str, str] = {
    'pose': 'geometry_msgs/msg/PoseStamped',
    'quaternion': 'geometry_msgs/msg/QuaternionStamped',
    'vector': 'geometry_msgs/msg/Vector3Stamped',
}
VECTOR_INPUTS: tuple[str, ...] = ('rotation_vector', 'euler')
DEFAULT_OUTPUTS: tuple[str, ...] = ('euler', 'axis_angle')
DIAGNOSTICS_TOPIC = '/diagnostics'
CONVERT_SERVICE = '~/convert'
# How often the graph is polled for publishers (type discovery, qos=auto).
DISCOVERY_PERIOD_S = 0.25
DIAGNOSTICS_TICKS = 4  # diagnostics every 4 discovery periods: about once a second
# At most one dropped-message warning per input topic per this many seconds.
WARNING_THROTTLE_S = 2.0
EXECUTORS: tuple[str, ...] = ('single', 'multi', 'events')
# Chosen by bench/bench_node.py (see README): the highest sustained rate at the lowest p99.
DEFAULT_EXECUTOR = 'single'
INTERFACES_PACKAGE = 'rotation_converter_interfaces'
INTERFACES_HINT = (
    f'{INTERFACES_PACKAGE} is not importable, so the axis_angle outputs and the {CONVERT_SERVICE} '
    'service are disabled (euler, rotation_vector and quaternion outputs still work). Build it with '
    '`colcon build --base-paths src/rotation_converter src/rotation_converter/rotation_converter_interfaces` '
    'and `source install/setup.bash` (in this repository: `make setup`)'
)


@dataclass(frozen=True)
class OutputKind:
    """One kind of output: ``<input>/<name>`` of message type ``type_name``."""

    name: str
    type_name: str
    needs_interfaces: bool = False
    description: str = ''


# The outputs the ``outputs`` parameter may name.  A new kind (e.g. euler_covariance)
# adds an entry here and a writer in RotationConverter._writer.
OUTPUT_KINDS: dict[str, OutputKind] = {
    kind.name: kind
    for kind in (
        OutputKind('euler', 'geometry_msgs/msg/Vector3Stamped',
                   description='x, y, z = first, second, third angle of euler_axes'),
        OutputKind('axis_angle', 'rotation_converter_interfaces/msg/AxisAngleStamped', needs_interfaces=True,
                   description='unit axis and angle in [0, pi] rad'),
        OutputKind('rotation_vector', 'geometry_msgs/msg/Vector3Stamped', description='axis * angle, rad'),
        OutputKind('quaternion', 'geometry_msgs/msg/QuaternionStamped',
                   description='canonical (w >= 0) unit quaternion'),
    )
}
# Errors a conversion may raise on hostile numbers (ConversionError is a ValueError).
CONVERSION_ERRORS = (ValueError, ArithmeticError)

STRING_ARRAY_PARAMETERS = ('inputs', 'outputs')
EMPTY_ARRAY_TYPES = (Parameter.Type.BYTE_ARRAY, Parameter.Type.BOOL_ARRAY, Parameter.Type.INTEGER_ARRAY,
                     Parameter.Type.DOUBLE_ARRAY)

Writer = Callable[[Any, Any, Any], Any]  # (input message, quaternion (x, y, z, w), header) -> output message


@dataclass
class InputSlot:
    """One input topic: its subscription, its publishers and its counts."""

    name: str
    topic: str
    fixed_type: Optional[str] = None
    type_name: Optional[str] = None
    layout: Optional[messages.Layout] = None
    policies: Optional[qos.QosPolicies] = None
    depth: int = 0
    subscription: Any = None
    publishers: dict[str, Any] = field(default_factory=dict)
    outputs: list[tuple[Any, Writer]] = field(default_factory=list)
    status: str = 'waiting for a publisher'
    reported: set[str] = field(default_factory=set)
    converted: int = 0
    rejected: int = 0
    received_in_period: int = 0
    rejected_at_last_report: int = 0
    last_problem: str = ''
    last_warning: float = -float('inf')
    suppressed_warnings: int = 0


def _message_class(type_name: str) -> Any:
    """The rclpy class of a supported type such as 'geometry_msgs/msg/PoseStamped'."""
    package, _, name = type_name.split('/')
    return getattr(import_module(f'{package}.msg'), name)


def _load_interfaces() -> tuple[Any, Any, Optional[ImportError]]:
    """(AxisAngleStamped, Convert, None), or (None, None, the ImportError)."""
    try:
        from rotation_converter_interfaces.msg import AxisAngleStamped
        from rotation_converter_interfaces.srv import Convert
    except ImportError as error:
        return None, None, error
    return AxisAngleStamped, Convert, None


def _descriptor(description: str, constraints: str = '', **kwargs: Any) -> ParameterDescriptor:
    return ParameterDescriptor(description=description, additional_constraints=constraints, **kwargs)


class RotationConverter(Node):
    """Converts the orientation of each input topic to the requested outputs (see the module docstring)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__(NODE_NAME, **node_kwargs)
        self._axis_angle_class, self._convert_class, interfaces_error = _load_interfaces()
        if interfaces_error is not None:
            self.get_logger().error(f'{INTERFACES_HINT} ({interfaces_error})')
        self._classes: dict[str, Any] = {
            'geometry_msgs/msg/Vector3': Vector3,
            'geometry_msgs/msg/Quaternion': Quaternion,
            'geometry_msgs/msg/Vector3Stamped': Vector3Stamped,
            'geometry_msgs/msg/QuaternionStamped': QuaternionStamped,
        }
        if self._axis_angle_class is not None:
            self._classes['rotation_converter_interfaces/msg/AxisAngleStamped'] = self._axis_angle_class
        self._slots: dict[str, InputSlot] = {}
        self._callback_errors = 0
        self._last_diagnostics = time.monotonic()

        self.add_pre_set_parameters_callback(self._empty_arrays_as_strings)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self._declare_parameters()
        self._read_parameters()
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._diagnostics_publisher = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        if self._convert_class is not None:
            self._service = self.create_service(self._convert_class, CONVERT_SERVICE, self._on_convert)
        self._sync_slots()
        # One timer for both: every entity costs the executor time on each message (see README, bench).
        self._ticks = 0
        self._timer = self.create_timer(DISCOVERY_PERIOD_S, self._guarded(self._on_tick))
        self._discover()

    # ----------------------------------------------------------------- parameters

    def _declare_parameters(self) -> None:
        self.declare_parameter('euler_axes', DEFAULT_AXES, _descriptor(
            'Euler convention of the euler outputs and of vector_input=euler: s (static axes) or r (rotating '
            'axes) then the axes in the order of the angles; sxyz = roll, pitch, yaw',
            f'one of {", ".join(AXES_STRINGS)}, or an alias: {", ".join(sorted(ALIASES))}'))
        self.declare_parameter('degrees', False, _descriptor(
            'Euler angles (outputs, and vector_input=euler) in degrees instead of radians; axis-angle and '
            'rotation vectors stay in radians'))
        self.declare_parameter('vector_input', VECTOR_INPUTS[0], _descriptor(
            'What the vector input (Vector3 and Vector3Stamped topics) holds',
            f'one of {", ".join(VECTOR_INPUTS)}'))
        # rclpy cannot declare an empty array as a default: declare the type, then set [] if unset,
        # so that get_parameters (ros2 param get/dump) answers for it.
        inputs = self.declare_parameter('inputs', Parameter.Type.STRING_ARRAY, _descriptor(
            'More input topics (relative names resolve in the node namespace); each type is discovered from '
            'the graph when a publisher appears',
            f'topic names; supported types: {", ".join(messages.SUPPORTED_TYPES)}'))
        if inputs.type_ == Parameter.Type.NOT_SET:
            self.set_parameters([Parameter('inputs', Parameter.Type.STRING_ARRAY, [])])
        self.declare_parameter('outputs', list(DEFAULT_OUTPUTS), _descriptor(
            'Outputs of every input, published as <input>/<output>',
            f'any of {", ".join(OUTPUT_KINDS)}; vector inputs also publish quaternion and never what they hold'))
        self.declare_parameter('qos', qos.DEFAULT_QOS, _descriptor(
            'QoS of subscriptions and publishers: auto matches the publishers reliability and durability',
            f'one of {", ".join(qos.QOS_CHOICES)}'))
        self.declare_parameter('queue_depth', qos.DEFAULT_QUEUE_DEPTH, _descriptor(
            'History depth (keep last) of every subscription and publisher', integer_range=[
                IntegerRange(from_value=qos.MIN_QUEUE_DEPTH, to_value=qos.MAX_QUEUE_DEPTH, step=1)]))

    def _parameter_value(self, name: str) -> Any:
        return self.get_parameter_or(name).value

    def _read_parameters(self) -> None:
        self._axes = euler_convention(self._parameter_value('euler_axes')).name
        self._degrees = bool(self._parameter_value('degrees'))
        self._vector_input = self._parameter_value('vector_input')
        self._inputs = list(self._parameter_value('inputs') or [])
        self._outputs = list(dict.fromkeys(self._parameter_value('outputs')))
        self._qos_choice = self._parameter_value('qos')
        self._queue_depth = int(self._parameter_value('queue_depth'))

    def _parameter_error(self, parameter: Parameter) -> Optional[str]:
        """Why a new parameter value is refused, or None (types are checked by rclpy)."""
        name, value = parameter.name, parameter.value
        if name == 'euler_axes':
            try:
                euler_convention(value)
            except ConversionError as error:
                return str(error)
        elif name == 'vector_input' and value not in VECTOR_INPUTS:
            return f'vector_input {value!r} is not one of {", ".join(VECTOR_INPUTS)}'
        elif name == 'outputs':
            unknown = [v for v in value if v not in OUTPUT_KINDS]
            if unknown:
                return f'unknown outputs {unknown}: expected any of {", ".join(OUTPUT_KINDS)}'
        elif name == 'inputs':
            for topic in value or []:
                try:
                    self.resolve_topic_name(topic)
                except Exception as error:  # rclpy raises several exception types for bad names
                    return f'input {topic!r} is not a valid topic name: {error}'
        elif name == 'qos':
            return qos.qos_choice_error(value)
        elif name == 'queue_depth':
            return qos.queue_depth_error(value)
        return None

    def _empty_arrays_as_strings(self, parameters: list[Parameter]) -> list[Parameter]:
        """An empty array of any type for inputs/outputs is the empty string array.

        A client cannot tell the type of an empty list (`ros2 param set ... inputs "[]"`).
        """
        return [
            Parameter(p.name, Parameter.Type.STRING_ARRAY, [])
            if p.name in STRING_ARRAY_PARAMETERS and p.type_ in EMPTY_ARRAY_TYPES and len(p.value) == 0 else p
            for p in parameters
        ]

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            reasons = [reason for reason in map(self._parameter_error, parameters) if reason]
        except Exception as error:
            reasons = [f'could not check the new values: {error!r}']
        return SetParametersResult(successful=not reasons, reason='; '.join(reasons))

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        try:
            self._read_parameters()
            changed = {parameter.name for parameter in parameters}
            self.get_logger().info('parameters changed: ' + ', '.join(
                f'{p.name}={p.value!r}' for p in parameters))
            if changed & {'qos', 'queue_depth'}:
                for slot in self._slots.values():
                    self._unsubscribe(slot)
            self._sync_slots()
            if changed & {'euler_axes', 'degrees', 'vector_input', 'outputs'}:
                for slot in self._slots.values():
                    if slot.layout is not None:
                        self._build_outputs(slot)
            self._discover()
        except Exception as error:
            self._callback_error('applying parameters', error)

    # ----------------------------------------------------------------- inputs

    def _sync_slots(self) -> None:
        """Make the slots the default inputs plus ``inputs`` (by resolved name); drop the others."""
        wanted: dict[str, tuple[str, Optional[str]]] = {}
        for name, type_name in DEFAULT_INPUTS.items():
            wanted[self.resolve_topic_name(name)] = (name, type_name)
        for name in self._inputs:
            wanted.setdefault(self.resolve_topic_name(name), (name, None))
        for topic in list(self._slots):
            if topic not in wanted:
                self._unsubscribe(self._slots.pop(topic))
        for topic, (name, fixed_type) in wanted.items():
            if topic not in self._slots:
                self._slots[topic] = InputSlot(name=name, topic=topic, fixed_type=fixed_type)

    def _report_once(self, slot: InputSlot, key: str, text: str) -> None:
        slot.status = text
        if key not in slot.reported:
            slot.reported.add(key)
            self.get_logger().error(f'{slot.topic}: {text}')

    def _on_tick(self) -> None:
        self._ticks += 1
        self._discover()
        if self._ticks % DIAGNOSTICS_TICKS == 0:
            self._publish_diagnostics()

    def _discover(self) -> None:
        """Subscribe to inputs whose publishers appeared, and follow their QoS (qos=auto)."""
        types: Optional[dict[str, list[str]]] = None
        for slot in self._slots.values():
            type_name = slot.fixed_type
            if type_name is None:
                if types is None:
                    types = dict(self.get_topic_names_and_types())
                found = types.get(slot.topic)
                if not found:
                    continue
                supported = [t for t in found if messages.layout_for(t) is not None]
                if len(found) > 1:
                    self._report_once(slot, 'types:' + ','.join(found),
                                      f'several types on this topic ({", ".join(found)}): skipped')
                    continue
                if not supported:
                    self._report_once(slot, 'type:' + found[0],
                                      f'unsupported type {found[0]}: skipped; supported types are '
                                      f'{", ".join(messages.SUPPORTED_TYPES)}')
                    continue
                type_name = messages.canonical_type_name(supported[0])
            policies = self._policies(slot, type_name)
            if policies is None:
                continue
            if (type_name, policies, self._queue_depth) != (slot.type_name, slot.policies, slot.depth):
                self._subscribe(slot, type_name, policies)

    def _policies(self, slot: InputSlot, type_name: str) -> Optional[qos.QosPolicies]:
        """The QoS policies for the slot now, or None while qos=auto has no publisher to match."""
        if self._qos_choice != qos.QOS_AUTO:
            return qos.policies_for(self._qos_choice)
        profiles = [info.qos_profile for info in self.get_publishers_info_by_topic(slot.topic)
                    if messages.canonical_type_name(info.topic_type) == type_name]
        if not profiles:
            return slot.policies  # keep the current subscription (None: none yet)
        return qos.matching_policies(profiles)

    def _unsubscribe(self, slot: InputSlot) -> None:
        if slot.subscription is not None:
            self.destroy_subscription(slot.subscription)
        for publisher in slot.publishers.values():
            self.destroy_publisher(publisher)
        slot.subscription, slot.publishers, slot.outputs = None, {}, []
        slot.type_name = slot.layout = slot.policies = None
        slot.depth = 0
        slot.status = 'waiting for a publisher'

    def _subscribe(self, slot: InputSlot, type_name: str, policies: qos.QosPolicies) -> None:
        self._unsubscribe(slot)
        slot.type_name, slot.layout = type_name, messages.layout_for(type_name)
        slot.policies, slot.depth = policies, self._queue_depth
        self._build_outputs(slot)
        slot.subscription = self.create_subscription(
            _message_class(type_name), slot.name, self._message_callback(slot),
            qos.profile(policies, self._queue_depth))
        self.get_logger().info(
            f'{slot.topic} ({type_name}, {qos.describe(policies)}) -> '
            + (', '.join(slot.publishers) or 'no outputs'))

    def _output_kinds(self, slot: InputSlot) -> list[OutputKind]:
        names = list(self._outputs)
        if slot.layout is not None and slot.layout.type_name in messages.VECTOR_LAYOUTS:
            names = [n for n in names + ['quaternion'] if n != self._vector_input]
        kinds = [OUTPUT_KINDS[n] for n in dict.fromkeys(names)]
        return [k for k in kinds if not k.needs_interfaces or self._axis_angle_class is not None]

    def _build_outputs(self, slot: InputSlot) -> None:
        """(Re)create the slot's publishers for the current outputs; keep those that stay."""
        kinds = {kind.name: kind for kind in self._output_kinds(slot)}
        for name in list(slot.publishers):
            if name not in kinds:
                self.destroy_publisher(slot.publishers.pop(name))
        profile = qos.profile(slot.policies, self._queue_depth)
        for name, kind in kinds.items():
            if name not in slot.publishers:
                slot.publishers[name] = self.create_publisher(
                    self._classes[kind.type_name], f'{slot.topic}/{name}', profile)
        slot.outputs = [(slot.publishers[name], self._writer(kind)) for name, kind in kinds.items()]
        slot.status = f'converting {slot.type_name}'

    # ----------------------------------------------------------------- conversion

    def _writer(self, kind: OutputKind) -> Writer:
        """The function that makes the ``kind`` message of one quaternion (validated by the core)."""
        classes, axes, degrees = self._classes, self._axes, self._degrees
        if kind.name == 'euler':
            return lambda msg, q, header: messages.vector3_stamped(
                classes, header, quat_to_euler(q, axes, degrees))
        if kind.name == 'axis_angle':
            def axis_angle(msg: Any, q: Any, header: Any) -> Any:
                axis, angle = quat_to_axis_angle(q)
                return messages.axis_angle_stamped(classes, header, axis, angle)
            return axis_angle
        if kind.name == 'rotation_vector':
            return lambda msg, q, header: messages.vector3_stamped(classes, header, quat_to_rotvec(q))
        if kind.name == 'quaternion':
            return lambda msg, q, header: messages.quaternion_stamped(classes, header, quat_canonical(q))
        raise ValueError(f'no writer for output {kind.name!r}')

    def _quat_of(self, slot: InputSlot, msg: Any) -> Any:
        """The quaternion (x, y, z, w) of an input message; each writer validates it through the core.

        Orientation inputs give the message's numbers as they are (the core's fast path for tuples);
        vector inputs the canonical quaternion of their rotation (raises ConversionError on bad numbers).
        """
        layout = slot.layout
        if layout.type_name in messages.VECTOR_LAYOUTS:
            vector = messages.vector_of(msg, layout)
            if self._vector_input == 'euler':
                return euler_to_quat(vector, self._axes, self._degrees)
            return rotvec_to_quat(vector)
        return messages.quat_of(msg, layout)

    @staticmethod
    def _numbers_of(slot: InputSlot, msg: Any) -> str:
        if slot.layout.type_name in messages.VECTOR_LAYOUTS:
            return f'{slot.layout.value or "vector"} (x, y, z) = {messages.vector_of(msg, slot.layout)}'
        return f'quaternion (x, y, z, w) = {messages.quat_of(msg, slot.layout)}'

    def _message_callback(self, slot: InputSlot) -> Callable[[Any], None]:
        def on_message(msg: Any) -> None:
            slot.received_in_period += 1
            try:
                quat = self._quat_of(slot, msg)
                header = messages.header_of(msg, slot.layout)
                if header is None:
                    header = Header(stamp=self.get_clock().now().to_msg(), frame_id='')
                # Every output is made before any is published: a bad message publishes nothing.
                out = [(publisher, write(msg, quat, header)) for publisher, write in slot.outputs]
            except ConversionError as error:
                self._reject(slot, str(error))
                return
            except CONVERSION_ERRORS as error:  # math errors of huge values: name the numbers
                self._reject(slot, f'{self._numbers_of(slot, msg)} could not be converted: {error}')
                return
            except Exception as error:
                self._reject(slot, f'internal error: {error!r}')
                self._callback_error(f'converting a message on {slot.topic}', error)
                return
            try:
                for publisher, output in out:
                    publisher.publish(output)
            except Exception as error:
                self._callback_error(f'publishing the outputs of {slot.topic}', error)
            slot.converted += 1
        return on_message

    def _reject(self, slot: InputSlot, problem: str) -> None:
        slot.rejected += 1
        slot.last_problem = problem
        now = time.monotonic()
        if now - slot.last_warning < WARNING_THROTTLE_S:
            slot.suppressed_warnings += 1
            return
        more = f' ({slot.suppressed_warnings} more dropped since the last warning)' if slot.suppressed_warnings else ''
        self.get_logger().warning(f'{slot.topic}: dropped a message: {problem}{more}')
        slot.last_warning, slot.suppressed_warnings = now, 0

    def _callback_error(self, what: str, error: BaseException) -> None:
        self._callback_errors += 1
        self.get_logger().error(f'error while {what}: {error!r}', throttle_duration_sec=WARNING_THROTTLE_S)

    def _guarded(self, callback: Callable[[], None]) -> Callable[[], None]:
        def guarded() -> None:
            try:
                callback()
            except Exception as error:
                self._callback_error(callback.__name__.strip('_'), error)
        return guarded

    # ----------------------------------------------------------------- service

    def _on_convert(self, request: Any, response: Any) -> Any:
        """Convert.srv: every representation of the request's rotation; never raises."""
        try:
            representation, values = messages.convert_request_values(request)
            axes = request.euler_axes.strip() or self._axes
            result = convert(representation, values, axes, request.degrees)
            return messages.fill_convert_response(response, result)
        except CONVERSION_ERRORS as error:
            message = str(error) or type(error).__name__
        except Exception as error:
            self._callback_error('serving convert', error)
            message = f'internal error: {error!r}'
        failed = self._convert_class.Response()
        failed.success, failed.message = False, message
        return failed

    # ----------------------------------------------------------------- diagnostics

    def _publish_diagnostics(self) -> None:
        now = time.monotonic()
        elapsed = max(now - self._last_diagnostics, 1e-9)
        self._last_diagnostics = now
        node_name = self.get_fully_qualified_name()
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        array.status.append(DiagnosticStatus(
            level=DiagnosticStatus.OK if self._axis_angle_class is not None and not self._callback_errors
            else DiagnosticStatus.WARN,
            name=f'{self.get_name()}: node', hardware_id=node_name,
            message='running' if self._axis_angle_class is not None else INTERFACES_HINT,
            values=[KeyValue(key=k, value=str(v)) for k, v in (
                ('euler_axes', self._axes), ('degrees', self._degrees), ('vector_input', self._vector_input),
                ('qos', self._qos_choice), ('queue_depth', self._queue_depth),
                ('interfaces', self._axis_angle_class is not None), ('callback_errors', self._callback_errors))]))
        for slot in self._slots.values():
            rate = slot.received_in_period / elapsed
            level = DiagnosticStatus.OK
            if slot.subscription is None and slot.reported:
                level = DiagnosticStatus.ERROR
            elif slot.rejected > slot.rejected_at_last_report:
                level = DiagnosticStatus.WARN
            array.status.append(DiagnosticStatus(
                level=level, name=f'{self.get_name()}: {slot.topic}', hardware_id=node_name,
                message=slot.status,
                values=[KeyValue(key=k, value=str(v)) for k, v in (
                    ('topic', slot.topic), ('type', slot.type_name or ''),
                    ('qos', qos.describe(slot.policies) if slot.policies else ''),
                    ('outputs', ' '.join(p.topic_name for p in slot.publishers.values())),
                    ('converted', slot.converted), ('rejected', slot.rejected),
                    ('rate_hz', f'{rate:.1f}'), ('last_problem', slot.last_problem))]))
            slot.received_in_period = 0
            slot.rejected_at_last_report = slot.rejected
        self._diagnostics_publisher.publish(array)


def _make_executor(name: str) -> Any:
    if name == 'multi':
        return MultiThreadedExecutor()
    if name == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def main(args: Optional[Sequence[str]] = None) -> int:
    """Run the node: ``rotation_converter_node [--executor single|multi|events] [--ros-args ...]``."""
    argv = list(sys.argv[1:] if args is None else args)
    parser = argparse.ArgumentParser(prog='rotation_converter_node', description=__doc__.splitlines()[0])
    parser.add_argument('--executor', choices=EXECUTORS, default=DEFAULT_EXECUTOR,
                        help=f'rclpy executor (default {DEFAULT_EXECUTOR}, chosen by bench/bench_node.py)')
    options = parser.parse_args(remove_ros_args(args=argv))
    rclpy.init(args=argv)
    node = None
    try:
        node = RotationConverter()
        executor = _make_executor(options.executor)
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as error:  # a start-up failure, e.g. an invalid value in a params file
        rclpy.logging.get_logger(NODE_NAME).fatal(f'{error}')
        return 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
