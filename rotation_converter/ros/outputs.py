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
What each input publishes, and the writers that make the outputs' bytes.

``output_kinds`` and ``writer`` are pure functions of a Settings value: the
kinds an input gets, and for each kind a function of (serialized header,
quaternion (x, y, z, w), rotational covariance or None) that returns the
output message as CDR bytes (rotation_converter.messages.cdr), computed by the core,
which validates the quaternion (ConversionError on bad numbers).
``OutputSet`` is one input's (or one element's) publishers with their
writers; ``build_output_set`` makes one, reusing the publishers that stay.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional, Sequence

from .settings import Settings
from ..core import (
    euler_covariance,
    euler_to_quat,
    quat_canonical,
    quat_to_axis_angle,
    quat_to_euler,
    quat_to_rotation_vector,
    rotation_vector_to_quat,
)
from ..messages import cdr
from ..messages.vocabulary import OUTPUT_KINDS, OutputKind, RotationSource, VECTOR

__all__ = [
    'COVARIANCE_ENTRIES',
    'OutputSet',
    'Writer',
    'build_output_set',
    'output_kinds',
    'vector_to_quaternion',
    'writer',
]

# (serialized header, quaternion (x, y, z, w), rotational covariance (9) or None) -> CDR bytes.
Writer = Callable[[bytes, Sequence[float], Optional[Sequence[float]]], bytes]
COVARIANCE_ENTRIES = 9  # EulerWithCovarianceStamped.covariance: 3x3 row-major
QUATERNION_OUTPUT = 'quaternion'


def output_kinds(
    settings: Settings, source: RotationSource, has_interfaces: bool
) -> tuple[list[OutputKind], Optional[str]]:
    """
    Return the kinds of output an input of ``source`` publishes, and a note on what it lacks.

    A vector input also publishes the quaternion and never what it holds;
    kinds of rotation_converter_interfaces need it installed; euler_covariance
    needs a source with a rotational covariance (the note says so, else None).
    """
    names = list(settings.outputs)
    if source.kind == VECTOR:
        names = [name for name in names + [QUATERNION_OUTPUT] if name != settings.vector_input]
    kinds = [OUTPUT_KINDS[name] for name in dict.fromkeys(names)]
    kinds = [kind for kind in kinds if has_interfaces or not kind.needs_interfaces]
    note = None
    if source.covariance is None and any(kind.needs_covariance for kind in kinds):
        where = f' at {source.path_text}' if source.layout is None else ''
        note = (
            f'{source.type_name}{where} carries no rotational covariance: '
            'no euler_covariance output for this input'
        )
        kinds = [kind for kind in kinds if not kind.needs_covariance]
    return kinds, note


def vector_to_quaternion(settings: Settings) -> Callable[[Sequence[float]], Any]:
    """Return the function from a vector input's (x, y, z) to its quaternion (per vector_input)."""
    axes, degrees = settings.euler_axes, settings.degrees
    if settings.vector_input == 'euler':
        return lambda vector: euler_to_quat(vector, axes, degrees)
    return lambda vector: rotation_vector_to_quat(vector, degrees)


def writer(kind: str, settings: Settings) -> Writer:
    """Return the writer of output ``kind`` under ``settings`` (every angle per ``degrees``)."""
    axes, degrees = settings.euler_axes, settings.degrees
    if kind == 'euler':
        vector3 = cdr.encode_vector3_stamped
        return lambda header, q, covariance: vector3(header, quat_to_euler(q, axes, degrees))
    if kind == 'axis_angle':
        encode = cdr.encode_axis_angle_stamped

        def axis_angle(header: bytes, q: Sequence[float], covariance: Any) -> bytes:
            axis, angle = quat_to_axis_angle(q, degrees)
            return encode(header, axis, angle)

        return axis_angle
    if kind == 'rotation_vector':
        vector3 = cdr.encode_vector3_stamped
        return lambda header, q, covariance: vector3(header, quat_to_rotation_vector(q, degrees))
    if kind == QUATERNION_OUTPUT:
        quaternion = cdr.encode_quaternion_stamped
        return lambda header, q, covariance: quaternion(header, quat_canonical(q))
    if kind == 'euler_covariance':
        interpretation = settings.covariance_interpretation
        middle = cdr.euler_with_covariance_middle(axes, degrees)
        encode_covariance = cdr.encode_euler_with_covariance_stamped

        def with_covariance(header: bytes, q: Sequence[float], covariance: Any) -> bytes:
            angles, propagated = euler_covariance(
                q, covariance, axes, degrees, interpretation=interpretation
            )
            return encode_covariance(
                header, angles, middle, propagated.reshape(COVARIANCE_ENTRIES)
            )

        return with_covariance
    raise ValueError(f'no writer for output {kind!r}')


@dataclass(frozen=True)
class OutputSet:
    """
    The outputs ``<prefix>/<kind>`` of one input (or one element of a [*] path).

    ``publishers``: {kind name: publisher}; ``outputs``: (publisher, writer)
    pairs in the order of the kinds.
    """

    prefix: str
    publishers: dict[str, Any]
    outputs: tuple[tuple[Any, Writer], ...]


def build_output_set(
    prefix: str,
    kinds: Sequence[OutputKind],
    settings: Settings,
    create_publisher: Callable[[OutputKind, str], Any],
    previous: Optional[OutputSet] = None,
) -> tuple[OutputSet, list[Any]]:
    """
    Return the OutputSet of ``kinds`` under ``prefix``, and what ``previous`` had that it drops.

    Publishers of ``previous`` whose kind stays are kept (subscribers stay
    connected); ``create_publisher(kind, topic)`` makes the others.
    """
    kept = dict(previous.publishers) if previous is not None else {}
    publishers = {}
    for kind in kinds:
        publisher = kept.pop(kind.name, None)
        if publisher is None:
            publisher = create_publisher(kind, f'{prefix}/{kind.name}')
        publishers[kind.name] = publisher
    outputs = tuple((publishers[kind.name], writer(kind.name, settings)) for kind in kinds)
    return OutputSet(prefix, publishers, outputs), list(kept.values())
