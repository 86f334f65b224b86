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
Benchmark: the node against a stock identity relay, in alternating rounds (not a test).

Systems under test (SUT), each in its own process:

* ``relay``: the stock one-output relay, PoseStamped ``pose`` -> ``pose/relay``
  unchanged, on rclpy's SingleThreadedExecutor (what a plain rclpy node costs);
* ``node``: rotation_converter_node with its defaults (``pose`` ->
  ``pose/euler`` + ``pose/axis_angle``: two outputs per input message);
* ``raw_relay``: the identity relay on the node's own hot loop, raw bytes in
  and out: the floor for a Python node here;
* ``node_before`` (with ``--node-before DIR``): the node of another source
  tree (``python -m rotation_converter node``, DIR on PYTHONPATH), e.g. the
  version before a change, measured as ``node`` is.

The driver (this process) measures, per SUT:

* throughput: a closed loop keeps WINDOW poses in flight; messages/s is
  completed round trips per second (for the node: when pose/axis_angle, its
  last output, arrived; the driver takes both outputs), and the SUT's CPU
  time per input message over that phase;
* latency at 1 kHz: stamp -> arrival of the (last) output, p50 and p99, and
  the driver's own CPU use meanwhile (on two shared cores the driver, which
  receives two messages per input from the node, bounds the p99).

Two drivers: ``stock`` (rclpy's SingleThreadedExecutor, as a typical client)
and ``hot`` (the node's hot loop, so that the node's own p99 shows).  Every
round measures every SUT with every driver, in alternating order; the tables
show each round and the medians; ratios are taken within a round.

Run: ``make bench`` or ``.venv/bin/python bench/bench_node.py [--rounds N]``.
DDS stays on shared memory in a private domain (ROTATION_CONVERTER_BENCH_DOMAIN_ID
or a random one).
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import signal
import statistics
import struct
import subprocess
import sys
import threading
import time

WINDOW = 8  # in flight; below the node's default queue_depth (10), so nothing is dropped
WARMUP_MESSAGES = 500
THROUGHPUT_S = 4.0
LATENCY_RATE_HZ = 1000.0
LATENCY_S = 5.0
CONNECT_TIMEOUT_S = 30.0
SHUTDOWN_TIMEOUT_S = 5.0
PHASE_TIMEOUT_S = 20.0  # a system under test that stops answering fails its row
STALL_S = 0.5  # a round trip lost (never expected: reliable, window < depth): re-prime
DEFAULT_ROUNDS = 3
SUTS = ('relay', 'node', 'node_before', 'raw_relay')
NODES = ('node', 'node_before')
DRIVERS = ('stock', 'hot')
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
DEPTH = 10
# Header stamp: bytes 4..12 of a serialized stamped message (after the encapsulation header).
STAMP_OFFSET = 4
STAMP = struct.Struct('<iI')
NS = 1_000_000_000


def node_executable():
    """Return the installed rotation_converter_node (next to this interpreter, else on PATH)."""
    here = os.path.join(os.path.dirname(sys.executable), 'rotation_converter_node')
    return here if os.access(here, os.X_OK) else shutil.which('rotation_converter_node')


def reliable_profile():
    from rotation_converter.ros import qos

    return qos.profile(qos.FIXED_POLICIES['reliable'], DEPTH)


def run_relay(raw):
    """Run an identity relay: stock (SingleThreadedExecutor) or raw on the node's hot loop."""
    from geometry_msgs.msg import PoseStamped
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init()
    node = rclpy.create_node('bench_relay')
    profile = reliable_profile()
    publisher = node.create_publisher(PoseStamped, 'pose/relay', profile)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        if raw:
            from rotation_converter.ros.hot_loop import HotEntry, HotLoop, running

            loop = HotLoop(node.context, lambda what, error: None)
            subscription = node.create_subscription(
                PoseStamped,
                'pose',
                publisher.publish,
                profile,
                callback_group=loop.group,
                raw=True,
            )
            loop.replace([HotEntry(subscription, publisher.publish)])
            with running(loop):
                executor.spin()
        else:
            node.create_subscription(PoseStamped, 'pose', publisher.publish, profile)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def cpu_seconds(pid):
    """Return the user + system CPU seconds of a process so far."""
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def percentile(values, fraction):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


class Driver:
    """
    Publishes poses (serialized, stamped with the wall clock) and receives the SUT's outputs.

    ``hot``: outputs are taken raw by a HotLoop on a thread of its own;
    else by a SingleThreadedExecutor spun by the measuring loop.
    """

    def __init__(self, rclpy, sut, hot):
        from geometry_msgs.msg import PoseStamped, Vector3Stamped
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.serialization import serialize_message
        from rotation_converter_interfaces.msg import AxisAngleStamped

        self.rclpy = rclpy
        self.hot = hot
        self.node = rclpy.create_node(f'bench_driver_{sut}_{"hot" if hot else "stock"}')
        profile = reliable_profile()
        self.publisher = self.node.create_publisher(PoseStamped, 'pose', profile)
        msg = PoseStamped()
        msg.header.frame_id = 'base_link'
        msg.pose.orientation.x, msg.pose.orientation.w = 0.3, 0.9539392014169456
        self.template = bytearray(serialize_message(msg))
        topics = (
            [(PoseStamped, 'pose/relay', True)]
            if sut not in NODES
            else [
                (Vector3Stamped, 'pose/euler', False),
                (AxisAngleStamped, 'pose/axis_angle', True),
            ]
        )
        self.loop = None
        group = None
        if hot:
            from rotation_converter.ros.hot_loop import HotEntry, HotLoop

            self.loop = HotLoop(self.node.context, lambda what, error: None)
            group = self.loop.group
        self.subscriptions = []
        entries = []
        for msg_type, topic, last in topics:
            callback = self._done if last else _ignore
            subscription = self.node.create_subscription(
                msg_type, topic, callback, profile, raw=True, callback_group=group
            )
            self.subscriptions.append(subscription)
            if hot:
                entries.append(HotEntry(subscription, callback))
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = None
        if hot:
            self.loop.replace(entries)
            self.thread = threading.Thread(target=self.loop.run, daemon=True)
            self.thread.start()
        self.completed = 0
        self.latencies = None
        self.closed_loop = False
        self.lock = threading.Lock()

    def close(self):
        if self.loop is not None:
            self.loop.stop()
            self.thread.join(5.0)
        self.executor.shutdown()
        self.node.destroy_node()

    def publish(self):
        STAMP.pack_into(self.template, STAMP_OFFSET, *divmod(time.time_ns(), NS))
        self.publisher.publish(bytes(self.template))

    def _done(self, raw):
        now = time.time_ns()
        self.completed += 1
        if self.latencies is not None:
            sec, nanosec = STAMP.unpack_from(raw, STAMP_OFFSET)
            self.latencies.append(now - (sec * NS + nanosec))
        if self.closed_loop:
            self.publish()

    def spin(self, seconds):
        """Let messages arrive for ``seconds`` (the hot driver's thread takes them meanwhile)."""
        if self.hot:
            time.sleep(seconds)
        else:
            self.executor.spin_once(timeout_sec=seconds)

    def wait_connected(self, process):
        deadline = time.monotonic() + CONNECT_TIMEOUT_S
        while not (
            self.publisher.get_subscription_count() > 0
            and all(s.get_publisher_count() > 0 for s in self.subscriptions)
        ):
            if time.monotonic() > deadline or process.poll() is not None:
                raise RuntimeError('the system under test did not connect')
            self.spin(0.05)

    def closed_loop_run(self, seconds=None, messages=None):
        """Return completed round trips per second with WINDOW in flight."""
        self.completed, self.closed_loop = 0, True
        start = last_progress = time.monotonic()
        for _ in range(WINDOW):
            self.publish()
        seen = 0
        while True:
            self.spin(0.05)
            now = time.monotonic()
            if self.completed != seen:
                seen, last_progress = self.completed, now
            elif now - last_progress > STALL_S:
                self.publish()
                last_progress = now
            if (seconds is not None and now - start >= seconds) or (
                messages is not None and seen >= messages
            ):
                break
            if now - start > PHASE_TIMEOUT_S:
                raise RuntimeError(f'only {seen} round trips in {PHASE_TIMEOUT_S:g} s')
        self.closed_loop = False
        elapsed = time.monotonic() - start
        self.drain()
        return seen / elapsed

    def fixed_rate_run(self, rate_hz, seconds):
        """Return the latencies (ns) of messages published at ``rate_hz``."""
        self.latencies = []
        period = 1.0 / rate_hz
        start = time.monotonic()
        next_publish = start
        while time.monotonic() - start < seconds:
            now = time.monotonic()
            if now >= next_publish:
                self.publish()
                next_publish += period
            wait = max(0.0, next_publish - time.monotonic())
            if self.hot:
                time.sleep(wait)
            else:
                self.executor.spin_once(timeout_sec=wait)
        self.drain()
        latencies, self.latencies = self.latencies, None
        return latencies

    def drain(self, seconds=0.3):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin(0.02)


def _ignore(raw):
    pass


def stop(process):
    """SIGINT the SUT; how long it took to exit, or that it ignored it (then SIGKILL)."""
    started = time.monotonic()
    os.killpg(process.pid, signal.SIGINT)
    try:
        process.wait(timeout=SHUTDOWN_TIMEOUT_S)
        return f'{time.monotonic() - started:.2f} s'
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        return f'ignored (killed after {SHUTDOWN_TIMEOUT_S:g} s)'


def sut_command(sut):
    if sut == 'node':
        return [node_executable()]
    if sut == 'node_before':
        return [sys.executable, '-m', 'rotation_converter', 'node']
    command = [sys.executable, os.path.abspath(__file__), '--relay']
    return command + (['--raw'] if sut == 'raw_relay' else [])


def measure(rclpy, sut, driver_kind, env):
    """Return one row of measurements of ``sut`` with the ``driver_kind`` driver."""
    process = subprocess.Popen(
        sut_command(sut),
        env=dict(env, PYTHONPATH=env['NODE_BEFORE_SOURCE']) if sut == 'node_before' else env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    driver = Driver(rclpy, sut, driver_kind == 'hot')
    row = {'sut': sut, 'driver': driver_kind, 'error': ''}
    try:
        driver.wait_connected(process)
        driver.closed_loop_run(messages=WARMUP_MESSAGES)
        cpu_before = cpu_seconds(process.pid)
        row['throughput'] = driver.closed_loop_run(seconds=THROUGHPUT_S)
        row['cpu_us'] = 1e6 * (cpu_seconds(process.pid) - cpu_before) / max(driver.completed, 1)
        driver_cpu = cpu_seconds(os.getpid())
        latencies = driver.fixed_rate_run(LATENCY_RATE_HZ, LATENCY_S)
        row['driver_cpu'] = 100.0 * (cpu_seconds(os.getpid()) - driver_cpu) / LATENCY_S
        row['p50'] = percentile(latencies, 0.50) / 1e6 if latencies else float('nan')
        row['p99'] = percentile(latencies, 0.99) / 1e6 if latencies else float('nan')
        row['received'] = len(latencies)
    except RuntimeError as error:
        row['error'] = str(error)
    finally:
        driver.close()
        row['shutdown'] = (
            stop(process) if process.poll() is None else f'exited ({process.returncode})'
        )
    return row


METRICS = ('throughput', 'cpu_us', 'p50', 'p99', 'driver_cpu', 'received')


def table(rows, rounds):
    """Print the per-round table and the medians, with the node's ratios to the relay."""
    expected = int(LATENCY_RATE_HZ * LATENCY_S)
    print(
        '| round | driver | SUT | throughput (msg/s) | of relay | SUT CPU per msg (us) '
        '| of relay | p50 (ms) | p99 (ms) | added p50 / p99 (ms) | received at 1 kHz '
        '| driver CPU at 1 kHz | SIGINT exit | error |'
    )
    print(
        '| ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: '
        '| --- | --- |'
    )
    for number in range(rounds):
        for driver_kind in DRIVERS:
            relay = rows.get((number, driver_kind, 'relay'))
            for sut in SUTS:
                r = rows.get((number, driver_kind, sut))
                if r is None:
                    continue
                print(_line(str(number + 1), r, relay, expected))
    print()
    print('Medians over the rounds (ratios: medians of the per-round ratios):\n')
    print(
        '| driver | SUT | throughput (msg/s) | of relay (min) | SUT CPU per msg (us) | of relay '
        '| p50 (ms) | p99 (ms) | added p50 / p99 (ms) | received at 1 kHz (min) '
        '| driver CPU at 1 kHz |'
    )
    print('| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |')
    for driver_kind in DRIVERS:
        for sut in SUTS:
            found = [rows[k] for k in rows if k[1:] == (driver_kind, sut) and not rows[k]['error']]
            if not found:
                continue
            pairs = [
                (rows[k], rows.get((k[0], driver_kind, 'relay')))
                for k in rows
                if k[1:] == (driver_kind, sut) and not rows[k]['error']
            ]
            median = {m: statistics.median(r[m] for r in found) for m in METRICS}
            ratio = [r['throughput'] / q['throughput'] for r, q in pairs if q and not q['error']]
            cpu_ratio = [r['cpu_us'] / q['cpu_us'] for r, q in pairs if q and not q['error']]
            added50 = [r['p50'] - q['p50'] for r, q in pairs if q and not q['error']]
            added99 = [r['p99'] - q['p99'] for r, q in pairs if q and not q['error']]
            print(
                f'| {driver_kind} | {sut} | {median["throughput"]:.0f} '
                f'| {_pct(ratio)} ({_pct(ratio, min)}) | {median["cpu_us"]:.0f} '
                f'| {_times(cpu_ratio)} | {median["p50"]:.3f} | {median["p99"]:.3f} '
                f'| {_added(added50, added99, sut)} '
                f'| {median["received"]:.0f} ({min(r["received"] for r in found)})/{expected} '
                f'| {median["driver_cpu"]:.0f}% |'
            )


def _pct(values, pick=statistics.median):
    return f'{100 * pick(values):.0f}%' if values else '-'


def _times(values):
    return f'{statistics.median(values):.2f}x' if values else '-'


def _added(added50, added99, sut):
    if sut == 'relay' or not added50:
        return ''
    return f'{statistics.median(added50):+.3f} / {statistics.median(added99):+.3f}'


def _line(number, r, relay, expected):
    if r['error']:
        blank = '| ' * 9
        return f'| {number} | {r["driver"]} | {r["sut"]} {blank}| {r["shutdown"]} | {r["error"]} |'
    has_relay = relay is not None and not relay['error'] and r['sut'] != 'relay'
    share = f'{100 * r["throughput"] / relay["throughput"]:.0f}%' if has_relay else ''
    cpu = f'{r["cpu_us"] / relay["cpu_us"]:.2f}x' if has_relay else ''
    added = f'{r["p50"] - relay["p50"]:+.3f} / {r["p99"] - relay["p99"]:+.3f}' if has_relay else ''
    return (
        f'| {number} | {r["driver"]} | {r["sut"]} | {r["throughput"]:.0f} | {share} '
        f'| {r["cpu_us"]:.0f} | {cpu} | {r["p50"]:.3f} | {r["p99"]:.3f} | {added} '
        f'| {r["received"]}/{expected} | {r["driver_cpu"]:.0f}% | {r["shutdown"]} | |'
    )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument(
        '--rounds',
        type=int,
        default=DEFAULT_ROUNDS,
        help=f'alternating rounds (default {DEFAULT_ROUNDS}); every round measures every SUT',
    )
    parser.add_argument('--sut', choices=SUTS, action='append', help='SUT(s) (default: all)')
    parser.add_argument(
        '--driver', choices=DRIVERS, action='append', help='driver(s) (default: both)'
    )
    parser.add_argument(
        '--node-before',
        metavar='DIR',
        help='also measure the node of this source tree (SUT node_before), e.g. an older version',
    )
    parser.add_argument('--relay', action='store_true', help='run a relay (used by the bench)')
    parser.add_argument('--raw', action='store_true', help='with --relay: on the hot loop')
    options = parser.parse_args(argv)
    if options.relay:
        run_relay(options.raw)
        return 0
    env = dict(
        os.environ,
        FASTDDS_BUILTIN_TRANSPORTS='SHM',
        ROS_DOMAIN_ID=os.environ.get('ROTATION_CONVERTER_BENCH_DOMAIN_ID')
        or str(random.SystemRandom().randint(20, 99)),
    )
    os.environ.update(env)
    import rclpy

    suts = options.sut or [s for s in SUTS if s != 'node_before' or options.node_before]
    if 'node_before' in suts and not options.node_before:
        parser.error('--sut node_before needs --node-before DIR')
    if options.node_before:
        env['NODE_BEFORE_SOURCE'] = os.path.abspath(options.node_before)
    drivers = options.driver or list(DRIVERS)
    rclpy.init()
    rows = {}
    try:
        for number in range(max(1, options.rounds)):
            for driver_kind in drivers:
                # Alternate the order from round to round, so that no SUT always goes first.
                order = suts if number % 2 == 0 else suts[::-1]
                for sut in order:
                    row = measure(rclpy, sut, driver_kind, env)
                    rows[number, driver_kind, sut] = row
                    print(f'round {number + 1}: {row}', file=sys.stderr, flush=True)
    finally:
        rclpy.try_shutdown()
    print(
        f'\n{os.cpu_count()} CPUs; closed loop with {WINDOW} in flight for {THROUGHPUT_S:g} s; '
        f'latency at {LATENCY_RATE_HZ:g} Hz for {LATENCY_S:g} s; DDS shared memory; driver and '
        f'SUT one process each; {max(1, options.rounds)} rounds.\n'
    )
    table(rows, max(1, options.rounds))
    return 0


if __name__ == '__main__':
    sys.exit(main())
