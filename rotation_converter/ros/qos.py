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
QoS of the node's subscriptions and publishers: the one place that chooses them.

``qos`` (the input subscriptions): ``auto`` matches the publishers found in
the graph (reliable only when every publisher is reliable, transient local
only when every publisher is, as topic_tools' relay decides), ``sensor_data``
and ``best_effort`` are best effort + volatile, ``reliable`` is reliable +
volatile.  ``output_qos`` (the output publishers): ``reliable`` (the
default: a reliable publisher serves reliable and best-effort subscribers
alike), ``best_effort``, or ``input`` (the input subscription's policies).
Every profile keeps the last ``queue_depth`` messages.
"""

from __future__ import annotations

from typing import Iterable, NamedTuple, Optional

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    qos_policy_name_from_kind,
    QoSProfile,
    ReliabilityPolicy,
)

__all__ = [
    'DEFAULT_OUTPUT_QOS',
    'DEFAULT_QOS',
    'DEFAULT_QUEUE_DEPTH',
    'FIXED_POLICIES',
    'MATCH_ANY',
    'OUTPUT_QOS_CHOICES',
    'QOS_AUTO',
    'QOS_CHOICES',
    'QosPolicies',
    'describe',
    'incompatibility',
    'matching_policies',
    'output_policies',
    'output_qos_error',
    'policies_for',
    'profile',
    'qos_choice_error',
    'queue_depth_error',
]

QOS_AUTO = 'auto'
QOS_CHOICES: tuple[str, ...] = (QOS_AUTO, 'sensor_data', 'reliable', 'best_effort')
DEFAULT_QOS = QOS_AUTO
OUTPUT_QOS_INPUT = 'input'
OUTPUT_QOS_CHOICES: tuple[str, ...] = ('reliable', 'best_effort', OUTPUT_QOS_INPUT)
DEFAULT_OUTPUT_QOS = 'reliable'
DEFAULT_QUEUE_DEPTH = 10
MIN_QUEUE_DEPTH = 1
MAX_QUEUE_DEPTH = 10000


class QosPolicies(NamedTuple):
    """The two policies that decide whether endpoints match."""

    reliability: ReliabilityPolicy
    durability: DurabilityPolicy


# What auto uses before any publisher is known: best effort + volatile matches every publisher.
MATCH_ANY = QosPolicies(ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE)
FIXED_POLICIES: dict[str, QosPolicies] = {
    'sensor_data': MATCH_ANY,
    'best_effort': MATCH_ANY,
    'reliable': QosPolicies(ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
}


def qos_choice_error(choice: object) -> Optional[str]:
    """Why ``choice`` is not a valid ``qos`` parameter value, or None when it is."""
    if choice in QOS_CHOICES:
        return None
    return f'qos {choice!r} is not one of {", ".join(QOS_CHOICES)}'


def output_qos_error(choice: object) -> Optional[str]:
    """Say why ``choice`` is not a valid ``output_qos`` value, or return None when it is."""
    if choice in OUTPUT_QOS_CHOICES:
        return None
    return f'output_qos {choice!r} is not one of {", ".join(OUTPUT_QOS_CHOICES)}'


def queue_depth_error(depth: object) -> Optional[str]:
    """Why ``depth`` is not a valid ``queue_depth``, or None when it is."""
    if (
        isinstance(depth, int)
        and not isinstance(depth, bool)
        and MIN_QUEUE_DEPTH <= depth <= MAX_QUEUE_DEPTH
    ):
        return None
    return f'queue_depth {depth!r} is not an integer in [{MIN_QUEUE_DEPTH}, {MAX_QUEUE_DEPTH}]'


def matching_policies(publisher_profiles: Iterable[QoSProfile]) -> QosPolicies:
    """Return policies that reach every given publisher, with the guarantees all of them offer."""
    profiles = list(publisher_profiles)
    if not profiles:
        return MATCH_ANY
    all_reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
    all_transient = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
    return QosPolicies(
        ReliabilityPolicy.RELIABLE if all_reliable else ReliabilityPolicy.BEST_EFFORT,
        DurabilityPolicy.TRANSIENT_LOCAL if all_transient else DurabilityPolicy.VOLATILE,
    )


def policies_for(choice: str) -> QosPolicies:
    """Return the policies of a fixed ``qos`` choice (auto is matching_policies of the graph)."""
    return FIXED_POLICIES[choice]


def output_policies(choice: str, input_policies: QosPolicies) -> QosPolicies:
    """Return the ``output_qos`` policies for an input subscribed with ``input_policies``."""
    if choice == OUTPUT_QOS_INPUT:
        return input_policies
    return FIXED_POLICIES[choice]


def profile(policies: QosPolicies, depth: int) -> QoSProfile:
    """Return a keep-last ``depth`` profile with the given policies."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=policies.reliability,
        durability=policies.durability,
    )


def describe(policies: QosPolicies) -> str:
    """Return 'reliable/volatile' and the like, for logs and diagnostics."""
    return f'{policies.reliability.name.lower()}/{policies.durability.name.lower()}'


def incompatibility(policies: QosPolicies, policy_kind: object) -> str:
    """
    Say what an incompatible-QoS event on a subscription with ``policies`` means.

    ``policy_kind`` is the event's last_policy_kind (rmw_qos_policy_kind_t).
    """
    policy = qos_policy_name_from_kind(policy_kind)
    return (
        f'a publisher offers a QoS incompatible with this subscription ({describe(policies)}; '
        f'policy {policy}): nothing it publishes is received'
    )
