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
``rotation_converter demo``: the node with its defaults, a synthetic turning pose, live output.

One process, three nodes on one executor: the rotation_converter node (its
hot loop on a thread of its own, as when it runs alone), a source publishing
a PoseStamped on ``pose`` that turns about x, y and z, and a display that
prints the node's ``pose/euler`` and ``pose/axis_angle`` as one updating line
(a line every half second when stdout is not a terminal).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any, Optional, Sequence, TextIO

SOURCE_RATE_HZ = 20.0
DISPLAY_PERIOD_S = 0.1
# Without a terminal (a pipe, a log file) print a new line this often instead of updating one.
LOG_PERIOD_S = 0.5
# The synthetic motion: roll and pitch swing, yaw turns all the way round (rad, rad/s).
ROLL_AMPLITUDE, ROLL_RATE = 0.8, 0.9
PITCH_AMPLITUDE, PITCH_RATE = 0.5, 0.6
YAW_RATE = 0.5


def synthetic_euler(t: float) -> tuple[float, float, float]:
    """Roll, pitch, yaw (sxyz, rad) of the demo pose at time ``t`` seconds."""
    yaw = math.remainder(YAW_RATE * t, 2.0 * math.pi)
    return (
        ROLL_AMPLITUDE * math.sin(ROLL_RATE * t),
        PITCH_AMPLITUDE * math.sin(PITCH_RATE * t),
        yaw,
    )


def format_line(euler: Optional[Any], axis_angle: Optional[Any]) -> str:
    """One display line of the latest Vector3Stamped (Euler) and AxisAngleStamped (radians)."""
    parts = []
    if euler is not None:
        v = euler.vector
        parts.append(f'pose/euler roll {v.x:+.3f} pitch {v.y:+.3f} yaw {v.z:+.3f} rad')
    if axis_angle is not None:
        a = axis_angle.axis
        parts.append(
            f'pose/axis_angle axis ({a.x:+.3f}, {a.y:+.3f}, {a.z:+.3f}) '
            f'angle {axis_angle.angle:.3f} rad'
        )
    return ' | '.join(parts) if parts else 'waiting for the first converted values...'


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='rotation_converter demo', description=__doc__.strip().splitlines()[0]
    )
    parser.add_argument(
        '--duration',
        type=float,
        default=None,
        metavar='S',
        help='stop after S seconds (default: run until Ctrl-C)',
    )
    return parser


def main(argv: Optional[Sequence[str]] = None, out: TextIO = sys.stdout) -> int:
    """Run the demo; ``argv`` may end with ``--ros-args ...`` for all three nodes."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.utilities import remove_ros_args

    from .hot_loop import running

    argv = list(sys.argv[1:] if argv is None else argv)
    options = _parser().parse_args(remove_ros_args(args=argv))
    rclpy.init(args=argv)
    nodes: list[Any] = []
    try:
        started = time.monotonic()
        converter, latest = _start_nodes(nodes, started)
        executor = SingleThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
        print(
            'rotation_converter demo: a pose turning about x, y and z on pose, converted by the '
            'node (defaults: sxyz, radians)'
            + ('; Ctrl-C to stop' if options.duration is None else f' for {options.duration:g} s'),
            file=out,
            flush=True,
        )
        deadline = None if options.duration is None else started + options.duration
        with running(converter.hot_loop):
            _display(executor, latest, started, deadline, out)
    except (KeyboardInterrupt, ExternalShutdownException):
        print(file=out)
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _start_nodes(nodes: list[Any], started: float) -> tuple[Any, dict[str, Any]]:
    """
    Create the converter, the turning pose's source and the display; append them to ``nodes``.

    Returns the converter and the display's latest messages ({'euler': ..., 'axis_angle': ...}).
    """
    from geometry_msgs.msg import PoseStamped, Vector3Stamped
    import rclpy

    from .interfaces import load_interfaces
    from .node import RotationConverter
    from ..core import euler_to_quat
    from ..messages.vocabulary import AXIS_ANGLE_STAMPED_TYPE

    axis_angle_class = load_interfaces()[0].get(AXIS_ANGLE_STAMPED_TYPE)
    latest: dict[str, Any] = {'euler': None, 'axis_angle': None}
    converter = RotationConverter()
    nodes.append(converter)
    source = rclpy.create_node('rotation_converter_demo_source')
    nodes.append(source)
    display = rclpy.create_node('rotation_converter_demo_display')
    nodes.append(display)
    publisher = source.create_publisher(PoseStamped, 'pose', 10)

    def publish_pose() -> None:
        msg = PoseStamped()
        msg.header.stamp = source.get_clock().now().to_msg()
        msg.header.frame_id = 'demo'
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = euler_to_quat(synthetic_euler(time.monotonic() - started)).tolist()
        publisher.publish(msg)

    source.create_timer(1.0 / SOURCE_RATE_HZ, publish_pose)
    display.create_subscription(
        Vector3Stamped, 'pose/euler', lambda m: latest.__setitem__('euler', m), 10
    )
    if axis_angle_class is not None:
        display.create_subscription(
            axis_angle_class, 'pose/axis_angle', lambda m: latest.__setitem__('axis_angle', m), 10
        )
    return converter, latest


def _display(
    executor: Any,
    latest: dict[str, Any],
    started: float,
    deadline: Optional[float],
    out: TextIO,
) -> None:
    """Spin and print the latest values: one updating line on a terminal, else a line a while."""
    import rclpy

    tty = out.isatty()
    next_print = started
    while rclpy.ok() and (deadline is None or time.monotonic() < deadline):
        executor.spin_once(timeout_sec=DISPLAY_PERIOD_S / 2)
        now = time.monotonic()
        if now >= next_print:
            line = format_line(latest['euler'], latest['axis_angle'])
            if tty:
                print('\r' + line + '\033[K', end='', file=out, flush=True)
                next_print = now + DISPLAY_PERIOD_S
            else:
                print(f'{now - started:5.1f} s  {line}', file=out, flush=True)
                next_print = now + LOG_PERIOD_S
    if tty:
        print(file=out)
