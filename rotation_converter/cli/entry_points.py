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
Start the front ends that need ROS or rosbags, or say in one line what is missing.

``rotation_converter {convert,node,bag,fleet,compare,demo}``, ``rotation_converter_node``
and ``rotation_converter_bag`` all come through here, so that a missing rclpy,
message package or rosbags gives one line on stderr naming the fix and exit
status 2 instead of a traceback.
"""

from __future__ import annotations

from importlib import import_module
from importlib.util import find_spec
import sys
from typing import Optional, Sequence

from .common import EXIT_USAGE

__all__ = [
    'COMMANDS',
    'PROG',
    'bag_main',
    'missing_dependency_message',
    'missing_module_message',
    'node_main',
    'run_front_end',
]

PROG = 'rotation_converter'
# Sub-command -> module whose main(argv) -> int runs it (imported on demand).
COMMANDS = {
    'convert': 'rotation_converter.cli.convert',
    'node': 'rotation_converter.ros.main',
    'bag': 'rotation_converter.cli.bag',
    'fleet': 'rotation_converter.cli.fleet',
    'compare': 'rotation_converter.cli.compare',
    'demo': 'rotation_converter.ros.demo',
}
_ROS_FIX = (
    "source your ROS 2 Jazzy setup (source /opt/ros/jazzy/setup.bash, then your workspace's "
    'install/setup.bash), or use the development environment (make run / make shell)'
)
# Top-level module that may be missing -> how to get it.
_FIXES = {
    'rosbags': "pip install 'rosbags==0.11.*' (it has no rosdep key)",
    'pyarrow': "pip install 'pyarrow==25.0.*'",
    'tqdm': "pip install 'tqdm==4.70.*'",
    'dask': "pip install 'dask[distributed]==2026.8.*'",
    'distributed': "pip install 'dask[distributed]==2026.8.*'",
    'matplotlib': 'apt install python3-matplotlib, or pip install matplotlib (for --plot only)',
    'rotation_converter_interfaces': (
        'build rotation_converter_interfaces in your workspace (colcon build) and source '
        'install/setup.bash'
    ),
}
_ROS_MODULES = ('rclpy', 'rcl_interfaces', 'ament_index_python', 'rosidl_runtime_py')


def missing_dependency_message(command: str, module: Optional[str]) -> Optional[str]:
    """Return ``command``'s one-line error when importing ``module`` failed; None if unknown."""
    top = (module or '').split('.')[0]
    if top in _FIXES:
        fix = _FIXES[top]
    elif top in _ROS_MODULES or top.endswith('_msgs'):
        fix = _ROS_FIX
    else:
        return None
    return (
        f'{PROG} {command}: error: needs the Python module {top!r}, which is not installed: '
        f'{fix}'
    )


def missing_module_message(command: str, module: str) -> Optional[str]:
    """
    Return the one-line error for ``command`` if ``module`` cannot be imported, else None.

    For optional modules, checked before any work starts (``--plot`` and matplotlib).
    """
    if find_spec(module) is not None:
        return None
    return missing_dependency_message(command, module)


def run_front_end(command: str, argv: Sequence[str]) -> int:
    """Import the front end of ``command`` and run its ``main(argv)``; return the exit status."""
    # Some front ends import ROS lazily, inside main: a missing module shows up there too.
    try:
        return int(import_module(COMMANDS[command]).main(list(argv)) or 0)
    except ModuleNotFoundError as error:
        message = missing_dependency_message(command, error.name)
        if message is None:
            raise
        print(message, file=sys.stderr)
        return EXIT_USAGE


def node_main() -> int:
    """Entry point of ``rotation_converter_node``."""
    return run_front_end('node', sys.argv[1:])


def bag_main() -> int:
    """Entry point of ``rotation_converter_bag``."""
    return run_front_end('bag', sys.argv[1:])
