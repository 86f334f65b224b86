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
The node's /diagnostics: a pure function from what the node reports to a DiagnosticArray's bytes.

One status for the node (OK, or WARN without rotation_converter_interfaces or
after an internal error) and one per input: ERROR when its type cannot be
converted, WARN when a publisher's QoS or type cannot reach it or when
messages were rejected since the last report, else OK; with its counts and
the input rate measured since the last report.

The array is serialized here (cdr.CdrWriter) and published as bytes, as the
outputs are: rclpy's generated code would look each field up by a new name
string on every publish, and CPython's type cache keeps up to 4096 of those
strings alive (a slow rise of the node's memory to a plateau).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from ..messages import cdr

__all__ = [
    'DIAGNOSTICS_TOPIC',
    'InputReport',
    'NodeReport',
    'Status',
    'counts',
    'diagnostic_array',
    'encode_diagnostic_array',
    'statuses',
]

DIAGNOSTICS_TOPIC = '/diagnostics'
# The shortest period a rate is computed over (a guard against dividing by zero).
MIN_PERIOD_S = 1e-9
# diagnostic_msgs/DiagnosticStatus levels.
OK, WARN, ERROR = 0, 1, 2


@dataclass(frozen=True)
class Status:
    """One diagnostic_msgs/DiagnosticStatus: level (OK, WARN, ERROR), names, key/values."""

    level: int
    name: str
    hardware_id: str
    message: str
    values: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class NodeReport:
    """The node's own status: names, settings shown as key/values, and what is wrong."""

    name: str
    fully_qualified_name: str
    values: tuple[tuple[str, Any], ...]
    has_interfaces: bool
    interfaces_hint: str
    callback_errors: int


@dataclass(frozen=True)
class InputReport:
    """
    One input as /diagnostics shows it (counts since the node started).

    ``error``: its type cannot be converted (the status says why);
    ``problem``: a publisher the subscription cannot hear (incompatible QoS or
    type), '' when none.
    """

    topic: str
    type_name: str
    field: str
    qos: str
    outputs: tuple[str, ...]
    status: str
    error: bool
    problem: str
    received: int
    converted: int
    rejected: int
    last_problem: str


def counts(inputs: Sequence[InputReport]) -> dict[str, tuple[int, int]]:
    """Return {topic: (received, rejected)}: what the next report measures its period against."""
    return {report.topic: (report.received, report.rejected) for report in inputs}


def _values(pairs: Sequence[tuple[str, Any]]) -> tuple[tuple[str, str], ...]:
    return tuple((key, str(value)) for key, value in pairs)


def diagnostic_array(
    node: NodeReport,
    inputs: Sequence[InputReport],
    previous: Mapping[str, tuple[int, int]],
    period_s: float,
    stamp: tuple[int, int],
) -> bytes:
    """
    Return the serialized DiagnosticArray of one report (CDR, as rclpy publishes it).

    ``previous``: counts() of the last report ({} for the first), ``period_s``:
    seconds since it (for rate_hz), ``stamp``: the header stamp (sec, nanosec).
    """
    return encode_diagnostic_array(stamp, statuses(node, inputs, previous, period_s))


def statuses(
    node: NodeReport,
    inputs: Sequence[InputReport],
    previous: Mapping[str, tuple[int, int]],
    period_s: float,
) -> list[Status]:
    """Return the statuses of one report: the node's, then one per input (see diagnostic_array)."""
    out = []
    healthy = node.has_interfaces and not node.callback_errors
    out.append(
        Status(
            level=OK if healthy else WARN,
            name=f'{node.name}: node',
            hardware_id=node.fully_qualified_name,
            message='running' if node.has_interfaces else node.interfaces_hint,
            values=_values(
                node.values
                + (('interfaces', node.has_interfaces), ('callback_errors', node.callback_errors))
            ),
        )
    )
    period_s = max(period_s, MIN_PERIOD_S)
    for report in inputs:
        received_before, rejected_before = previous.get(report.topic, (0, 0))
        level = OK
        message = report.status
        if report.error:
            level = ERROR
        elif report.problem:
            level, message = WARN, f'{report.status}; {report.problem}'
        elif report.rejected > rejected_before:
            level = WARN
        rate = (report.received - received_before) / period_s
        out.append(
            Status(
                level=level,
                name=f'{node.name}: {report.topic}',
                hardware_id=node.fully_qualified_name,
                message=message,
                values=_values(
                    (
                        ('topic', report.topic),
                        ('type', report.type_name),
                        ('field', report.field),
                        ('qos', report.qos),
                        ('outputs', ' '.join(report.outputs)),
                        ('converted', report.converted),
                        ('rejected', report.rejected),
                        ('rate_hz', f'{rate:.1f}'),
                        ('last_problem', report.last_problem),
                        ('qos_problem', report.problem),
                    )
                ),
            )
        )
    return out


def encode_diagnostic_array(stamp: tuple[int, int], array: Sequence[Status]) -> bytes:
    """Serialize a diagnostic_msgs/DiagnosticArray: header (stamp, no frame), then the statuses."""
    writer = cdr.CdrWriter()
    writer.stamp(*stamp)
    writer.string('')
    writer.uint32(len(array))
    for status in array:
        writer.octet(status.level)
        writer.string(status.name)
        writer.string(status.message)
        writer.string(status.hardware_id)
        writer.uint32(len(status.values))
        for key, value in status.values:
            writer.string(key)
            writer.string(value)
    return writer.data()
