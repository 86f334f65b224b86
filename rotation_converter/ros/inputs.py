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
The node's input topics: which there are, what each carries, its subscription and outputs.

An input is subscribed when its type is known (fixed for the default inputs,
from the graph for the others) and, with ``qos: auto``, when a publisher
shows which QoS to match.  The graph is polled every DISCOVERY_PERIOD_S, as
topic_tools' relay does (rclpy offers no graph-change signal): each input's
publishers are counted, and only an input whose count changed, or whose
subscription reported a publisher it cannot hear, is looked at again.  Its
subscription lives in the hot loop (hot_loop.py); its outputs are made by
outputs.py and filled by converter.py.  Everything here runs on the node's
executor thread; what the hot loop no longer uses is destroyed there too,
once the loop has let go of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.subscription import Subscription

from . import qos
from .converter import Counters, ElementOutputs, InputConverter
from .diagnostics import InputReport
from .discovery import input_policies, rotation_source_for
from .hot_loop import HotEntry, HotLoop
from .message_classes import message_class
from .outputs import build_output_set, output_kinds, OutputSet, vector_to_quaternion
from .settings import Settings
from .. import messages
from ..messages import cdr
from ..messages.fieldpaths import FieldPath, FieldPathError, format_field_path, has_every
from ..messages.vocabulary import OutputKind, RotationSource

__all__ = ['DEFAULT_INPUTS', 'DISCOVERY_PERIOD_S', 'InputSlot', 'Inputs']

# The default inputs and their fixed types; ``inputs`` adds topics of discovered types.
DEFAULT_INPUTS: dict[str, str] = {
    'pose': 'geometry_msgs/msg/PoseStamped',
    'quaternion': 'geometry_msgs/msg/QuaternionStamped',
    'vector': 'geometry_msgs/msg/Vector3Stamped',
}
# How often the graph is polled for publishers (type discovery, qos=auto).
DISCOVERY_PERIOD_S = 0.25
WAITING = 'waiting for a publisher'
# Our publishers get no rclpy event handlers: each would be a waitable in the executor's wait set.
QUIET_PUBLISHER = PublisherEventCallbacks(use_default_callbacks=False)
RESUBSCRIBING = {'qos', 'output_qos', 'queue_depth'}


@dataclass
class InputSlot:
    """
    One input topic: what it carries, its subscription and outputs, counts and reports.

    ``name``: as given (relative names resolve in the namespace); ``topic``:
    resolved (remapped); ``fixed_type``: the default inputs' type;
    ``requested_path``: the ``inputs`` entry's field path;
    ``publisher_count``: its publishers when last looked at (None: look
    again); ``sources``: the rotation source of each type seen on it (found
    once).
    """

    name: str
    topic: str
    fixed_type: Optional[str] = None
    requested_path: Optional[FieldPath] = None
    counters: Counters = field(default_factory=Counters)
    type_name: Optional[str] = None
    source: Optional[RotationSource] = None
    policies: Optional[qos.QosPolicies] = None
    depth: int = 0
    output_qos: str = ''
    subscription: Any = None
    kinds: list[OutputKind] = field(default_factory=list)
    main: Optional[OutputSet] = None
    elements: Optional[ElementOutputs] = None
    converter: Optional[InputConverter] = None
    skipped_type: Optional[str] = None
    status: str = WAITING
    error: bool = False
    problem: str = ''
    reported: set[str] = field(default_factory=set)
    noted: set[str] = field(default_factory=set)
    publisher_count: Optional[int] = None
    sources: dict[str, RotationSource] = field(default_factory=dict)

    def output_sets(self) -> list[OutputSet]:
        """Return the slot's output sets: its main one, or one per element."""
        if self.elements is not None:
            return self.elements.sets()
        return [self.main] if self.main is not None else []


class Inputs:
    """Every input of the node: kept in step with the settings and the graph (see module)."""

    def __init__(
        self,
        node: Any,
        hot_loop: HotLoop,
        classes: dict[str, Any],
        has_interfaces: bool,
        internal_error: Any,
    ) -> None:
        self._node = node
        self._hot_loop = hot_loop
        self._classes = classes
        self._has_interfaces = has_interfaces
        self._internal_error = internal_error
        self._logger = node.get_logger()
        self._settings: Optional[Settings] = None
        self.slots: dict[str, InputSlot] = {}
        self._retired: list[Any] = []
        self._graves: list[tuple[int, list[Any]]] = []
        self._changed = True

    # ------------------------------------------------------------------ settings and graph

    def apply(self, settings: Settings, changed: set[str]) -> int:
        """
        Follow new settings (``changed``: the parameter names that changed).

        Return the generation of the subscriptions handed to the hot loop
        (HotLoop.wait_adopted tells when it converts with the new settings).
        """
        self._settings = settings
        if changed & RESUBSCRIBING:
            for slot in self.slots.values():
                self._unsubscribe(slot)
        self._sync_slots()
        for slot in self.slots.values():
            if slot.subscription is not None:
                self._build_outputs(slot)
        return self.discover(force=True)

    def discover(self, force: bool = False) -> int:
        """
        Subscribe inputs whose publishers appeared, follow their QoS (qos=auto); hand over.

        An input's publishers are counted first (the cheapest question to
        the graph); only an input whose count changed, or whose subscription
        told of a publisher it cannot hear (a QoS or type event: one
        publisher replaced by another between two calls), or every input
        when ``force`` (the settings changed), is looked at further.  Return
        the generation of the subscriptions handed to the hot loop.
        """
        node = self._node
        for slot in self.slots.values():
            count = node.count_publishers(slot.topic)
            if count != slot.publisher_count or force:
                slot.publisher_count = count
                self._follow(slot, node.get_publishers_info_by_topic(slot.topic) if count else [])
        if self._changed:
            self._hand_over()
        self.bury()
        return self._hot_loop.generation

    def _follow(self, slot: InputSlot, publishers: list[Any]) -> None:
        """Subscribe ``slot`` as its type, its ``publishers`` and the settings want (or not)."""
        type_name = slot.fixed_type
        if type_name is None:
            found = sorted({messages.canonical_type_name(info.topic_type) for info in publishers})
            if not found:
                return
            if len(found) > 1:
                text = f'several types on this topic ({", ".join(found)}): skipped'
                self._report_once(slot, 'types:' + ','.join(found), text)
                return
            type_name = found[0]
        if type_name == slot.skipped_type:
            return
        source = slot.sources.get(type_name)
        if source is None:
            try:
                source = rotation_source_for(slot.topic, type_name, slot.requested_path)
            except (FieldPathError, ImportError) as error:
                self._unsubscribe(slot)
                slot.skipped_type = type_name
                self._report_once(slot, 'type:' + type_name, f'{error}: skipped')
                return
            slot.sources[type_name] = source
        policies = input_policies(self._settings.qos, type_name, publishers, slot.policies)
        if policies is None:
            return
        wanted = (type_name, policies, self._settings.queue_depth, self._settings.output_qos)
        if wanted != (slot.type_name, slot.policies, slot.depth, slot.output_qos):
            self._subscribe(slot, type_name, source, policies)

    def _sync_slots(self) -> None:
        """
        Make the slots the default inputs plus ``inputs`` (by resolved name); drop the others.

        An ``inputs`` entry with a field path on a default input's topic applies
        the path to that input; a slot whose path changed is made anew.
        """
        wanted: dict[str, tuple[str, Optional[str], Optional[FieldPath]]] = {}
        resolve = self._node.resolve_topic_name
        for name, type_name in DEFAULT_INPUTS.items():
            wanted[resolve(name)] = (name, type_name, None)
        for entry in self._settings.inputs:
            topic = resolve(entry.topic)
            if topic not in wanted:
                wanted[topic] = (entry.topic, None, entry.path)
            elif entry.path is not None:
                wanted[topic] = wanted[topic][:2] + (entry.path,)
        for topic in list(self.slots):
            slot = self.slots[topic]
            if topic not in wanted or (slot.fixed_type, slot.requested_path) != wanted[topic][1:]:
                self._unsubscribe(self.slots.pop(topic))
        for topic, (name, fixed_type, path) in wanted.items():
            if topic not in self.slots:
                self.slots[topic] = InputSlot(name, topic, fixed_type, path)

    # ------------------------------------------------------------------ subscriptions

    def _subscribe(
        self,
        slot: InputSlot,
        type_name: str,
        source: RotationSource,
        policies: qos.QosPolicies,
    ) -> None:
        self._unsubscribe(slot)
        settings = self._settings
        slot.type_name, slot.source, slot.skipped_type, slot.error = type_name, source, None, False
        slot.policies, slot.depth, slot.output_qos = (
            policies,
            settings.queue_depth,
            settings.output_qos,
        )
        self._build_outputs(slot)
        events = SubscriptionEventCallbacks(
            incompatible_qos=lambda event: self._incompatible(slot, event),
            incompatible_type=lambda event: self._wrong_type(slot),
            use_default_callbacks=False,
        )
        slot.subscription = self._node.create_subscription(
            message_class(type_name),
            slot.name,
            slot.converter.on_raw,
            qos.profile(policies, settings.queue_depth),
            callback_group=self._hot_loop.group,
            event_callbacks=events,
            raw=True,
        )
        if slot.elements is not None:
            outputs = (
                f'per element: {slot.topic}/<child_frame_id>/... or {slot.topic}/element_<i>/... '
                f'({", ".join(kind.name for kind in slot.kinds) or "no outputs"})'
            )
        else:
            outputs = ', '.join(slot.main.publishers) or 'no outputs'
        self._logger.info(
            f'{slot.topic} ({type_name}{_where(source)}, {qos.describe(policies)}) -> {outputs}'
        )

    def _unsubscribe(self, slot: InputSlot) -> None:
        self._changed = True
        if slot.subscription is not None:
            self._retired.append(slot.subscription)
        for output_set in slot.output_sets():
            self._retired.extend(output_set.publishers.values())
        slot.subscription = slot.main = slot.elements = slot.converter = None
        slot.type_name = slot.source = slot.policies = None
        slot.depth, slot.output_qos, slot.kinds = 0, '', []
        slot.noted, slot.problem, slot.status = set(), '', WAITING

    def _build_outputs(self, slot: InputSlot) -> None:
        """Make the slot's outputs and converter for the settings, keeping publishers that stay."""
        self._changed = True
        settings, source = self._settings, slot.source
        slot.kinds, note = output_kinds(settings, source, self._has_interfaces)
        if note:
            self._note_once(slot, 'no covariance', note)
        policies = qos.output_policies(settings.output_qos, slot.policies)
        profile = qos.profile(policies, settings.queue_depth)

        def create(kind: OutputKind, topic: str) -> Any:
            return self._node.create_publisher(
                self._classes[kind.type_name], topic, profile, event_callbacks=QUIET_PUBLISHER
            )

        def make(prefix: str, previous: Optional[OutputSet]) -> OutputSet:
            output_set, dropped = build_output_set(prefix, slot.kinds, settings, create, previous)
            self._retired.extend(dropped)
            if previous is None and slot.elements is not None:
                self._logger.info(
                    f'{slot.topic}: new element -> {prefix}/{{{", ".join(output_set.publishers)}}}'
                )
            return output_set

        if has_every(source.path) and source.layout is None:
            if slot.elements is None:
                slot.elements = ElementOutputs(slot.topic, make)
            else:
                slot.elements.rebuild(make)
        else:
            slot.main = make(slot.topic, slot.main)
        slot.converter = InputConverter(
            slot.topic,
            source,
            message_class(source.type_name),
            slot.counters,
            slot.main,
            slot.elements,
            any(kind.needs_covariance for kind in slot.kinds),
            vector_to_quaternion(settings),
            self._now_header,
            self._logger,
            lambda key, text: self._note_once(slot, key, text),
            self._internal_error,
        )
        slot.status = f'converting {slot.type_name}{_where(source)}'

    def _hand_over(self) -> None:
        """Give the hot loop the current subscriptions; destroy what it let go of."""
        entries = [
            HotEntry(slot.subscription, slot.converter.on_raw)
            for slot in self.slots.values()
            if slot.subscription is not None
        ]
        generation = self._hot_loop.replace(entries)
        self._changed = False
        if self._retired:
            self._graves.append((generation, self._retired))
            self._retired = []

    def bury(self) -> None:
        """Destroy the entities that the hot loop no longer uses."""
        adopted = self._hot_loop.adopted
        keep = []
        for generation, entities in self._graves:
            if generation > adopted:
                keep.append((generation, entities))
                continue
            for entity in entities:
                if isinstance(entity, Subscription):
                    self._node.destroy_subscription(entity)
                else:
                    self._node.destroy_publisher(entity)
        self._graves = keep

    # ------------------------------------------------------------------ events and reports

    def _now_header(self) -> bytes:
        """Serialize the header of an unstamped input: the node clock's time, no frame."""
        sec, nanosec = self._node.get_clock().now().seconds_nanoseconds()
        return cdr.encode_header(sec, nanosec, '')

    def _incompatible(self, slot: InputSlot, event: Any) -> None:
        """Report a publisher whose QoS cannot reach the slot's subscription (hot loop thread)."""
        if slot.policies is None:
            return
        text = qos.incompatibility(slot.policies, event.last_policy_kind)
        slot.problem, slot.publisher_count = text, None
        self._warn_once(slot, 'incompatible qos', text)

    def _wrong_type(self, slot: InputSlot) -> None:
        text = (
            f'a publisher offers another type than {slot.type_name}: '
            'nothing it publishes is received'
        )
        slot.problem, slot.publisher_count = text, None
        self._warn_once(slot, 'incompatible type', text)

    def _warn_once(self, slot: InputSlot, key: str, text: str) -> None:
        if key not in slot.noted:
            slot.noted.add(key)
            self._logger.warning(f'{slot.topic}: {text}')

    def _report_once(self, slot: InputSlot, key: str, text: str) -> None:
        slot.status, slot.error = text, True
        if key not in slot.reported:
            slot.reported.add(key)
            self._logger.error(f'{slot.topic}: {text}')

    def _note_once(self, slot: InputSlot, key: str, text: str) -> None:
        """Log an information about an input once per subscription (not a problem)."""
        if key not in slot.noted:
            slot.noted.add(key)
            self._logger.info(f'{slot.topic}: {text}')

    def reports(self) -> list[InputReport]:
        """Return what /diagnostics says of each input."""
        out = []
        for slot in self.slots.values():
            counters = slot.counters
            out.append(
                InputReport(
                    topic=slot.topic,
                    type_name=slot.type_name or '',
                    field=format_field_path(slot.source.path)
                    if slot.source is not None and slot.source.layout is None
                    else '',
                    qos=qos.describe(slot.policies) if slot.policies else '',
                    outputs=tuple(
                        publisher.topic_name
                        for output_set in slot.output_sets()
                        for publisher in output_set.publishers.values()
                    ),
                    status=slot.status,
                    error=slot.error and slot.subscription is None,
                    problem=slot.problem,
                    received=counters.received,
                    converted=counters.converted,
                    rejected=counters.rejected,
                    last_problem=counters.last_problem,
                )
            )
        return out

    def describe(self) -> list[str]:
        """Return one line per input: its topic, type and the outputs it will publish."""
        settings, resolve = self._settings, self._node.resolve_topic_name
        lines = []
        for slot in self.slots.values():
            if slot.fixed_type is not None:
                what = slot.fixed_type
                try:
                    source = rotation_source_for(slot.topic, slot.fixed_type, slot.requested_path)
                except (FieldPathError, ImportError) as error:
                    lines.append(f'{slot.topic} ({what}): {error}')
                    continue
                kinds, _note = output_kinds(settings, source, self._has_interfaces)
                names = ', '.join(resolve(f'{slot.topic}/{kind.name}') for kind in kinds)
            else:
                what = 'type from the graph'
                names = ', '.join(resolve(f'{slot.topic}/{name}') for name in settings.outputs)
            if slot.requested_path is not None:
                what += f' at {format_field_path(slot.requested_path)}'
            lines.append(f'{slot.topic} ({what}) -> {names or "no outputs"}')
        return lines


def _where(source: RotationSource) -> str:
    return f' at {source.path_text}' if source.layout is None else ''
