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
``rotation_converter_node [--ros-args ...]``: run the node until Ctrl-C (SIGINT) or SIGTERM.

The node's parameters, service, timer and /diagnostics run on a stock
SingleThreadedExecutor in the main thread; the input messages are taken and
converted by its hot loop on a second thread (hot_loop.py).  Exit status 0,
or 1 when the node cannot start (e.g. an invalid value in a params file).
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

__all__ = ['main']

PROG = 'rotation_converter_node'
EXIT_START_FAILED = 1


def main(args: Optional[Sequence[str]] = None) -> int:
    """Run the node: ``rotation_converter_node [--ros-args ...]``."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.utilities import remove_ros_args

    from .hot_loop import running
    from .node import NODE_NAME, RotationConverter

    argv = list(sys.argv[1:] if args is None else args)
    parser = argparse.ArgumentParser(
        prog=PROG,
        usage=f'{PROG} [-h] [--ros-args ...]',
        description='Convert orientations on ROS 2 topics to Euler angles, axis-angle and more.',
        epilog='Parameters, topics and the service: docs/node.md.',
    )
    parser.parse_args(remove_ros_args(args=argv))
    rclpy.init(args=argv)
    node = None
    try:
        node = RotationConverter()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        with running(node.hot_loop):
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as error:  # a start-up failure, e.g. an invalid value in a params file
        rclpy.logging.get_logger(NODE_NAME).fatal(f'{error}')
        return EXIT_START_FAILED
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
