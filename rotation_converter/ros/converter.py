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
One input's messages to its outputs: read the rotation, convert, publish the outputs' bytes.

Every message arrives as CDR bytes (the hot loop takes raw).  A standard type
at its standard place is read from the bytes (cdr.RawReader: little-endian
plain CDR only); anything else, and anything the reader does not take as an
exact message, is deserialized by rclpy and read from the message object,
which checks it as rclpy does.  Field paths ([N], [*], introspected types)
are read from the message object.  Every output of a message is made before
any is published: a bad message publishes nothing, counts as rejected and is
logged (throttled).  Nothing here raises.
"""

from __future__ import annotations

from dataclasses import dataclass
import threading
import time
from typing import Any, Callable, Optional, Sequence

from rclpy.serialization import deserialize_message

from .outputs import OutputSet
from .. import messages
from ..core import ConversionError
from ..messages import cdr
from ..messages.fieldpaths import (
    element_child_frame,
    element_header,
    element_topic,
    FieldPathError,
    format_field_path,
    resolve_field_path,
)
from ..messages.vocabulary import RotationSource, VECTOR

__all__ = [
    'CONVERSION_ERRORS',
    'MAX_ELEMENT_OUTPUTS',
    'WARNING_THROTTLE_S',
    'Counters',
    'ElementOutputs',
    'InputConverter',
]

# Errors a conversion may raise on hostile numbers (ConversionError is a ValueError).
CONVERSION_ERRORS = (ValueError, ArithmeticError)
# At most one dropped-message warning per input topic per this many seconds.
WARNING_THROTTLE_S = 2.0
# At most this many elements of a [*] path get their own outputs (each is a set of DDS writers).
MAX_ELEMENT_OUTPUTS = 100
ElementKey = Any  # a [*] element's child_frame_id (str), or its indices (tuple of int)


@dataclass
class Counters:
    """One input's counts; only the hot loop's thread writes them."""

    received: int = 0
    converted: int = 0
    rejected: int = 0
    last_problem: str = ''
    last_warning: float = -float('inf')
    suppressed_warnings: int = 0


class ElementOutputs:
    """
    The output sets of the elements of a [*] path, made when an element first appears.

    ``make(key, prefix)`` returns a new OutputSet; the hot loop's thread calls
    ``get`` and the node's thread ``rebuild``, under one lock.
    """

    def __init__(self, topic: str, make: Callable[[str, Optional[OutputSet]], OutputSet]) -> None:
        self.topic = topic
        self._make = make
        self._sets: dict[ElementKey, OutputSet] = {}
        self._lock = threading.Lock()

    def get(
        self, key: ElementKey, indices: tuple[int, ...], child_frame: Optional[str]
    ) -> Optional[OutputSet]:
        """Return the element's OutputSet (made when first seen), None past MAX_ELEMENT_OUTPUTS."""
        with self._lock:
            found = self._sets.get(key)
            if found is None and len(self._sets) < MAX_ELEMENT_OUTPUTS:
                found = self._sets[key] = self._make(
                    element_topic(self.topic, indices, child_frame), None
                )
            return found

    def rebuild(self, make: Callable[[str, Optional[OutputSet]], OutputSet]) -> None:
        """Make every element's set again with ``make`` (from then on, new elements too)."""
        with self._lock:
            self._make = make
            self._sets = {key: make(old.prefix, old) for key, old in self._sets.items()}

    def sets(self) -> list[OutputSet]:
        """Return the element sets made so far."""
        with self._lock:
            return list(self._sets.values())


class InputConverter:
    """
    Converts one input's messages (CDR bytes, ``on_raw``) and publishes the outputs.

    ``main``: the input's OutputSet (None for a [*] path, whose elements are
    in ``elements``); ``covariance``: an output needs the rotational
    covariance (read only then); ``vector_quat``: a vector input's (x, y, z) to its
    quaternion; ``now_header``: the serialized header of an unstamped input
    (the clock's time, no frame); ``note``: logs an information once per
    subscription (key, text); ``internal_error``: counts and logs an error
    that is a bug rather than bad input.
    """

    def __init__(
        self,
        topic: str,
        source: RotationSource,
        message_class: Any,
        counters: Counters,
        main: Optional[OutputSet],
        elements: Optional[ElementOutputs],
        covariance: bool,
        vector_quat: Callable[[Sequence[float]], Any],
        now_header: Callable[[], bytes],
        logger: Any,
        note: Callable[[str, str], None],
        internal_error: Callable[[str, BaseException], None],
    ) -> None:
        self.topic = topic
        self.source = source
        self.counters = counters
        self._class = message_class
        self._main = main
        self._elements = elements
        self._vector_quat = vector_quat if source.kind == VECTOR else None
        self._now_header = now_header
        self._logger = logger
        self._note = note
        self._internal_error = internal_error
        layout = source.layout
        self._with_covariance = covariance and source.covariance is not None
        self._reader = (
            cdr.RawReader(layout, self._with_covariance) if layout is not None else None
        )

    # ------------------------------------------------------------------ messages

    def on_raw(self, raw: bytes) -> None:
        """Convert one serialized message and publish its outputs; never raises."""
        counters = self.counters
        counters.received += 1
        reader = self._reader
        if reader is not None:
            try:
                header, values, covariance = reader.read(raw)
            except cdr.CdrError:
                pass  # not exactly a little-endian message: rclpy deserializes it
            else:
                self._convert(header, values, covariance, self._main)
                return
        try:
            msg = deserialize_message(raw, self._class)
        except Exception as error:  # rclpy raises several types for bytes it cannot read
            self._reject(f'not a valid {self.source.type_name} message ({error})')
            return
        if reader is not None:
            self._convert_standard(msg)
        else:
            self._convert_path(msg)

    def _convert_standard(self, msg: Any) -> None:
        layout = self.source.layout
        value = layout.get_value(msg)
        values = (
            (value.x, value.y, value.z)
            if self._vector_quat is not None
            else (value.x, value.y, value.z, value.w)
        )
        header = messages.header_of(msg, layout)
        covariance = (
            messages.rotation_covariance_of(msg, self.source.covariance)
            if self._with_covariance
            else None
        )
        self._convert(_serialized_header(header), values, covariance, self._main)

    def _convert(
        self,
        header: Optional[bytes],
        values: Sequence[float],
        covariance: Optional[Sequence[float]],
        output_set: OutputSet,
    ) -> None:
        self._deliver(self._value_outputs, (header, values, covariance, output_set), values)

    def _value_outputs(
        self,
        header: Optional[bytes],
        values: Sequence[float],
        covariance: Optional[Sequence[float]],
        output_set: OutputSet,
    ) -> list[tuple[Any, bytes]]:
        quat = values if self._vector_quat is None else self._vector_quat(values)
        if header is None:
            header = self._now_header()
        return [
            (publisher, write(header, quat, covariance)) for publisher, write in output_set.outputs
        ]

    def _convert_path(self, msg: Any) -> None:
        self._deliver(self._path_outputs, (msg,), None)

    def _path_outputs(self, msg: Any) -> list[tuple[Any, bytes]]:
        """
        Make the outputs of every value a field path names: one set, or one per [*] element.

        An element is keyed by its child_frame_id when it has one, else by its
        indices (only its first occurrence in a message is converted); each
        takes its own header when it has one, else the message's, else the
        clock's.
        """
        elementwise = self._elements is not None
        out: list[tuple[Any, bytes]] = []
        seen: set[ElementKey] = set()
        now_header = None
        for indices, value, owner in resolve_field_path(msg, self.source.path):
            output_set = self._main
            if elementwise:
                child = element_child_frame(msg, owner)
                key = indices if child is None else child
                if key in seen:
                    continue
                seen.add(key)
                output_set = self._elements.get(key, indices, child)
                if output_set is None:
                    self._note(
                        'too many elements',
                        f'more than {MAX_ELEMENT_OUTPUTS} elements: only the first '
                        f'{MAX_ELEMENT_OUTPUTS} to appear get outputs',
                    )
                    continue
            header = element_header(msg, owner)
            if header is None:
                serialized = now_header = now_header or self._now_header()
            else:
                serialized = _serialized_header(header)
            quat = (value.x, value.y, value.z, value.w)
            out.extend(
                (publisher, write(serialized, quat, None))
                for publisher, write in output_set.outputs
            )
        return out

    def _deliver(self, make: Callable[..., list], arguments: tuple, values: Any) -> None:
        """Make every output of a message, then publish them; or reject the message, saying why."""
        try:
            out = make(*arguments)
        except (ConversionError, FieldPathError) as error:  # they name the numbers, or the path
            self._reject(str(error))
            return
        except CONVERSION_ERRORS as error:  # math errors of hostile numbers: name them
            self._reject(f'{self._numbers(values)} could not be converted: {error}')
            return
        except Exception as error:
            self._reject(f'internal error: {error!r}')
            self._internal_error(f'converting a message on {self.topic}', error)
            return
        self._publish(out)

    def _publish(self, out: list[tuple[Any, bytes]]) -> None:
        try:
            for publisher, data in out:
                publisher.publish(data)
        except Exception as error:
            self._internal_error(f'publishing the outputs of {self.topic}', error)
        self.counters.converted += 1

    # ------------------------------------------------------------------ problems

    def _numbers(self, values: Optional[Sequence[float]]) -> str:
        if values is None:
            return f'a quaternion at {format_field_path(self.source.path)}'
        if self._vector_quat is not None:
            return f'{self.source.path_text or "vector"} (x, y, z) = {tuple(values)}'
        return f'quaternion (x, y, z, w) = {tuple(values)}'

    def _reject(self, problem: str) -> None:
        counters = self.counters
        counters.rejected += 1
        counters.last_problem = problem
        now = time.monotonic()
        if now - counters.last_warning < WARNING_THROTTLE_S:
            counters.suppressed_warnings += 1
            return
        more = (
            f' ({counters.suppressed_warnings} more dropped since the last warning)'
            if counters.suppressed_warnings
            else ''
        )
        self._logger.warning(f'{self.topic}: dropped a message: {problem}{more}')
        counters.last_warning, counters.suppressed_warnings = now, 0


def _serialized_header(header: Any) -> Optional[bytes]:
    """Serialize a std_msgs/Header object (None for an unstamped type)."""
    if header is None:
        return None
    stamp = header.stamp
    return cdr.encode_header(stamp.sec, stamp.nanosec, header.frame_id)
