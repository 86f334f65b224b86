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
The layers of the package and their dependency rules (docs/architecture.md), checked on the code.

Every module that claims to be ROS-free imports with rclpy, the message packages, rosbags and
pyarrow made unimportable; and no module imports from a layer above its own.
"""

import ast
import os

from blocked_imports import run_blocked
from conftest import REPO_ROOT
import pytest

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

PACKAGE = os.path.join(REPO_ROOT, 'rotation_converter')
# Layer -> the layers (of rotation_converter) its modules may import from; the root package
# (rotation_converter/__init__.py: the version) is open to every layer.
ALLOWED = {
    'core': {'core'},
    'messages': {'core', 'messages'},
    'files': {'files'},
    'storage': {'storage'},
    'ros': {'core', 'messages', 'ros'},
    'bag': {'core', 'messages', 'files', 'storage', 'bag'},
    'fleet': {'core', 'messages', 'files', 'storage', 'bag', 'fleet'},
    'cli': {'core', 'messages', 'files', 'storage', 'bag', 'fleet', 'cli'},
}
# Modules that need more than numpy: pyarrow (tables), rosbags (bag, fleet and their commands).
NOT_ROS_FREE = ('rotation_converter.bag', 'rotation_converter.fleet', 'rotation_converter.ros',
                'rotation_converter.cli.bag', 'rotation_converter.cli.compare',
                'rotation_converter.cli.fleet')
NEEDS_PYARROW = ('rotation_converter.files.tables',)
BLOCKED = ('rclpy', 'rosbags', 'pyarrow', 'geometry_msgs', 'sensor_msgs', 'nav_msgs',
           'std_msgs', 'tf2_msgs', 'rosidl_runtime_py', 'rotation_converter_interfaces')


def _modules():
    """(dotted name, path) of every module of the package."""
    for folder, _, files in os.walk(PACKAGE):
        for name in sorted(files):
            if name.endswith('.py'):
                path = os.path.join(folder, name)
                parts = os.path.relpath(path, REPO_ROOT)[:-3].split(os.sep)
                if parts[-1] == '__init__':
                    parts.pop()
                yield '.'.join(parts), path


MODULES = sorted(_modules())


def _imported(name, path):
    """Yield the rotation_converter modules that a module imports (absolute dotted names)."""
    with open(path, encoding='utf-8') as f:
        tree = ast.parse(f.read())
    package = name.split('.') if path.endswith('__init__.py') else name.split('.')[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            module = '.'.join(base + ([node.module] if node.module else []))
            yield module
            if node.module is None:
                yield from (f'{module}.{alias.name}' for alias in node.names)


def _layer(module):
    parts = module.split('.')
    return parts[1] if len(parts) > 1 else None


@pytest.mark.parametrize('name, path', MODULES, ids=[name for name, _ in MODULES])
def test_no_module_imports_from_a_layer_above_its_own(name, path):
    layer = _layer(name)
    if layer not in ALLOWED:
        return  # the root package and __main__
    wrong = sorted(
        module for module in set(_imported(name, path))
        if module.startswith('rotation_converter.')
        and _layer(module) in ALLOWED
        and _layer(module) not in ALLOWED[layer]
    )
    assert not wrong, f'{name} ({layer}) imports {wrong}'


def test_fleet_uses_the_bag_tools_public_names_only():
    for name, path in MODULES:
        if _layer(name) == 'fleet':
            private = sorted(m for m in _imported(name, path)
                             if m.startswith('rotation_converter.bag.'))
            assert not private, (name, private)


def _ros_free(name):
    return not name.startswith(NOT_ROS_FREE) and name != 'rotation_converter.__main__'


# The child's own lines: import every module named.
IMPORT_ALL = """
    import importlib

    for name in sys.argv[2:]:
        importlib.import_module(name)
    print('OK', len(sys.argv) - 2)
"""


@pytest.mark.parametrize('blocked, names', [
    (BLOCKED, [n for n, _ in MODULES if _ros_free(n) and n not in NEEDS_PYARROW]),
    (tuple(b for b in BLOCKED if b != 'pyarrow'), list(NEEDS_PYARROW)),
], ids=['ros-free', 'ros-free-with-pyarrow'])
def test_ros_free_modules_import_without_ros_rosbags_or_pyarrow(blocked, names):
    assert len(names) > 10 or names == list(NEEDS_PYARROW)
    result = run_blocked(IMPORT_ALL, blocked, *names)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.split() == ['OK', str(len(names))]
