"""The rotation_converter node: orientations in, Euler angles and axis-angle out, a Convert service.

Inputs: ``pose`` (PoseStamped), ``quaternion`` (QuaternionStamped), ``vector``
(Vector3Stamped holding a rotation vector or Euler angles, per
``vector_input``) and every topic of the ``inputs`` parameter, whose type is
discovered from the graph.  Each input ``<in>`` publishes ``<in>/<output>``
for the outputs of the ``outputs`` parameter, named after the input's
resolved (remapped) name and stamped with the input's header.  Euler angles
follow ``euler_axes`` and ``degrees``; axis-angle angles and rotation vectors
are always radians (AxisAngleStamped says so).  ``euler_covariance`` (inputs
with a rotational covariance only) propagates it per
``covariance_interpretation``.

An ``inputs`` entry may name a field path, ``topic:field.path``; without one,
a type that is not a standard one is introspected for its one
geometry_msgs/Quaternion field.  A path with ``[*]`` publishes one output set
per element, ``<in>/<child_frame_id>/<output>`` or ``<in>/element_<i>/<output>``
(the bag tool's names).  All math is in rotation_converter.core; message
layouts are in rotation_converter.messages, field paths in
rotation_converter.fieldpaths.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence

import rclpy
from rcl_interfaces.msg import (
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.executors import (
    ExternalShutdownException,
    MultiThreadedExecutor,
    SingleThreadedExecutor,
)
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
    INTERPRETATIONS,
    ConversionError,
    DEFAULT_AXES,
    convert,
    euler_convention,
    euler_covariance,
    euler_to_quat,
    quat_to_axis_angle,
    quat_to_euler,
    quat_to_rotvec,
    quat_canonical,
    rotvec_to_quat,
)
from .fieldpaths import (
    FIELD_SEPARATOR,
    FieldPath,
    FieldPathError,
    check_quaternion_path,
    element_child_frame,
    element_header,
    element_topic,
    find_quaternion_paths,
    format_field_path,
    has_every,
    message_class,
    parse_field_path,
    rclpy_field_lister,
    resolve_field_path,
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
DEFAULT_INTERPRETATION = INTERPRETATIONS[0]  # fixed_axes: the literal reading of geometry_msgs
COVARIANCE_ENTRIES = 9  # EulerWithCovarianceStamped.covariance: 3x3 row-major
# At most this many elements of a [*] path get their own output topics (each is a set of DDS writers).
MAX_ELEMENT_OUTPUTS = 100
DIAGNOSTICS_TOPIC = '/diagnostics'
CONVERT_SERVICE = '~/convert'
# How often the graph is polled for publishers (type discovery, qos=auto).
DISCOVERY_PERIOD_S = 0.25
DIAGNOSTICS_TICKS = 4  # diagnostics every 4 discovery periods: about once a second
# At most one dropped-message warning per input topic per this many seconds.
WARNING_THROTTLE_S = 2.0
# Our publishers get no rclpy event handlers: each is a waitable that the executor puts in the wait set
# for every message (about 30 us per message for the outputs and /diagnostics, see README). An
# incompatible subscriber still logs the QoS mismatch on its own side.
QUIET_PUBLISHER = PublisherEventCallbacks(use_default_callbacks=False)
EXECUTORS: tuple[str, ...] = ('single', 'multi', 'events')
# Chosen by bench/bench_node.py (see README): the highest sustained rate at the lowest p99.
DEFAULT_EXECUTOR = 'single'
INTERFACES_PACKAGE = 'rotation_converter_interfaces'
INTERFACES_HINT = (
    f'{INTERFACES_PACKAGE} is not importable, so the axis_angle and euler_covariance outputs and the '
    f'{CONVERT_SERVICE} service are disabled (euler, rotation_vector and quaternion outputs still work). '
    'Build it with '
    '`colcon build --base-paths src/rotation_converter src/rotation_converter/rotation_converter_interfaces` '
    'and `source install/setup.bash` (in this repository: `make setup`)'
)


@dataclass(frozen=True)
class OutputKind:
    """One kind of output: ``<input>/<name>`` of message type ``type_name``."""

    name: str
    type_name: str
    needs_interfaces: bool = False
    needs_covariance: bool = False
    description: str = ''


# The outputs the ``outputs`` parameter may name.  A new kind adds an entry here and a
# writer in RotationConverter._writer.
OUTPUT_KINDS: dict[str, OutputKind] = {
    kind.name: kind
    for kind in (
        OutputKind(
            'euler',
            'geometry_msgs/msg/Vector3Stamped',
            description='x, y, z = first, second, third angle of euler_axes',
        ),
        OutputKind(
            'axis_angle',
            'rotation_converter_interfaces/msg/AxisAngleStamped',
            needs_interfaces=True,
            description='unit axis and angle in [0, pi] rad',
        ),
        OutputKind(
            'rotation_vector', 'geometry_msgs/msg/Vector3Stamped', description='axis * angle, rad'
        ),
        OutputKind(
            'quaternion',
            'geometry_msgs/msg/QuaternionStamped',
            description='canonical (w >= 0) unit quaternion',
        ),
        OutputKind(
            'euler_covariance',
            'rotation_converter_interfaces/msg/EulerWithCovarianceStamped',
            needs_interfaces=True,
            needs_covariance=True,
            description="Euler angles and their 3x3 covariance in the angles' units squared",
        ),
    )
}
# Errors a conversion may raise on hostile numbers (ConversionError is a ValueError).
CONVERSION_ERRORS = (ValueError, ArithmeticError)

STRING_ARRAY_PARAMETERS = ('inputs', 'outputs')
EMPTY_ARRAY_TYPES = (
    Parameter.Type.BYTE_ARRAY,
    Parameter.Type.BOOL_ARRAY,
    Parameter.Type.INTEGER_ARRAY,
    Parameter.Type.DOUBLE_ARRAY,
)

# (input message, quaternion (x, y, z, w), header) -> the output message (the writer's own, reused).
Writer = Callable[[Any, Any, Any], Any]
ElementKey = Any  # a [*] element's child_frame_id (str), or its indices (tuple of int)


@dataclass
class OutputSet:
    """The outputs ``<prefix>/<kind>`` of one input (or of one element of a [*] path)."""

    prefix: str
    publishers: dict[str, Any] = field(default_factory=dict)
    outputs: list[tuple[Any, Writer]] = field(default_factory=list)


@dataclass
class InputSlot:
    """One input topic: where its rotation is, its subscription, its publishers and its counts.

    ``layout``: the standard layout, used as is when ``path`` is None; ``path``:
    the field path in use (asked for in ``inputs``, or found by introspection);
    ``covariance``: the layout whose rotational covariance goes with the rotation
    (a standard type at its standard path), else None.
    """

    name: str
    topic: str
    fixed_type: Optional[str] = None
    requested_path: Optional[FieldPath] = None
    type_name: Optional[str] = None
    layout: Optional[messages.Layout] = None
    path: Optional[FieldPath] = None
    covariance: Optional[messages.Layout] = None
    policies: Optional[qos.QosPolicies] = None
    depth: int = 0
    subscription: Any = None
    main: Optional[OutputSet] = None
    elements: dict[ElementKey, OutputSet] = field(default_factory=dict)
    kinds: list[OutputKind] = field(default_factory=list)
    skipped_type: Optional[str] = None
    status: str = 'waiting for a publisher'
    reported: set[str] = field(default_factory=set)
    noted: set[str] = field(default_factory=set)
    converted: int = 0
    rejected: int = 0
    received_in_period: int = 0
    rejected_at_last_report: int = 0
    last_problem: str = ''
    last_warning: float = -float('inf')
    suppressed_warnings: int = 0


def _load_interfaces() -> tuple[dict[str, Any], Any, Optional[ImportError]]:
    """({type name: class} of our messages, Convert, None), or ({}, None, the ImportError)."""
    try:
        from rotation_converter_interfaces.msg import AxisAngleStamped, EulerWithCovarianceStamped
        from rotation_converter_interfaces.srv import Convert
    except ImportError as error:
        return {}, None, error
    classes = {
        f'{INTERFACES_PACKAGE}/msg/AxisAngleStamped': AxisAngleStamped,
        f'{INTERFACES_PACKAGE}/msg/EulerWithCovarianceStamped': EulerWithCovarianceStamped,
    }
    return classes, Convert, None


def parse_input_entry(text: str) -> tuple[str, Optional[FieldPath]]:
    """An ``inputs`` entry, 'topic' or 'topic:field.path', as (topic, parsed path or None); FieldPathError if malformed."""
    topic, separator, path = text.partition(FIELD_SEPARATOR)
    if not separator:
        return text, None
    if not topic or not path.strip():
        raise FieldPathError(
            f'{text!r} is not TOPIC or TOPIC{FIELD_SEPARATOR}FIELD.PATH '
            '(e.g. /robot_state:base.orientation)'
        )
    return topic, parse_field_path(path)


def _descriptor(description: str, constraints: str = '', **kwargs: Any) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, additional_constraints=constraints, **kwargs
    )


class RotationConverter(Node):
    """Converts the orientation of each input topic to the requested outputs (see the module docstring)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__(NODE_NAME, **node_kwargs)
        interface_classes, self._convert_class, interfaces_error = _load_interfaces()
        self._has_interfaces = interfaces_error is None
        if interfaces_error is not None:
            self.get_logger().error(f'{INTERFACES_HINT} ({interfaces_error})')
        self._classes: dict[str, Any] = {
            'geometry_msgs/msg/Vector3': Vector3,
            'geometry_msgs/msg/Quaternion': Quaternion,
            'geometry_msgs/msg/Vector3Stamped': Vector3Stamped,
            'geometry_msgs/msg/QuaternionStamped': QuaternionStamped,
            **interface_classes,
        }
        self._slots: dict[str, InputSlot] = {}
        self._callback_errors = 0
        self._last_diagnostics = time.monotonic()

        self.add_pre_set_parameters_callback(self._empty_arrays_as_strings)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self._declare_parameters()
        self._read_parameters()
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, DIAGNOSTICS_TOPIC, 10, event_callbacks=QUIET_PUBLISHER
        )
        if self._convert_class is not None:
            self._service = self.create_service(
                self._convert_class, CONVERT_SERVICE, self._on_convert
            )
        self._sync_slots()
        # One timer for both: every entity costs the executor time on each message (see README, bench).
        self._ticks = 0
        self._timer = self.create_timer(DISCOVERY_PERIOD_S, self._guarded(self._on_tick))
        self._discover()

    # ----------------------------------------------------------------- parameters

    def _declare_parameters(self) -> None:
        self.declare_parameter(
            'euler_axes',
            DEFAULT_AXES,
            _descriptor(
                'Euler convention of the euler outputs and of vector_input=euler: s (static axes) or r (rotating '
                'axes) then the axes in the order of the angles; sxyz = roll, pitch, yaw',
                f'one of {", ".join(AXES_STRINGS)}, or an alias: {", ".join(sorted(ALIASES))}',
            ),
        )
        self.declare_parameter(
            'degrees',
            False,
            _descriptor(
                'Euler angles (outputs, and vector_input=euler) in degrees instead of radians; axis-angle and '
                'rotation vectors stay in radians'
            ),
        )
        self.declare_parameter(
            'vector_input',
            VECTOR_INPUTS[0],
            _descriptor(
                'What the vector input (Vector3 and Vector3Stamped topics) holds',
                f'one of {", ".join(VECTOR_INPUTS)}',
            ),
        )
        # rclpy cannot declare an empty array as a default: declare the type, then set [] if unset,
        # so that get_parameters (ros2 param get/dump) answers for it.
        inputs = self.declare_parameter(
            'inputs',
            Parameter.Type.STRING_ARRAY,
            _descriptor(
                'More input topics (relative names resolve in the node namespace), each optionally with the field '
                'path of its orientation as topic:field.path; each type is discovered from the graph when a '
                'publisher appears; without a path, a type other than the standard ones is searched for its one '
                'geometry_msgs/Quaternion field',
                f'topic names, or topic{FIELD_SEPARATOR}path with [N] or [*] (every element) for arrays, e.g. '
                f'/robot_state:base.orientation, /model_states:pose[*].orientation; standard types: '
                f'{", ".join(messages.SUPPORTED_TYPES)}',
            ),
        )
        if inputs.type_ == Parameter.Type.NOT_SET:
            self.set_parameters([Parameter('inputs', Parameter.Type.STRING_ARRAY, [])])
        self.declare_parameter(
            'outputs',
            list(DEFAULT_OUTPUTS),
            _descriptor(
                'Outputs of every input, published as <input>/<output>',
                f'any of {", ".join(OUTPUT_KINDS)}; vector inputs also publish quaternion and never what they hold',
            ),
        )
        self.declare_parameter(
            'covariance_interpretation',
            DEFAULT_INTERPRETATION,
            _descriptor(
                'What the rotational covariance of the inputs means, for the euler_covariance outputs: fixed_axes '
                '(small rotation about the fixed axes, the geometry_msgs reading), body_axes (about the body axes) or '
                'rpy (already a covariance of sxyz roll, pitch, yaw); see docs/conventions.md',
                f'one of {", ".join(INTERPRETATIONS)}',
            ),
        )
        self.declare_parameter(
            'qos',
            qos.DEFAULT_QOS,
            _descriptor(
                'QoS of subscriptions and publishers: auto matches the publishers reliability and durability',
                f'one of {", ".join(qos.QOS_CHOICES)}',
            ),
        )
        self.declare_parameter(
            'queue_depth',
            qos.DEFAULT_QUEUE_DEPTH,
            _descriptor(
                'History depth (keep last) of every subscription and publisher',
                integer_range=[
                    IntegerRange(
                        from_value=qos.MIN_QUEUE_DEPTH, to_value=qos.MAX_QUEUE_DEPTH, step=1
                    )
                ],
            ),
        )

    def _parameter_value(self, name: str) -> Any:
        return self.get_parameter_or(name).value

    def _read_parameters(self) -> None:
        self._axes = euler_convention(self._parameter_value('euler_axes')).name
        self._degrees = bool(self._parameter_value('degrees'))
        self._vector_input = self._parameter_value('vector_input')
        self._inputs = list(self._parameter_value('inputs') or [])
        self._outputs = list(dict.fromkeys(self._parameter_value('outputs')))
        self._interpretation = self._parameter_value('covariance_interpretation')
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
            return self._inputs_error(value or [])
        elif name == 'covariance_interpretation' and value not in INTERPRETATIONS:
            return (
                f'covariance_interpretation {value!r} is not one of {", ".join(INTERPRETATIONS)}'
            )
        elif name == 'qos':
            return qos.qos_choice_error(value)
        elif name == 'queue_depth':
            return qos.queue_depth_error(value)
        return None

    def _inputs_error(self, entries: Sequence[str]) -> Optional[str]:
        """Why an ``inputs`` value is refused: a bad topic name, a bad field path, a topic twice, or None.

        A path is checked against the topic's type when the graph already knows it.
        """
        seen: set[str] = set()
        types: Optional[dict[str, list[str]]] = None
        for entry in entries:
            try:
                topic, path = parse_input_entry(entry)
            except FieldPathError as error:
                return f'input {entry!r}: {error}'
            try:
                resolved = self.resolve_topic_name(topic)
            except Exception as error:  # rclpy raises several exception types for bad names
                return f'input {topic!r} is not a valid topic name: {error}'
            if resolved in seen:
                return (
                    f'input {entry!r}: topic {resolved} is given twice (one field path per topic)'
                )
            seen.add(resolved)
            if path is None:
                continue
            if types is None:
                types = dict(self.get_topic_names_and_types())
            known = types.get(resolved, [])
            if len(known) == 1:
                try:
                    check_quaternion_path(known[0], path, rclpy_field_lister)
                except (FieldPathError, ImportError) as error:
                    return f'input {entry!r}: {error}'
        return None

    def _empty_arrays_as_strings(self, parameters: list[Parameter]) -> list[Parameter]:
        """An empty array of any type for inputs/outputs is the empty string array.

        A client cannot tell the type of an empty list (`ros2 param set ... inputs "[]"`).
        """
        return [
            Parameter(p.name, Parameter.Type.STRING_ARRAY, [])
            if p.name in STRING_ARRAY_PARAMETERS
            and p.type_ in EMPTY_ARRAY_TYPES
            and len(p.value) == 0
            else p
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
            self.get_logger().info(
                'parameters changed: ' + ', '.join(f'{p.name}={p.value!r}' for p in parameters)
            )
            if changed & {'qos', 'queue_depth'}:
                for slot in self._slots.values():
                    self._unsubscribe(slot)
            self._sync_slots()
            if changed & {
                'euler_axes',
                'degrees',
                'vector_input',
                'outputs',
                'covariance_interpretation',
            }:
                for slot in self._slots.values():
                    if slot.subscription is not None:
                        self._build_outputs(slot)
            self._discover()
        except Exception as error:
            self._callback_error('applying parameters', error)

    # ----------------------------------------------------------------- inputs

    def _sync_slots(self) -> None:
        """Make the slots the default inputs plus ``inputs`` (by resolved name); drop the others.

        An ``inputs`` entry with a field path on a default input's topic applies the path to that input;
        a slot whose path changed is made anew.
        """
        wanted: dict[str, tuple[str, Optional[str], Optional[FieldPath]]] = {}
        for name, type_name in DEFAULT_INPUTS.items():
            wanted[self.resolve_topic_name(name)] = (name, type_name, None)
        for entry in self._inputs:
            name, path = parse_input_entry(entry)
            topic = self.resolve_topic_name(name)
            if topic not in wanted:
                wanted[topic] = (name, None, path)
            elif path is not None:
                wanted[topic] = wanted[topic][:2] + (path,)
        for topic in list(self._slots):
            slot = self._slots[topic]
            if topic not in wanted or (slot.fixed_type, slot.requested_path) != wanted[topic][1:]:
                self._unsubscribe(self._slots.pop(topic))
        for topic, (name, fixed_type, path) in wanted.items():
            if topic not in self._slots:
                self._slots[topic] = InputSlot(
                    name=name, topic=topic, fixed_type=fixed_type, requested_path=path
                )

    def _report_once(self, slot: InputSlot, key: str, text: str) -> None:
        slot.status = text
        if key not in slot.reported:
            slot.reported.add(key)
            self.get_logger().error(f'{slot.topic}: {text}')

    def _note_once(self, slot: InputSlot, key: str, text: str) -> None:
        """Log an information about an input once per subscription (not a problem: the status stays)."""
        if key not in slot.noted:
            slot.noted.add(key)
            self.get_logger().info(f'{slot.topic}: {text}')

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
                if len(found) > 1:
                    self._report_once(
                        slot,
                        'types:' + ','.join(found),
                        f'several types on this topic ({", ".join(found)}): skipped',
                    )
                    continue
                type_name = messages.canonical_type_name(found[0])
            if type_name == slot.skipped_type:
                continue
            source = (slot.layout, slot.path)
            if type_name != slot.type_name:
                try:
                    source = self._source(slot, type_name)
                except (FieldPathError, ImportError) as error:
                    self._unsubscribe(slot)
                    slot.skipped_type = type_name
                    self._report_once(slot, 'type:' + type_name, f'{error}: skipped')
                    continue
            policies = self._policies(slot, type_name)
            if policies is None:
                continue
            if (type_name, policies, self._queue_depth) != (
                slot.type_name,
                slot.policies,
                slot.depth,
            ):
                self._subscribe(slot, type_name, source, policies)

    def _source(
        self, slot: InputSlot, type_name: str
    ) -> tuple[Optional[messages.Layout], Optional[FieldPath]]:
        """Where the type keeps its rotation: (standard layout, None), or (None, field path).

        The ``inputs`` entry's path if it has one (checked against the type), else the
        standard layout, else the type's only geometry_msgs/Quaternion field.  Raises
        FieldPathError, or ImportError when the type's Python classes are not installed.
        """
        layout = messages.layout_for(type_name)
        path = slot.requested_path
        if path is not None:
            if (
                layout is not None
                and layout.type_name in messages.ORIENTATION_LAYOUTS
                and format_field_path(path) == layout.value
            ):
                return layout, None  # the standard place: the fast path, with the covariance
            check_quaternion_path(type_name, path, rclpy_field_lister)
            return None, path
        if layout is not None:
            return layout, None
        try:
            paths = find_quaternion_paths(type_name, rclpy_field_lister)
        except ImportError as error:
            raise ImportError(
                f'unsupported type {type_name}: its Python classes are not installed ({error})'
            ) from None
        if not paths:
            raise FieldPathError(
                f'unsupported type {type_name}: it has no geometry_msgs/Quaternion field; supported are types '
                f'with one (or a field path, {slot.topic}{FIELD_SEPARATOR}PATH in inputs), and '
                f'{", ".join(messages.SUPPORTED_TYPES)}'
            )
        if len(paths) > 1:
            raise FieldPathError(
                f'{type_name} has {len(paths)} geometry_msgs/Quaternion fields; choose one in inputs as '
                f'{slot.topic}{FIELD_SEPARATOR}PATH, PATH one of: {", ".join(paths)}'
            )
        return None, parse_field_path(paths[0])

    def _policies(self, slot: InputSlot, type_name: str) -> Optional[qos.QosPolicies]:
        """The QoS policies for the slot now, or None while qos=auto has no publisher to match."""
        if self._qos_choice != qos.QOS_AUTO:
            return qos.policies_for(self._qos_choice)
        profiles = [
            info.qos_profile
            for info in self.get_publishers_info_by_topic(slot.topic)
            if messages.canonical_type_name(info.topic_type) == type_name
        ]
        if not profiles:
            return slot.policies  # keep the current subscription (None: none yet)
        return qos.matching_policies(profiles)

    @staticmethod
    def _output_sets(slot: InputSlot) -> list[OutputSet]:
        return ([slot.main] if slot.main is not None else []) + list(slot.elements.values())

    def _unsubscribe(self, slot: InputSlot) -> None:
        if slot.subscription is not None:
            self.destroy_subscription(slot.subscription)
        for output_set in self._output_sets(slot):
            for publisher in output_set.publishers.values():
                self.destroy_publisher(publisher)
        slot.subscription, slot.main, slot.elements = None, None, {}
        slot.type_name = slot.layout = slot.path = slot.covariance = slot.policies = None
        slot.depth = 0
        slot.noted = set()
        slot.status = 'waiting for a publisher'

    def _subscribe(
        self,
        slot: InputSlot,
        type_name: str,
        source: tuple[Optional[messages.Layout], Optional[FieldPath]],
        policies: qos.QosPolicies,
    ) -> None:
        self._unsubscribe(slot)
        slot.type_name, slot.skipped_type = type_name, None
        slot.layout, slot.path = source
        slot.covariance = (
            slot.layout if slot.layout is not None and slot.layout.covariance else None
        )
        slot.policies, slot.depth = policies, self._queue_depth
        elementwise = slot.path is not None and has_every(slot.path)
        slot.main = None if elementwise else OutputSet(slot.topic)
        self._build_outputs(slot)
        callback = (
            self._path_callback(slot) if slot.path is not None else self._message_callback(slot)
        )
        slot.subscription = self.create_subscription(
            message_class(type_name), slot.name, callback, qos.profile(policies, self._queue_depth)
        )
        where = f' at {format_field_path(slot.path)}' if slot.path is not None else ''
        if elementwise:
            outputs = (
                f'per element: {slot.topic}/<child_frame_id>/... or {slot.topic}/element_<i>/... '
                f'({", ".join(kind.name for kind in slot.kinds) or "no outputs"})'
            )
        else:
            outputs = ', '.join(slot.main.publishers) or 'no outputs'
        self.get_logger().info(
            f'{slot.topic} ({type_name}{where}, {qos.describe(policies)}) -> {outputs}'
        )

    def _output_kinds(self, slot: InputSlot) -> list[OutputKind]:
        names = list(self._outputs)
        if (
            slot.path is None
            and slot.layout is not None
            and slot.layout.type_name in messages.VECTOR_LAYOUTS
        ):
            names = [n for n in names + ['quaternion'] if n != self._vector_input]
        kinds = [OUTPUT_KINDS[n] for n in dict.fromkeys(names)]
        kinds = [k for k in kinds if not k.needs_interfaces or self._has_interfaces]
        if slot.covariance is None and any(k.needs_covariance for k in kinds):
            where = f' at {format_field_path(slot.path)}' if slot.path is not None else ''
            self._note_once(
                slot,
                'no covariance',
                f'{slot.type_name}{where} carries no rotational covariance: '
                'no euler_covariance output for this input',
            )
            kinds = [k for k in kinds if not k.needs_covariance]
        return kinds

    def _build_outputs(self, slot: InputSlot) -> None:
        """(Re)create the slot's publishers and writers for the current outputs; keep the publishers that stay."""
        slot.kinds = self._output_kinds(slot)
        for output_set in self._output_sets(slot):
            self._build_output_set(slot, output_set)
        slot.status = f'converting {slot.type_name}' + (
            f' at {format_field_path(slot.path)}' if slot.path is not None else ''
        )

    def _build_output_set(self, slot: InputSlot, output_set: OutputSet) -> None:
        kinds = {kind.name: kind for kind in slot.kinds}
        for name in list(output_set.publishers):
            if name not in kinds:
                self.destroy_publisher(output_set.publishers.pop(name))
        profile = qos.profile(slot.policies, self._queue_depth)
        for name, kind in kinds.items():
            if name not in output_set.publishers:
                output_set.publishers[name] = self.create_publisher(
                    self._classes[kind.type_name],
                    f'{output_set.prefix}/{name}',
                    profile,
                    event_callbacks=QUIET_PUBLISHER,
                )
        # In place: the message callbacks hold this list.
        output_set.outputs[:] = [
            (output_set.publishers[name], self._writer(kind, slot.covariance))
            for name, kind in kinds.items()
        ]

    def _element_outputs(
        self,
        slot: InputSlot,
        key: ElementKey,
        indices: tuple[int, ...],
        child_frame: Optional[str],
    ) -> Optional[OutputSet]:
        """The outputs of one element of a [*] path, made when the element first appears; None past the limit."""
        output_set = slot.elements.get(key)
        if output_set is not None:
            return output_set
        if len(slot.elements) >= MAX_ELEMENT_OUTPUTS:
            self._note_once(
                slot,
                'too many elements',
                f'more than {MAX_ELEMENT_OUTPUTS} elements: only the first '
                f'{MAX_ELEMENT_OUTPUTS} to appear get outputs',
            )
            return None
        output_set = slot.elements[key] = OutputSet(
            element_topic(slot.topic, indices, child_frame)
        )
        self._build_output_set(slot, output_set)
        self.get_logger().info(
            f'{slot.topic}: new element -> {output_set.prefix}/'
            + ('{' + ', '.join(output_set.publishers) + '}')
        )
        return output_set

    # ----------------------------------------------------------------- conversion

    def _writer(self, kind: OutputKind, covariance: Optional[messages.Layout]) -> Writer:
        """The function that writes the ``kind`` message of one quaternion (validated by the core).

        Each writer fills its own output message, reused from message to message
        (rclpy serializes it in publish(), so reuse is safe).
        """
        axes, degrees = self._axes, self._degrees
        out = self._classes[kind.type_name]()
        if kind.name == 'euler':
            fill_vector = messages.fill_vector3_stamped
            return lambda msg, q, header: fill_vector(out, header, quat_to_euler(q, axes, degrees))
        if kind.name == 'axis_angle':
            fill_axis_angle = messages.fill_axis_angle_stamped

            def axis_angle(msg: Any, q: Any, header: Any) -> Any:
                axis, angle = quat_to_axis_angle(q)
                return fill_axis_angle(out, header, axis, angle)

            return axis_angle
        if kind.name == 'rotation_vector':
            fill_vector = messages.fill_vector3_stamped
            return lambda msg, q, header: fill_vector(out, header, quat_to_rotvec(q))
        if kind.name == 'quaternion':
            fill_quaternion = messages.fill_quaternion_stamped
            return lambda msg, q, header: fill_quaternion(out, header, quat_canonical(q))
        if kind.name == 'euler_covariance':
            interpretation, fill_covariance = (
                self._interpretation,
                messages.fill_euler_with_covariance_stamped,
            )

            def with_covariance(msg: Any, q: Any, header: Any) -> Any:
                angles, cov = euler_covariance(
                    q,
                    messages.rotation_covariance_of(msg, covariance),
                    axes,
                    degrees,
                    interpretation=interpretation,
                )
                return fill_covariance(
                    out, header, angles, axes, degrees, cov.reshape(COVARIANCE_ENTRIES)
                )

            return with_covariance
        raise ValueError(f'no writer for output {kind.name!r}')

    def _vector_quat(self, vector: Any) -> Any:
        """The canonical quaternion of a vector input's (x, y, z) (raises ConversionError on bad numbers)."""
        if self._vector_input == 'euler':
            return euler_to_quat(vector, self._axes, self._degrees)
        return rotvec_to_quat(vector)

    def _now_header(self) -> Header:
        """The header of an unstamped input: the node clock's time, no frame."""
        return Header(stamp=self.get_clock().now().to_msg(), frame_id='')

    @staticmethod
    def _numbers_of(slot: InputSlot, msg: Any) -> str:
        if slot.path is not None:
            return f'a quaternion at {format_field_path(slot.path)}'
        if slot.layout.type_name in messages.VECTOR_LAYOUTS:
            return f'{slot.layout.value or "vector"} (x, y, z) = {messages.vector_of(msg, slot.layout)}'
        return f'quaternion (x, y, z, w) = {messages.quat_of(msg, slot.layout)}'

    def _message_callback(self, slot: InputSlot) -> Callable[[Any], None]:
        """The callback of a standard type at its standard place: the hot path, kept lean."""
        layout, outputs = slot.layout, slot.main.outputs
        get_value, get_header = layout.get_value, layout.get_header
        is_vector = layout.type_name in messages.VECTOR_LAYOUTS

        def make_outputs(msg: Any) -> list[tuple[Any, Any]]:
            value = get_value(msg)
            # Orientation inputs give the numbers as they are (the core's tuple fast path validates them).
            quat = (
                self._vector_quat((value.x, value.y, value.z))
                if is_vector
                else (value.x, value.y, value.z, value.w)
            )
            header = get_header(msg) if get_header is not None else self._now_header()
            return [(publisher, write(msg, quat, header)) for publisher, write in outputs]

        return self._converting_callback(slot, make_outputs)

    def _path_callback(self, slot: InputSlot) -> Callable[[Any], None]:
        """The callback of a field path: one output set, or (with [*]) one per element.

        An element is keyed by its child_frame_id when it has one, else by its
        indices (only its first occurrence in a message is converted); each takes
        its own header when it has one, else the message's, else the clock's.
        """
        path, elementwise = slot.path, has_every(slot.path)

        def make_outputs(msg: Any) -> list[tuple[Any, Any]]:
            out: list[tuple[Any, Any]] = []
            seen: set[ElementKey] = set()
            now_header = None
            for indices, value, owner in resolve_field_path(msg, path):
                if elementwise:
                    child = element_child_frame(msg, owner)
                    key = indices if child is None else child
                    if key in seen:
                        continue
                    seen.add(key)
                    output_set = self._element_outputs(slot, key, indices, child)
                    if output_set is None:
                        continue
                else:
                    output_set = slot.main
                header = element_header(msg, owner)
                if header is None:
                    header = now_header = now_header or self._now_header()
                quat = (value.x, value.y, value.z, value.w)
                out.extend(
                    (publisher, write(msg, quat, header))
                    for publisher, write in output_set.outputs
                )
            return out

        return self._converting_callback(slot, make_outputs)

    def _converting_callback(
        self, slot: InputSlot, make_outputs: Callable[[Any], list[tuple[Any, Any]]]
    ) -> Callable[[Any], None]:
        """A subscription callback: make every output of a message, then publish them; count and report."""

        def on_message(msg: Any) -> None:
            slot.received_in_period += 1
            try:
                # Every output is made before any is published: a bad message publishes nothing.
                out = make_outputs(msg)
            except ConversionError as error:
                self._reject(slot, str(error))
                return
            except FieldPathError as error:  # e.g. poses[2] of a message with two poses
                self._reject(slot, str(error))
                return
            except CONVERSION_ERRORS as error:  # math errors of huge values: name the numbers
                self._reject(
                    slot, f'{self._numbers_of(slot, msg)} could not be converted: {error}'
                )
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
        more = (
            f' ({slot.suppressed_warnings} more dropped since the last warning)'
            if slot.suppressed_warnings
            else ''
        )
        self.get_logger().warning(f'{slot.topic}: dropped a message: {problem}{more}')
        slot.last_warning, slot.suppressed_warnings = now, 0

    def _callback_error(self, what: str, error: BaseException) -> None:
        self._callback_errors += 1
        self.get_logger().error(
            f'error while {what}: {error!r}', throttle_duration_sec=WARNING_THROTTLE_S
        )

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
        array.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.OK
                if self._has_interfaces and not self._callback_errors
                else DiagnosticStatus.WARN,
                name=f'{self.get_name()}: node',
                hardware_id=node_name,
                message='running' if self._has_interfaces else INTERFACES_HINT,
                values=[
                    KeyValue(key=k, value=str(v))
                    for k, v in (
                        ('euler_axes', self._axes),
                        ('degrees', self._degrees),
                        ('vector_input', self._vector_input),
                        ('covariance_interpretation', self._interpretation),
                        ('qos', self._qos_choice),
                        ('queue_depth', self._queue_depth),
                        ('interfaces', self._has_interfaces),
                        ('callback_errors', self._callback_errors),
                    )
                ],
            )
        )
        for slot in self._slots.values():
            rate = slot.received_in_period / elapsed
            level = DiagnosticStatus.OK
            if slot.subscription is None and slot.reported:
                level = DiagnosticStatus.ERROR
            elif slot.rejected > slot.rejected_at_last_report:
                level = DiagnosticStatus.WARN
            array.status.append(
                DiagnosticStatus(
                    level=level,
                    name=f'{self.get_name()}: {slot.topic}',
                    hardware_id=node_name,
                    message=slot.status,
                    values=[
                        KeyValue(key=k, value=str(v))
                        for k, v in (
                            ('topic', slot.topic),
                            ('type', slot.type_name or ''),
                            (
                                'field',
                                format_field_path(slot.path) if slot.path is not None else '',
                            ),
                            ('qos', qos.describe(slot.policies) if slot.policies else ''),
                            (
                                'outputs',
                                ' '.join(
                                    p.topic_name
                                    for output_set in self._output_sets(slot)
                                    for p in output_set.publishers.values()
                                ),
                            ),
                            ('converted', slot.converted),
                            ('rejected', slot.rejected),
                            ('rate_hz', f'{rate:.1f}'),
                            ('last_problem', slot.last_problem),
                        )
                    ],
                )
            )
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
    parser = argparse.ArgumentParser(
        prog='rotation_converter_node', description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        '--executor',
        choices=EXECUTORS,
        default=DEFAULT_EXECUTOR,
        help=f'rclpy executor (default {DEFAULT_EXECUTOR}, chosen by bench/bench_node.py)',
    )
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
