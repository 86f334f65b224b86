"""Benchmark: the node against an identity relay on the same rclpy executor (not a test).

For each executor (SingleThreadedExecutor, MultiThreadedExecutor, the
experimental EventsExecutor) and each system under test (SUT) in its own
process: ``relay`` (PoseStamped pose -> pose/relay, unchanged) and ``node``
(rotation_converter_node: pose -> pose/euler + pose/axis_angle), this script
(the driver, one more process) measures

* throughput: a closed loop keeps WINDOW poses in flight; messages/s is
  completed round trips per second (node: when pose/axis_angle, its last
  output, arrived; the driver subscribes to both outputs);
* latency at 1 kHz: stamp -> arrival of the (last) output, p50 and p99;
  "added" is the node's percentile minus the relay's (same executor);
* idle CPU of the SUT (1 s without traffic) and how long it takes to exit
  on SIGINT (an executor that ignores shutdown is killed after SHUTDOWN_TIMEOUT_S).

Throughput on two shared cores varies by tens of percent from one run to the
next, so relay and node are measured in alternating rounds (``--rounds``,
default 3) and the table gives each metric's median over the rounds (the
node's "of relay" is the median of the per-round ratios, listed after the table).

Prints a markdown table.  Run: ``make bench`` or ``.venv/bin/python bench/bench_node.py``.
DDS stays on shared memory in a private random domain.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import time

WINDOW = 8  # in flight; below the node's default queue_depth (10), so nothing is dropped
WARMUP_MESSAGES = 500
THROUGHPUT_S = 4.0
LATENCY_RATE_HZ = 1000.0
LATENCY_S = 5.0
IDLE_S = 1.0
CONNECT_TIMEOUT_S = 30.0
SHUTDOWN_TIMEOUT_S = 5.0
PHASE_TIMEOUT_S = 20.0  # a system under test that stops answering fails its row
STALL_S = 0.5  # a round trip lost (never expected: reliable, window < depth): re-prime
EXECUTORS = ('single', 'multi', 'events')
DEFAULT_ROUNDS = 3
NODE_EXECUTABLE = os.path.join(sys.prefix, 'bin', 'rotation_converter_node')
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')


def make_executor(name):
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor

    if name == 'multi':
        return MultiThreadedExecutor()
    if name == 'events':
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    return SingleThreadedExecutor()


def run_relay(executor_name):
    """The identity relay: what the node would cost if converting were free."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.executors import ExternalShutdownException

    from rotation_converter import qos

    rclpy.init()
    node = rclpy.create_node('bench_relay')
    profile = qos.profile(qos.FIXED_POLICIES['reliable'], qos.DEFAULT_QUEUE_DEPTH)
    publisher = node.create_publisher(PoseStamped, 'pose/relay', profile)
    node.create_subscription(PoseStamped, 'pose', publisher.publish, profile)
    executor = make_executor(executor_name)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def percentile(values, fraction):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


class Driver:
    """Publishes poses, receives the SUT's outputs, measures."""

    def __init__(self, rclpy, kind):
        from geometry_msgs.msg import PoseStamped, Vector3Stamped
        from rclpy.executors import SingleThreadedExecutor
        from rotation_converter_interfaces.msg import AxisAngleStamped

        from rotation_converter import qos

        self.rclpy = rclpy
        self.node = rclpy.create_node(f'bench_driver_{kind}')
        profile = qos.profile(qos.FIXED_POLICIES['reliable'], qos.DEFAULT_QUEUE_DEPTH)
        self.publisher = self.node.create_publisher(PoseStamped, 'pose', profile)
        self.subscriptions = []
        if kind == 'relay':
            self.subscriptions.append(
                self.node.create_subscription(PoseStamped, 'pose/relay', self._done, profile)
            )
        else:
            self.subscriptions.append(
                self.node.create_subscription(
                    Vector3Stamped, 'pose/euler', lambda msg: None, profile
                )
            )
            self.subscriptions.append(
                self.node.create_subscription(
                    AxisAngleStamped, 'pose/axis_angle', self._done, profile
                )
            )
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.msg = PoseStamped()
        self.msg.pose.orientation.x, self.msg.pose.orientation.w = 0.3, 0.9539392014169456
        self.clock = self.node.get_clock()
        self.completed = 0
        self.latencies = None
        self.closed_loop = False
        self.sent = 0

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()

    def publish(self):
        self.msg.header.stamp = self.clock.now().to_msg()
        self.publisher.publish(self.msg)
        self.sent += 1

    def _done(self, msg):
        self.completed += 1
        if self.latencies is not None:
            stamp = msg.header.stamp
            self.latencies.append(
                self.clock.now().nanoseconds - (stamp.sec * 10**9 + stamp.nanosec)
            )
        if self.closed_loop:
            self.publish()

    def wait_connected(self, process):
        deadline = time.monotonic() + CONNECT_TIMEOUT_S
        while not (
            self.publisher.get_subscription_count() > 0
            and all(s.get_publisher_count() > 0 for s in self.subscriptions)
        ):
            if time.monotonic() > deadline or process.poll() is not None:
                raise RuntimeError('the system under test did not connect')
            self.executor.spin_once(timeout_sec=0.05)

    def closed_loop_run(self, seconds=None, messages=None):
        """Completed round trips per second with WINDOW in flight."""
        self.completed, self.sent, self.closed_loop = 0, 0, True
        start = last_progress = time.monotonic()
        for _ in range(WINDOW):
            self.publish()
        seen = 0
        while True:
            self.executor.spin_once(timeout_sec=0.05)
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
        """Latencies (ns) of messages published at ``rate_hz``."""
        self.latencies = []
        period = 1.0 / rate_hz
        start = time.monotonic()
        next_publish = start
        while time.monotonic() - start < seconds:
            now = time.monotonic()
            if now >= next_publish:
                self.publish()
                next_publish += period
            self.executor.spin_once(timeout_sec=max(0.0, next_publish - time.monotonic()))
        self.drain()
        latencies, self.latencies = self.latencies, None
        return latencies

    def drain(self, seconds=0.3):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)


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


def measure(rclpy, kind, executor_name, env):
    if kind == 'relay':
        command = [
            sys.executable,
            os.path.abspath(__file__),
            '--relay',
            '--executor',
            executor_name,
        ]
    else:
        command = [NODE_EXECUTABLE, '--executor', executor_name]
    process = subprocess.Popen(
        command,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    driver = Driver(rclpy, kind)
    try:
        try:
            driver.wait_connected(process)
            driver.closed_loop_run(messages=WARMUP_MESSAGES)
        except RuntimeError as error:
            cpu_before = cpu_seconds(process.pid)
            driver.drain(IDLE_S)
            return dict(
                FAILED,
                idle_cpu=100.0 * (cpu_seconds(process.pid) - cpu_before) / IDLE_S,
                error=str(error),
            )
        cpu_before = cpu_seconds(process.pid)
        driver.drain(IDLE_S)
        idle_cpu = (cpu_seconds(process.pid) - cpu_before) / IDLE_S
        cpu_before = cpu_seconds(process.pid)
        throughput = driver.closed_loop_run(seconds=THROUGHPUT_S)
        cpu_per_message = (cpu_seconds(process.pid) - cpu_before) / max(driver.completed, 1)
        latencies = driver.fixed_rate_run(LATENCY_RATE_HZ, LATENCY_S)
        expected = int(LATENCY_RATE_HZ * LATENCY_S)
        return {
            'throughput': throughput,
            'cpu_us': 1e6 * cpu_per_message,
            'p50': percentile(latencies, 0.50) / 1e6 if latencies else float('nan'),
            'p99': percentile(latencies, 0.99) / 1e6 if latencies else float('nan'),
            'received': f'{len(latencies)}/{expected}',
            'idle_cpu': 100.0 * idle_cpu,
            'error': '',
        }
    finally:
        driver.close()
        shutdown = stop(process) if process.poll() is None else f'exited ({process.returncode})'
        measure.last_shutdown = shutdown


FAILED = {
    'throughput': float('nan'),
    'cpu_us': float('nan'),
    'p50': float('nan'),
    'p99': float('nan'),
    'received': '-',
}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        '--executor',
        choices=EXECUTORS,
        action='append',
        help='executor(s) to measure (default: all)',
    )
    parser.add_argument(
        '--rounds',
        type=int,
        default=DEFAULT_ROUNDS,
        help=f'alternating relay/node rounds per executor (default {DEFAULT_ROUNDS}); medians are shown',
    )
    parser.add_argument(
        '--relay', action='store_true', help='run the identity relay (used by the benchmark)'
    )
    options = parser.parse_args(argv)
    if options.relay:
        run_relay(options.executor[0])
        return 0
    env = dict(
        os.environ,
        FASTDDS_BUILTIN_TRANSPORTS='SHM',
        ROS_DOMAIN_ID=os.environ.get('ROTATION_CONVERTER_BENCH_DOMAIN_ID')
        or str(random.SystemRandom().randint(20, 99)),
    )
    os.environ.update(env)
    import rclpy

    rclpy.init()
    rows = []
    try:
        for executor_name in options.executor or EXECUTORS:
            rounds = []
            for number in range(max(1, options.rounds)):
                results = {}
                for kind in ('relay', 'node'):
                    results[kind] = measure(rclpy, kind, executor_name, env)
                    results[kind]['shutdown'] = measure.last_shutdown
                rounds.append(results)
                print(
                    f'measured {executor_name} round {number + 1}: {results}',
                    file=sys.stderr,
                    flush=True,
                )
                if results['relay']['error'] and results['node']['error']:
                    break  # an executor that does not work: one round says so
            rows.append((executor_name, _medians(rounds), _ratios(rounds)))
    finally:
        rclpy.try_shutdown()
    print(
        f'\n{os.cpu_count()} CPUs; closed loop with {WINDOW} in flight for {THROUGHPUT_S:g} s; '
        f'latency at {LATENCY_RATE_HZ:g} Hz for {LATENCY_S:g} s; DDS shared memory; '
        f'driver, relay/node each one process; medians of {max(1, options.rounds)} alternating rounds.\n'
    )
    print(
        '| executor | SUT | throughput (msg/s) | of relay | SUT CPU per msg (us) | latency p50 (ms) | p99 (ms) '
        '| added p50 / p99 (ms) | received at 1 kHz | idle CPU | SIGINT exit | error |'
    )
    print('| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |')
    for executor_name, results, ratios in rows:
        relay, node = results['relay'], results['node']
        for kind, r in (('relay', relay), ('node', node)):
            share = '100%' if kind == 'relay' else f'{100 * statistics.median(ratios):.0f}%'
            added = (
                f'{node["p50"] - relay["p50"]:+.3f} / {node["p99"] - relay["p99"]:+.3f}'
                if kind == 'node'
                else ''
            )
            print(
                f'| {executor_name} | {kind} | {r["throughput"]:.0f} | {share} | {r["cpu_us"]:.0f} '
                f'| {r["p50"]:.3f} | {r["p99"]:.3f} '
                f'| {added} | {r["received"]} | {r["idle_cpu"]:.0f}% | {r["shutdown"]} | {r["error"]} |'
            )
    print()
    for executor_name, _results, ratios in rows:
        print(
            f'{executor_name}: node throughput of relay per round: '
            + ', '.join(f'{100 * ratio:.0f}%' for ratio in ratios)
        )
    return 0


def _medians(rounds):
    """Per SUT, the median of each numeric metric over the rounds; the text fields of the last round."""
    medians = {}
    for kind in ('relay', 'node'):
        last = dict(rounds[-1][kind])
        for key, value in last.items():
            if isinstance(value, float) or isinstance(value, int):
                last[key] = statistics.median(r[kind][key] for r in rounds)
        last['received'] = min((r[kind]['received'] for r in rounds), key=_received_count)
        medians[kind] = last
    return medians


def _received_count(text):
    return int(text.split('/')[0]) if '/' in text else -1


def _ratios(rounds):
    """The node's throughput over the relay's, per round (same executor, measured back to back)."""
    return [r['node']['throughput'] / r['relay']['throughput'] for r in rounds]


if __name__ == '__main__':
    sys.exit(main())
