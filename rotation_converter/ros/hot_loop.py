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
The hot loop: input subscriptions in their own small wait set, drained, on their own thread.

A stock rclpy executor rebuilds its wait set from every entity of its nodes
for each message and wakes once per message; here the input subscriptions
(and their QoS event handlers) are in one wait set of their own, reused,
and each wake takes every ready subscription until it is empty (at most
MAX_TAKES_PER_WAIT messages each).  Messages are taken as CDR bytes.
Everything else of the node (parameters, service, timers) stays with a stock
executor on another thread; the entities of the loop are in a HotGroup,
which no executor waits on (one that did would be woken by every message).

``replace`` hands a new set of subscriptions to the loop from any thread: it
is stored under a lock and a guard condition wakes the loop, which adopts it
between two waits.  Each set has a generation number; ``adopted`` is the
newest one the loop no longer uses anything older than, so the caller
destroys what an older set used (``retired_before``) only once the loop has
let go of it; ``wait_adopted`` waits until the loop has taken a set (the
node's parameter reply waits on it, so that every message taken after the
reply is converted with the new values).  The loop ends on ``stop``, and
when the context shuts down (rclpy's SIGINT handler does that, and triggers
the loop's guard condition).
"""

from __future__ import annotations

from contextlib import contextmanager, ExitStack
from dataclasses import dataclass
import threading
from typing import Any, Callable, Iterator, Optional, Sequence

from rclpy.callback_groups import CallbackGroup
from rclpy.exceptions import InvalidHandle
from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerGuardCondition

__all__ = [
    'MAX_TAKES_PER_WAIT',
    'HotEntry',
    'HotGroup',
    'HotLoop',
    'running',
]

# Messages taken from one subscription per wake before the others get their turn.
MAX_TAKES_PER_WAIT = 64
# The loop checks that the context is still up at least this often.
WAIT_TIMEOUT_NS = 500_000_000
# How long stopping waits for the loop's thread to end.
JOIN_TIMEOUT_S = 5.0
GUARD_CONDITIONS = 2  # the loop's own (replace, stop) and the SIGINT one


class HotGroup(CallbackGroup):
    """The callback group of the hot loop's entities: no executor ever runs or waits on them."""

    def can_execute(self, entity: Any) -> bool:
        """Refuse: only the hot loop takes these entities."""
        return False

    def beginning_execution(self, entity: Any) -> bool:
        """Refuse: only the hot loop takes these entities."""
        return False

    def ending_execution(self, entity: Any) -> None:
        """Do nothing (nothing began)."""


@dataclass(frozen=True)
class HotEntry:
    """A subscription (created with raw=True in a HotGroup) and what to call with each message."""

    subscription: Any
    callback: Callable[[bytes], None]


class HotLoop:
    """
    Waits on its subscriptions and their event handlers and calls their callbacks (see module).

    ``on_error(what, error)`` is told of an exception a callback let through
    (the loop goes on).
    """

    def __init__(self, context: Any, on_error: Callable[[str, BaseException], None]) -> None:
        self.group = HotGroup()
        self._context = context
        self._on_error = on_error
        self._wake = GuardCondition(None, None, context=context)
        self._lock = threading.Lock()
        self._adoption = threading.Condition(self._lock)
        self._pending: Optional[tuple[HotEntry, ...]] = ()
        self._generation = 0
        self._pending_generation = 0
        self._in_use_generation = 0
        self._running = False
        self._stopped = False

    def replace(self, entries: Sequence[HotEntry]) -> int:
        """Hand the loop a new set of entries; return its generation number."""
        with self._lock:
            self._generation += 1
            self._pending = tuple(entries)
            self._pending_generation = self._generation
            running = self._running
        if running:
            self._wake.trigger()
        return self._generation

    @property
    def adopted(self) -> int:
        """Return the generation from which on sets may be in use (the newest when not running)."""
        with self._lock:
            return self._in_use_generation if self._running else self._generation

    @property
    def generation(self) -> int:
        """Return the generation of the newest set handed over."""
        with self._lock:
            return self._generation

    def wait_adopted(self, generation: int, timeout_s: float) -> bool:
        """
        Wait until the loop uses nothing older than set ``generation``; False after ``timeout_s``.

        True at once when the loop is not running (it adopts the newest set when it starts).
        """
        with self._adoption:
            return self._adoption.wait_for(
                lambda: not self._running or self._in_use_generation >= generation, timeout_s
            )

    def stop(self) -> None:
        """End ``run`` (from any thread)."""
        self._stopped = True
        try:
            self._wake.trigger()
        except InvalidHandle:  # the context is already gone
            pass

    def run(self) -> None:
        """Wait, take and call until ``stop`` or the context's shutdown."""
        context = self._context
        sigint = SignalHandlerGuardCondition(context)
        entries: tuple[HotEntry, ...] = ()
        handlers: tuple[Any, ...] = ()
        wait_set = None
        in_use = ExitStack()
        with self._lock:
            self._running = not self._stopped
        try:
            with context.handle, self._wake.handle, sigint.handle:
                while not self._stopped and context.ok():
                    if self._pending is not None:
                        in_use.close()
                        in_use = ExitStack()
                        entries, handlers, wait_set = self._adopt(in_use)
                    self._wait_and_take(wait_set, entries, handlers, sigint)
        finally:
            in_use.close()
            with self._lock:
                self._running = False
                self._adoption.notify_all()
            sigint.destroy()

    def _adopt(self, in_use: ExitStack) -> tuple[tuple[HotEntry, ...], tuple[Any, ...], Any]:
        """Take the pending entries: mark them in use and size a wait set for them."""
        with self._lock:
            pending, self._pending = self._pending, None
            generation = self._pending_generation
        entries, handlers = [], []
        for entry in pending:
            try:
                in_use.enter_context(entry.subscription.handle)
                for handler in entry.subscription.event_handlers:
                    in_use.enter_context(handler)
                    handlers.append(handler)
            except InvalidHandle:  # destroyed meanwhile: a newer set is pending
                continue
            entries.append(entry)
        wait_set = _rclpy.WaitSet(
            len(entries), GUARD_CONDITIONS, 0, 0, 0, len(handlers), self._context.handle
        )
        with self._lock:
            self._in_use_generation = generation
            self._adoption.notify_all()
        return tuple(entries), tuple(handlers), wait_set

    def _wait_and_take(
        self,
        wait_set: Any,
        entries: tuple[HotEntry, ...],
        handlers: tuple[Any, ...],
        sigint: Any,
    ) -> None:
        wait_set.clear_entities()
        indices = [wait_set.add_subscription(entry.subscription.handle) for entry in entries]
        wait_set.add_guard_condition(self._wake.handle)
        wait_set.add_guard_condition(sigint.handle)
        for handler in handlers:
            handler.add_to_wait_set(wait_set)
        wait_set.wait(WAIT_TIMEOUT_NS)
        for index, entry in zip(indices, entries):
            if wait_set.is_ready('subscription', index):
                self._drain(entry)
        for handler in handlers:
            if handler.is_ready(wait_set):
                try:
                    event = handler.take_data()
                    if event is not None:
                        handler.callback(event)
                except Exception as error:
                    self._on_error('handling a QoS event', error)

    def _drain(self, entry: HotEntry) -> None:
        subscription = entry.subscription
        take, message_type, callback = (
            subscription.handle.take_message,
            subscription.msg_type,
            entry.callback,
        )
        try:
            for _ in range(MAX_TAKES_PER_WAIT):
                taken = take(message_type, True)
                if taken is None:
                    return
                callback(taken[0])
        except Exception as error:
            self._on_error(f'taking messages of {subscription.topic}', error)


@contextmanager
def running(loop: HotLoop) -> Iterator[threading.Thread]:
    """Run ``loop`` on a thread of its own for the duration of the with block; stop and join it."""
    thread = threading.Thread(target=loop.run, name='rotation_converter_hot_loop', daemon=True)
    thread.start()
    try:
        yield thread
    finally:
        loop.stop()
        thread.join(JOIN_TIMEOUT_S)
