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
The node's parameters: one table, declared, checked and read into a frozen Settings here.

Every parameter is a row of PARAMETERS (name, type, default, description,
allowed values, check); config/rotation_converter.yaml and the parameter
table of docs/node.md list the same rows (a test compares them).  A value is
checked in one place, ``check``; what needs the node (topic names resolved in
its namespace, types in the graph) is checked by inputs.check_entries.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence

from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
from rclpy.parameter import Parameter

from . import qos
from .. import messages
from ..core import (
    ALIASES,
    AXES_STRINGS,
    ConversionError,
    DEFAULT_AXES,
    euler_convention,
    INTERPRETATIONS,
)
from ..messages.fieldpaths import FieldPath, FieldPathError
from ..messages.vocabulary import FIELD_SEPARATOR, OUTPUT_KINDS, parse_topic_path, VECTOR_INPUTS

__all__ = [
    'DEFAULT_OUTPUTS',
    'PARAMETERS',
    'InputEntry',
    'ParameterSpec',
    'Settings',
    'check',
    'declare',
    'empty_arrays_as_strings',
    'from_values',
    'parse_inputs',
    'read',
]

DEFAULT_OUTPUTS: tuple[str, ...] = ('euler', 'axis_angle')
# fixed_axes: the literal reading of geometry_msgs.
DEFAULT_INTERPRETATION = INTERPRETATIONS[0]
STRING_ARRAY_PARAMETERS = ('inputs', 'outputs')
EMPTY_ARRAY_TYPES = (
    Parameter.Type.BYTE_ARRAY,
    Parameter.Type.BOOL_ARRAY,
    Parameter.Type.INTEGER_ARRAY,
    Parameter.Type.DOUBLE_ARRAY,
)


@dataclass(frozen=True)
class InputEntry:
    """One ``inputs`` entry: its text, the topic (as given), and the field path or None."""

    text: str
    topic: str
    path: Optional[FieldPath]


@dataclass(frozen=True)
class Settings:
    """Every parameter's current value, checked (euler_axes in its canonical spelling)."""

    euler_axes: str
    degrees: bool
    vector_input: str
    inputs: tuple[InputEntry, ...]
    outputs: tuple[str, ...]
    covariance_interpretation: str
    qos: str
    output_qos: str
    queue_depth: int


def _one_of(name: str, choices: Sequence[str]) -> Callable[[Any], Optional[str]]:
    def check_choice(value: Any) -> Optional[str]:
        if value in choices:
            return None
        return f'{name} {value!r} is not one of {", ".join(choices)}'

    return check_choice


def _check_axes(value: Any) -> Optional[str]:
    try:
        euler_convention(value)
    except ConversionError as error:
        return str(error)
    return None


def _check_outputs(value: Any) -> Optional[str]:
    unknown = [name for name in value if name not in OUTPUT_KINDS]
    if unknown:
        return f'unknown outputs {unknown}: expected any of {", ".join(OUTPUT_KINDS)}'
    return None


def parse_inputs(entries: Sequence[str]) -> tuple[InputEntry, ...]:
    """Parse ``inputs`` entries ('topic' or 'topic:field.path'); FieldPathError names a bad one."""
    parsed = []
    for text in entries:
        try:
            topic, path = parse_topic_path(text)
        except FieldPathError as error:
            raise FieldPathError(f'input {text!r}: {error}') from None
        parsed.append(InputEntry(text, topic, path))
    return tuple(parsed)


def _check_inputs(value: Any) -> Optional[str]:
    try:
        parse_inputs(value or [])
    except FieldPathError as error:
        return str(error)
    return None


@dataclass(frozen=True)
class ParameterSpec:
    """
    One parameter: its name, type (as docs/node.md names it), default, texts and check.

    ``applies``: what a change re-creates: 'subscriptions' (and publishers),
    'outputs' (publishers and writers), or 'next message' (writers only).
    """

    name: str
    type_name: str
    default: Any
    description: str
    allowed: str = ''
    check: Optional[Callable[[Any], Optional[str]]] = None
    integer_range: Optional[tuple[int, int]] = None
    applies: str = 'next message'


PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        'euler_axes',
        'string',
        DEFAULT_AXES,
        'Euler convention of the euler outputs and of vector_input=euler: s (static axes) or r '
        '(rotating axes) then the axes in the order of the angles; sxyz = roll, pitch, yaw',
        f'one of {", ".join(AXES_STRINGS)}, or an alias: {", ".join(sorted(ALIASES))}',
        _check_axes,
    ),
    ParameterSpec(
        'degrees',
        'bool',
        False,
        'Every angle in degrees instead of radians, in and out: Euler angles, the axis-angle '
        'angle and rotation vectors (outputs, and the vector input)',
    ),
    ParameterSpec(
        'vector_input',
        'string',
        VECTOR_INPUTS[0],
        'What the vector input (Vector3 and Vector3Stamped topics) holds',
        f'one of {", ".join(VECTOR_INPUTS)}',
        _one_of('vector_input', VECTOR_INPUTS),
        applies='outputs',
    ),
    ParameterSpec(
        'inputs',
        'string array',
        [],
        'More input topics (relative names resolve in the node namespace), each optionally with '
        'the field path of its orientation as topic:field.path; each type is discovered from '
        'the graph when a publisher appears; without a path, a type other than the standard '
        'ones is searched for its one geometry_msgs/Quaternion field',
        f'topic names, or topic{FIELD_SEPARATOR}path with [N] or [*] (every element) for '
        'arrays, e.g. /robot_state:base.orientation, /model_states:pose[*].orientation; '
        f'standard types: {", ".join(messages.SUPPORTED_TYPES)}',
        _check_inputs,
        applies='subscriptions',
    ),
    ParameterSpec(
        'outputs',
        'string array',
        list(DEFAULT_OUTPUTS),
        'Outputs of every input, published as <input>/<output>',
        f'any of {", ".join(OUTPUT_KINDS)}; vector inputs also publish quaternion and never '
        'what they hold',
        _check_outputs,
        applies='outputs',
    ),
    ParameterSpec(
        'covariance_interpretation',
        'string',
        DEFAULT_INTERPRETATION,
        'What the rotational covariance of the inputs means, for the euler_covariance outputs: '
        'fixed_axes (small rotation about the fixed axes, the geometry_msgs reading), body_axes '
        '(about the body axes) or rpy (already a covariance of sxyz roll, pitch, yaw); see '
        'docs/conventions.md',
        f'one of {", ".join(INTERPRETATIONS)}',
        _one_of('covariance_interpretation', INTERPRETATIONS),
    ),
    ParameterSpec(
        'qos',
        'string',
        qos.DEFAULT_QOS,
        "QoS of the input subscriptions: auto matches the publishers' reliability and durability",
        f'one of {", ".join(qos.QOS_CHOICES)}',
        qos.qos_choice_error,
        applies='subscriptions',
    ),
    ParameterSpec(
        'output_qos',
        'string',
        qos.DEFAULT_OUTPUT_QOS,
        'QoS of the output publishers: reliable (serves reliable and best-effort subscribers '
        "alike), best_effort, or input (the input subscription's reliability and durability)",
        f'one of {", ".join(qos.OUTPUT_QOS_CHOICES)}',
        qos.output_qos_error,
        applies='subscriptions',
    ),
    ParameterSpec(
        'queue_depth',
        'int',
        qos.DEFAULT_QUEUE_DEPTH,
        'History depth (keep last) of every subscription and publisher',
        f'{qos.MIN_QUEUE_DEPTH} ... {qos.MAX_QUEUE_DEPTH}',
        qos.queue_depth_error,
        (qos.MIN_QUEUE_DEPTH, qos.MAX_QUEUE_DEPTH),
        applies='subscriptions',
    ),
)
BY_NAME: dict[str, ParameterSpec] = {spec.name: spec for spec in PARAMETERS}


def check(name: str, value: Any) -> Optional[str]:
    """Say why ``value`` is refused for parameter ``name``, or return None (rclpy checks types)."""
    spec = BY_NAME.get(name)
    if spec is None or spec.check is None:
        return None
    return spec.check(value)


def from_values(values: Mapping[str, Any]) -> Settings:
    """Return the Settings of checked parameter values (by name; a missing one: its default)."""

    def value(name: str) -> Any:
        found = values.get(name)
        return BY_NAME[name].default if found is None else found

    return Settings(
        euler_axes=euler_convention(value('euler_axes')).name,
        degrees=bool(value('degrees')),
        vector_input=value('vector_input'),
        inputs=parse_inputs(list(value('inputs') or [])),
        outputs=tuple(dict.fromkeys(value('outputs'))),
        covariance_interpretation=value('covariance_interpretation'),
        qos=value('qos'),
        output_qos=value('output_qos'),
        queue_depth=int(value('queue_depth')),
    )


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    extra = {}
    if spec.integer_range is not None:
        low, high = spec.integer_range
        extra['integer_range'] = [IntegerRange(from_value=low, to_value=high, step=1)]
    return ParameterDescriptor(
        description=spec.description, additional_constraints=spec.allowed, **extra
    )


def declare(node: Any) -> None:
    """
    Declare every parameter on ``node`` with its descriptor.

    rclpy cannot declare an empty array as a default: a string array is
    declared by type, then set to [] when unset, so that get_parameters
    (``ros2 param get/dump``) answers for it.
    """
    for spec in PARAMETERS:
        if spec.type_name == 'string array' and not spec.default:
            declared = node.declare_parameter(
                spec.name, Parameter.Type.STRING_ARRAY, _descriptor(spec)
            )
            if declared.type_ == Parameter.Type.NOT_SET:
                node.set_parameters([Parameter(spec.name, Parameter.Type.STRING_ARRAY, [])])
        else:
            node.declare_parameter(spec.name, spec.default, _descriptor(spec))


def read(node: Any, changes: Sequence[Parameter] = ()) -> Settings:
    """Return the node's current Settings, or those it has once ``changes`` are set."""
    values = {spec.name: node.get_parameter_or(spec.name).value for spec in PARAMETERS}
    values.update((parameter.name, parameter.value) for parameter in changes)
    return from_values(values)


def empty_arrays_as_strings(parameters: list[Parameter]) -> list[Parameter]:
    """
    Take an empty array of any type as the empty string array, for inputs and outputs.

    A client cannot tell the type of an empty list (``ros2 param set ... inputs "[]"``).
    """
    return [
        Parameter(p.name, Parameter.Type.STRING_ARRAY, [])
        if p.name in STRING_ARRAY_PARAMETERS and p.type_ in EMPTY_ARRAY_TYPES and not p.value
        else p
        for p in parameters
    ]
