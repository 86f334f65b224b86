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
The installed launch file names what the package installs.

There is no ``launch`` package on these machines, so the file is not run here: it is parsed, and
every name it uses (package, executable, node name, default parameters file) is checked against
the install (the ament index: the colcon install space, or .venv after ``make setup``).
"""

import ast
import os

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import yaml

LAUNCH_FILE = 'rotation_converter.launch.py'


def _launch_tree():
    path = os.path.join(get_package_share_directory('rotation_converter'), 'launch', LAUNCH_FILE)
    with open(path, encoding='utf-8') as f:
        return ast.parse(f.read(), path)


def _constants(tree):
    return {node.targets[0].id: node.value.value for node in tree.body
            if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant)}


def _calls(tree, name):
    return [node for node in ast.walk(tree) if isinstance(node, ast.Call)
            and getattr(node.func, 'id', None) == name]


def _keyword(call, name, constants):
    value = next(k.value for k in call.keywords if k.arg == name)
    return constants[value.id] if isinstance(value, ast.Name) else ast.literal_eval(value)


def test_the_launch_file_starts_the_installed_node():
    tree = _launch_tree()
    constants = _constants(tree)
    (node,) = _calls(tree, 'Node')
    package = _keyword(node, 'package', constants)
    executable = _keyword(node, 'executable', constants)
    assert package == 'rotation_converter'
    path = os.path.join(get_package_prefix(package), 'lib', package, executable)
    assert os.access(path, os.X_OK), path
    assert [k.arg for k in node.keywords if k.arg == 'remappings'] == ['remappings']


def test_the_default_parameters_file_is_installed_and_matches_the_node_name():
    tree = _launch_tree()
    constants = _constants(tree)
    (node,) = _calls(tree, 'Node')
    joins = [call for call in ast.walk(tree) if isinstance(call, ast.Call)
             and getattr(call.func, 'attr', None) == 'join']
    parts = [ast.literal_eval(arg) for arg in joins[0].args[1:]]
    params = os.path.join(get_package_share_directory('rotation_converter'), *parts)
    assert os.path.isfile(params), params
    with open(params, encoding='utf-8') as f:
        (scope,) = yaml.safe_load(f)
    assert scope in ('/**', _keyword(node, 'name', constants))
    arguments = {ast.literal_eval(call.args[0]) for call in _calls(tree, 'DeclareLaunchArgument')}
    assert {'params_file', 'namespace', 'pose_topic'} <= arguments
