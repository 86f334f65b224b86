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
Soak: the node for minutes at 1 kHz, every input type, hostile messages mixed in (not a test).

The node runs with every output and one input of every supported kind (the
default pose, quaternion and vector; Pose, PoseWithCovariance[Stamped],
Quaternion, Transform[Stamped], Vector3, Imu, Odometry through ``inputs``; a
PoseArray found by introspection ([*], one output set per element), a
PoseArray through an explicit field path, and a nav_msgs/Path (each element
with its own header)).  This script publishes serialized messages round robin
over the inputs at ``--rate`` (1 kHz) for ``--duration`` (10 minutes): most are good,
some carry bad numbers (NaN, Inf, zero or far-from-unit quaternions, huge
rotation vectors), some are bad bytes (truncated, another encapsulation, a
string length that lies, trailing bytes, big endian).  What the node must do
with each is decided here, independently of the node: rclpy's own
deserializer says whether the bytes are a message, the core whether its
numbers are a rotation.

With ``--rate 0`` the node idles instead: no publisher on any input, only
a /diagnostics subscriber; what it costs then is its discovery timer and
diagnostics.

Checked at the end, and printed as markdown tables:

* the node's RSS and CPU time, sampled every ``--sample`` (10 s): after the
  warm-up (``--warmup``, 300 s) the least-squares slope of RSS over time
  must not exceed ``--max-slope`` (256 KiB per hour under load, 64 idle);
  the CPU it used per minute is reported;
* every good message converted (its euler output arrived) and the counts on
  /diagnostics exactly what was sent, per input;
* the node never exited.

Run: ``.venv/bin/python bench/soak_node.py [--duration 600] [--rate 0]
[--csv samples.csv]``.  ``--source DIR`` runs the node of another source
tree (``python -m rotation_converter node`` with DIR on PYTHONPATH), to
compare two versions.  DDS stays on shared memory in a private domain
(ROTATION_CONVERTER_BENCH_DOMAIN_ID or a random one).  Exit status 0 when
every check passes, 1 otherwise.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import math
import os
import random
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

DEPTH = 1000  # reliable and deep on both sides: no message of the run is dropped by a queue
POOL = 100  # distinct messages per input, published in turn
CONNECT_TIMEOUT_S = 60.0
SETTLE_S = 5.0
# The RSS slope allowed after the warm-up, KiB per hour: at a rate, and idle.
MAX_SLOPE_KIB_PER_HOUR = 256.0
MAX_IDLE_SLOPE_KIB_PER_HOUR = 64.0
SECONDS_PER_HOUR = 3600.0
STAMP = struct.Struct('<iI')
PAYLOAD_ALIGNMENT = 4
INPUTS = {
    'pose': 'geometry_msgs/msg/PoseStamped',
    'quaternion': 'geometry_msgs/msg/QuaternionStamped',
    'vector': 'geometry_msgs/msg/Vector3Stamped',
    'in/pose': 'geometry_msgs/msg/Pose',
    'in/pose_with_covariance': 'geometry_msgs/msg/PoseWithCovariance',
    'in/pose_with_covariance_stamped': 'geometry_msgs/msg/PoseWithCovarianceStamped',
    'in/quaternion': 'geometry_msgs/msg/Quaternion',
    'in/transform': 'geometry_msgs/msg/Transform',
    'in/transform_stamped': 'geometry_msgs/msg/TransformStamped',
    'in/vector3': 'geometry_msgs/msg/Vector3',
    'in/imu': 'sensor_msgs/msg/Imu',
    'in/odometry': 'nav_msgs/msg/Odometry',
    'in/poses': 'geometry_msgs/msg/PoseArray',
    'in/pose_one': 'geometry_msgs/msg/PoseArray',
    'in/path': 'nav_msgs/msg/Path',
}
PATHS = {'in/pose_one': 'poses[1].orientation'}
# Where each input's converted messages show: its euler output (element 0 / a child frame for [*]).
WATCHED = {'in/poses': 'in/poses/element_0/euler', 'in/path': 'in/path/element_0/euler'}
ARRAYS = ('geometry_msgs/msg/PoseArray', 'nav_msgs/msg/Path')
OUTPUTS = ['euler', 'axis_angle', 'rotation_vector', 'quaternion', 'euler_covariance']
FRAMES = ['', 'map', 'base_link', 'caméra_✓', 'x' * 300]


def node_executable():
    """Return the installed rotation_converter_node (next to this interpreter, else on PATH)."""
    here = os.path.join(os.path.dirname(sys.executable), 'rotation_converter_node')
    return here if os.access(here, os.X_OK) else shutil.which('rotation_converter_node')


def message_class(type_name):
    from importlib import import_module

    package, _, name = type_name.split('/')
    return getattr(import_module(f'{package}.msg'), name)


def rss_bytes(pid):
    """Return the resident set size of a process."""
    with open(f'/proc/{pid}/status') as f:
        for line in f:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f'no VmRSS for {pid}')


def cpu_seconds(pid):
    """Return the CPU time (user + system) a process used so far, in seconds."""
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    # Fields 14 and 15 of proc(5) (utime, stime); fields[0] is field 3 (state).
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def sample(pid, t):
    """Return (t, RSS bytes, CPU seconds) of a process."""
    return t, rss_bytes(pid), cpu_seconds(pid)


def slope_per_hour(points):
    """Return the least-squares slope of [(t s, value)], per hour (nan under two points)."""
    if len(points) < 2:
        return float('nan')
    t = np.array([p[0] for p in points], dtype=float)
    v = np.array([p[1] for p in points], dtype=float)
    return float(np.polyfit(t, v, 1)[0]) * SECONDS_PER_HOUR


def random_quat(rng):
    v = rng.normal(size=4)
    return v / np.linalg.norm(v)


def bad_numbers(rng, size):
    """Return numbers the core may refuse: NaN, Inf, zero, far from unit, huge, random bits."""
    kind = rng.integers(6)
    row = rng.normal(size=size)
    if kind == 0:
        row[rng.integers(size)] = math.nan
    elif kind == 1:
        row[rng.integers(size)] = math.inf
    elif kind == 2:
        row = np.zeros(size)
    elif kind == 3:
        row = row / np.linalg.norm(row) * (1.5 if size == 4 else 1e300)
    elif kind == 4:
        row = row * 1e300
    else:
        row = np.frombuffer(rng.bytes(8 * size), dtype=np.float64).copy()
    return [float(x) for x in row]


def fill(msg, type_name, rng, good, frame):
    """Fill a message of a supported type with a rotation (good or not); return its numbers."""
    from rotation_converter import messages

    layout = messages.layout_for(type_name)
    size = 3 if type_name in messages.VECTOR_LAYOUTS else 4
    if good:
        values = list(random_quat(rng)) if size == 4 else list(rng.normal(size=3))
    else:
        values = bad_numbers(rng, size)
    target = layout.get_value(msg)
    for name, value in zip('xyzw', values):
        setattr(target, name, value)
    header = messages.header_of(msg, layout)
    if header is not None:
        header.frame_id = frame
        header.stamp.sec, header.stamp.nanosec = int(rng.integers(1 << 30)), 123
    if layout.covariance is not None:
        covariance = np.zeros(layout.covariance_size)
        if rng.random() < 0.7:  # a real covariance (else all zero: "unknown", NaN out)
            block = np.diag(rng.uniform(0.001, 0.1, size=3))
            indices = messages.rotation_block_indices(layout.covariance_size)
            covariance[list(indices)] = block.reshape(9)
        setattr_path(msg, layout.covariance, [float(c) for c in covariance])
    return values


def setattr_path(msg, path, value):
    *owners, name = path.split('.')
    for owner in owners:
        msg = getattr(msg, owner)
    setattr(msg, name, value)


def array_message(type_name, rng, good_all, frame):
    """Build a PoseArray (3 poses) or Path (2 stamped poses); ``good_all`` False: one is bad."""
    from geometry_msgs.msg import Pose, PoseStamped

    msg = message_class(type_name)()
    count = 3 if type_name.endswith('PoseArray') else 2
    bad = -1 if good_all else int(rng.integers(count))
    for index in range(count):
        q = list(random_quat(rng)) if index != bad else bad_numbers(rng, 4)
        if type_name.endswith('PoseArray'):
            element = Pose()
            o = element.orientation
        else:
            element = PoseStamped()
            element.header.frame_id = FRAMES[index]
            o = element.pose.orientation
        msg.poses.append(element)
        o.x, o.y, o.z, o.w = q
    if hasattr(msg, 'header'):
        msg.header.frame_id = frame
    return msg


def core_accepts(type_name, topic, msg):
    """Say whether the node must convert this deserialized message: the core's verdict."""
    from rotation_converter import core, messages

    try:
        if type_name in ARRAYS:
            if topic in PATHS:
                elements = [msg.poses[1].orientation] if len(msg.poses) > 1 else None
                if elements is None:
                    return False
            elif type_name.endswith('PoseArray'):
                elements = [p.orientation for p in msg.poses]
            else:
                elements = [p.pose.orientation for p in msg.poses]
            for q in elements:
                core.quat_canonical((q.x, q.y, q.z, q.w))
            return True
        layout = messages.layout_for(type_name)
        value = layout.get_value(msg)
        if type_name in messages.VECTOR_LAYOUTS:
            core.rotation_vector_to_quat((value.x, value.y, value.z))
        else:
            q = (value.x, value.y, value.z, value.w)
            core.quat_canonical(q)
            if layout.covariance is not None:
                core.euler_covariance(q, messages.rotation_covariance_of(msg, layout))
        return True
    except (ValueError, ArithmeticError):
        return False


def hostile_bytes(raw, rng, stamped):
    """
    Bad or unusual bytes made from a good serialized message, and what they are.

    Bytes longer than a message can be are for types with strings only: the
    publisher's middleware refuses them for fixed-size types.  Truncated
    bytes end on a multiple of 4: the middleware pads a payload to that.
    """
    kind = int(rng.integers(5 if stamped else 2))
    if kind == 0:
        return raw[
            : PAYLOAD_ALIGNMENT * int(rng.integers(1, len(raw) // PAYLOAD_ALIGNMENT))
        ], 'truncated'
    if kind == 1:
        return b'\x00\x03\x00\x00' + raw[4:], 'another encapsulation'
    if kind == 2:
        return raw + b'\x00' * 8, 'trailing bytes'
    data = bytearray(raw)
    (length,) = struct.unpack_from('<I', data, 12)
    lie = [length + 1000, 0, length + 8][int(rng.integers(3))]
    struct.pack_into('<I', data, 12, lie)
    return bytes(data), f'string length {length} said as {lie}'


@dataclass
class Item:
    """One message of an input's pool: its bytes and whether the node must convert it."""

    raw: bytes
    good: bool
    what: str
    outputs: int


@dataclass
class Tally:
    """What was sent on one input, and what came back."""

    sent: int = 0
    good: int = 0
    shown: int = 0
    outputs: int = 0
    primed: int = 0
    kinds: dict = field(default_factory=dict)


def make_pool(topic, type_name, rng):
    from rclpy.serialization import deserialize_message, serialize_message
    from rotation_converter import messages

    cls = message_class(type_name)
    stamped = hasattr(cls(), 'header')
    pool = []
    for index in range(POOL):
        frame = FRAMES[index % len(FRAMES)]
        roll = rng.random()
        good_numbers = roll < 0.8
        if type_name in ARRAYS:
            msg = array_message(type_name, rng, good_numbers, frame)
        else:
            msg = cls()
            fill(msg, type_name, rng, good_numbers, frame)
        raw = bytes(serialize_message(msg))
        what = 'good numbers' if good_numbers else 'bad numbers'
        if 0.8 <= roll < 0.95:
            if type_name in messages.SUPPORTED_TYPES:
                fill(msg, type_name, rng, True, frame)
            else:
                msg = array_message(type_name, rng, True, frame)
            raw, what = hostile_bytes(bytes(serialize_message(msg)), rng, stamped)
        try:
            parsed = deserialize_message(raw, cls)
        except Exception:
            good = False
        else:
            good = core_accepts(type_name, topic, parsed)
        # A [*] input's element 0 output shows only when the message has an element 0.
        shows = good and (type_name not in ARRAYS or topic in PATHS or len(parsed.poses) > 0)
        pool.append(Item(raw, good, what, int(shows)))
    return pool


def diagnostics_counts(array):
    out = {}
    for status in array.status:
        values = {kv.key: kv.value for kv in status.values}
        if 'converted' in values:
            out[values['topic']] = (int(values['converted']), int(values['rejected']))
    return out


def run(options):
    import rclpy

    inputs = ','.join(
        f'"{topic}:{PATHS[topic]}"' if topic in PATHS else topic
        for topic in INPUTS
        if topic.startswith('in/')
    )
    rclpy.init()
    rng = np.random.default_rng(2026)
    pools = {topic: make_pool(topic, type_name, rng) for topic, type_name in INPUTS.items()}
    log = tempfile.NamedTemporaryFile(prefix='soak_node_', suffix='.log', delete=False)
    command, env = [node_executable()], None
    if options.source:
        command = [sys.executable, '-m', 'rotation_converter', 'node']
        env = dict(os.environ, PYTHONPATH=os.path.abspath(options.source))
    node = subprocess.Popen(
        [
            *command,
            '--ros-args',
            '-p',
            f'inputs:=[{inputs}]',
            '-p',
            f'outputs:=[{",".join(OUTPUTS)}]',
            '-p',
            f'queue_depth:={DEPTH}',
            '--log-level',
            'error',
        ],
        stdin=subprocess.DEVNULL,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
        env=env,
    )
    try:
        return _drive(options, node, log, pools)
    finally:
        if node.poll() is None:
            os.killpg(node.pid, signal.SIGKILL)
        rclpy.try_shutdown()


def _drive(options, node, log, pools):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rotation_converter.ros import qos
    from rotation_converter.ros.hot_loop import HotEntry, HotLoop

    driver = rclpy.create_node('soak_driver')
    profile = qos.profile(qos.FIXED_POLICIES['reliable'], DEPTH)
    idle = options.rate <= 0
    driven = {} if idle else INPUTS
    tallies = {topic: Tally() for topic in INPUTS}
    publishers = {
        topic: driver.create_publisher(message_class(type_name), topic, profile)
        for topic, type_name in driven.items()
    }
    loop = HotLoop(driver.context, lambda what, error: print(what, error, file=sys.stderr))
    entries, watched = [], []
    for topic in driven:
        tally = tallies[topic]

        def count(raw, tally=tally):
            tally.outputs += 1

        subscription = driver.create_subscription(
            Vector3Stamped,
            '/' + WATCHED.get(topic, f'{topic}/euler'),
            count,
            profile,
            raw=True,
            callback_group=loop.group,
        )
        entries.append(HotEntry(subscription, count))
        watched.append(subscription)
    loop.replace(entries)
    thread = threading.Thread(target=loop.run, daemon=True)
    thread.start()
    arrays = []
    diagnostics = driver.create_subscription(DiagnosticArray, '/diagnostics', arrays.append, 10)
    executor = SingleThreadedExecutor()
    executor.add_node(driver)
    ok = True
    samples = []
    try:
        deadline = time.monotonic() + CONNECT_TIMEOUT_S
        direct = [t for t in driven if t not in WATCHED]
        while not (
            all(p.get_subscription_count() > 0 for p in publishers.values())
            and all(s.get_publisher_count() > 0 for t, s in zip(driven, watched) if t in direct)
            and diagnostics.get_publisher_count() > 0
        ):
            if time.monotonic() > deadline or node.poll() is not None:
                raise RuntimeError('the node did not connect')
            executor.spin_once(timeout_sec=0.1)
        # Element outputs appear with the first message that has the element: prime them.
        for topic in () if idle else WATCHED:
            item = next(item for item in pools[topic] if item.good)
            while not watched[list(INPUTS).index(topic)].get_publisher_count():
                publishers[topic].publish(item.raw)
                tallies[topic].sent += 1
                tallies[topic].good += 1
                tallies[topic].shown += 1
                executor.spin_once(timeout_sec=0.2)
                if time.monotonic() > deadline:
                    raise RuntimeError(f'no element outputs for {topic}')
        executor.spin_once(timeout_sec=1.0)
        for topic in () if idle else WATCHED:
            tallies[topic].primed, tallies[topic].outputs = tallies[topic].shown, 0
        topics = list(INPUTS)
        period = 1.0 / options.rate if not idle else float('inf')
        start = time.monotonic()
        next_sample = start
        next_publish = start if not idle else float('inf')
        sent = 0
        while True:
            now = time.monotonic()
            if now - start >= options.duration:
                break
            if now >= next_sample:
                samples.append(sample(node.pid, now - start))
                next_sample += options.sample
            while next_publish <= now:
                topic = topics[sent % len(topics)]
                tally = tallies[topic]
                item = pools[topic][tally.sent % POOL]
                publishers[topic].publish(item.raw)
                tally.sent += 1
                tally.good += item.good
                tally.shown += item.outputs
                tally.kinds[item.what] = tally.kinds.get(item.what, 0) + 1
                sent += 1
                next_publish += period
            executor.spin_once(timeout_sec=max(0.0, min(next_publish, next_sample) - now))
            if node.poll() is not None:
                raise RuntimeError(f'the node exited ({node.returncode})')
        samples.append(sample(node.pid, time.monotonic() - start))
        settle = time.monotonic() + SETTLE_S
        arrays.clear()
        while time.monotonic() < settle or len(arrays) < 2:
            executor.spin_once(timeout_sec=0.1)
        final = diagnostics_counts(arrays[-1])
    except RuntimeError as error:
        print(f'soak: {error}', file=sys.stderr)
        ok, final = False, {}
    finally:
        loop.stop()
        thread.join(5.0)
        alive = node.poll() is None
        if alive:
            os.killpg(node.pid, signal.SIGINT)
            try:
                node.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(node.pid, signal.SIGKILL)
        driver.destroy_node()
    ok = report(options, samples, tallies, final, alive) and ok
    log.close()
    if not ok:
        print(f'node log: {log.name}', file=sys.stderr)
    else:
        os.unlink(log.name)
    return 0 if ok else 1


def report(options, samples, tallies, final, alive):
    mib = 1 << 20
    warm = [(t, rss, cpu) for t, rss, cpu in samples if t >= options.warmup]
    base = warm[0][1] if warm else float('nan')
    slope = slope_per_hour([(t, rss / 1024) for t, rss, _ in warm])
    whole = slope_per_hour([(t, rss / 1024) for t, rss, _ in samples])
    cpu_per_minute = (
        (warm[-1][2] - warm[0][2]) / (warm[-1][0] - warm[0][0]) * 60
        if len(warm) > 1
        else float('nan')
    )
    limit = options.max_slope
    if limit is None:
        limit = MAX_IDLE_SLOPE_KIB_PER_HOUR if options.rate <= 0 else MAX_SLOPE_KIB_PER_HOUR
    load = 'idle (no input publisher)' if options.rate <= 0 else f'at {options.rate:g} Hz'
    print(
        f'\n{options.duration:g} s {load} over {len(tallies)} inputs, '
        f'RSS and CPU every {options.sample:g} s, warm-up {options.warmup:g} s.\n'
    )
    print('| t (s) | RSS (MiB) | since warm-up (KiB) | CPU (s) |')
    print('| ---: | ---: | ---: | ---: |')
    for t, rss, cpu in samples:
        since = f'{(rss - base) / 1024:+.0f}' if t >= options.warmup else '(warm-up)'
        print(f'| {t:.0f} | {rss / mib:.2f} | {since} | {cpu:.2f} |')
    if options.csv:
        with open(options.csv, 'w') as f:
            f.write('t_s,rss_bytes,cpu_s\n')
            f.writelines(f'{t:.3f},{rss},{cpu:.3f}\n' for t, rss, cpu in samples)
    rss_ok = bool(warm) and slope <= limit
    growth = (warm[-1][1] - base) / 1024 if warm else float('nan')
    print(
        f'\nRSS after warm-up: slope {slope:+.1f} KiB/h (limit {limit:g} KiB/h), '
        f'last - first {growth:+.0f} KiB; slope over the whole run {whole:+.1f} KiB/h: '
        f'{"flat" if rss_ok else "GREW"}'
    )
    print(f'CPU after warm-up: {cpu_per_minute:.3f} s per minute\n')
    print(
        '| input | type | sent | of them hostile bytes | must convert | euler outputs expected '
        '| received | /diagnostics converted | rejected | exact |'
    )
    print('| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |')
    counts_ok = True
    for topic, tally in tallies.items():
        converted, rejected = final.get('/' + topic, (-1, -1))
        hostile = sum(n for what, n in tally.kinds.items() if 'numbers' not in what)
        exact = (converted, rejected) == (tally.good, tally.sent - tally.good) and (
            tally.outputs == tally.shown - tally.primed
        )
        counts_ok = counts_ok and exact
        print(
            f'| /{topic} | {INPUTS[topic]} | {tally.sent} | {hostile} | {tally.good} '
            f'| {tally.shown - tally.primed} | {tally.outputs} '
            f'| {converted} | {rejected} | {"yes" if exact else "NO"} |'
        )
    print(f'\nnode alive at the end: {"yes" if alive else "NO"}')
    return bool(rss_ok and counts_ok and alive)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--duration', type=float, default=600.0, help='seconds (default 600)')
    parser.add_argument(
        '--rate', type=float, default=1000.0, help='messages/s (default 1000; 0: idle)'
    )
    parser.add_argument('--sample', type=float, default=10.0, help='RSS period, s (default 10)')
    parser.add_argument('--warmup', type=float, default=300.0, help='warm-up, s (default 300)')
    parser.add_argument(
        '--max-slope',
        type=float,
        default=None,
        help='RSS slope limit after warm-up, KiB/h (default 256; idle 64)',
    )
    parser.add_argument('--csv', help='write the samples (t, RSS, CPU) to this CSV file')
    parser.add_argument('--source', help='run the node of this source tree (see the module)')
    options = parser.parse_args(argv)
    os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
    os.environ['ROS_DOMAIN_ID'] = os.environ.get('ROTATION_CONVERTER_BENCH_DOMAIN_ID') or str(
        random.SystemRandom().randint(20, 99)
    )
    return run(options)


if __name__ == '__main__':
    sys.exit(main())
