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
The node's /diagnostics: a pure function from what the node reports to a DiagnosticArray.

One status for the node (OK, or WARN without rotation_converter_interfaces or
after an internal error) and one per input: ERROR when its type cannot be
converted, WARN when a publisher's QoS or type cannot reach it or when
messages were rejected since the last report, else OK; with its counts and
the input rate measured since the last report.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

__all__ = ['DIAGNOSTICS_TOPIC', 'InputReport', 'NodeReport', 'counts', 'diagnostic_array']

DIAGNOSTICS_TOPIC = '/diagnostics'
# The shortest period a rate is computed over (a guard against dividing by zero).
MIN_PERIOD_S = 1e-9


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


def _values(pairs: Sequence[tuple[str, Any]]) -> list[KeyValue]:
    return [KeyValue(key=key, value=str(value)) for key, value in pairs]


def diagnostic_array(
    node: NodeReport,
    inputs: Sequence[InputReport],
    previous: Mapping[str, tuple[int, int]],
    period_s: float,
    stamp: Any,
) -> DiagnosticArray:
    """
    Build the DiagnosticArray of one report.

    ``previous``: counts() of the last report ({} for the first), ``period_s``:
    seconds since it (for rate_hz), ``stamp``: the header stamp
    (builtin_interfaces/Time).
    """
    array = DiagnosticArray()
    array.header.stamp = stamp
    healthy = node.has_interfaces and not node.callback_errors
    array.status.append(
        DiagnosticStatus(
            level=DiagnosticStatus.OK if healthy else DiagnosticStatus.WARN,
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
        level = DiagnosticStatus.OK
        message = report.status
        if report.error:
            level = DiagnosticStatus.ERROR
        elif report.problem:
            level, message = DiagnosticStatus.WARN, f'{report.status}; {report.problem}'
        elif report.rejected > rejected_before:
            level = DiagnosticStatus.WARN
        rate = (report.received - received_before) / period_s
        array.status.append(
            DiagnosticStatus(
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
    return array
