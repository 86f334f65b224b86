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
Start rotation_converter_node with a parameters file, a namespace and an input remapping.

    ros2 launch rotation_converter rotation_converter.launch.py
    ros2 launch rotation_converter rotation_converter.launch.py \
        params_file:=/path/to/my_params.yaml namespace:=robot1 pose_topic:=/robot1/ndt_pose

The node converts the PoseStamped topic ``pose`` (remapped to ``pose_topic``) and every topic
listed in the parameters file's ``inputs``; outputs are named after the remapped input, e.g.
``/robot1/ndt_pose/euler``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'rotation_converter'


def generate_launch_description():
    """Describe the node, its parameters file and its remappings."""
    default_params = os.path.join(
        get_package_share_directory(PACKAGE), 'config', 'rotation_converter.yaml'
    )
    return LaunchDescription([
        DeclareLaunchArgument(
            'params_file',
            default_value=default_params,
            description='parameters file of the node (every parameter with its default)',
        ),
        DeclareLaunchArgument(
            'namespace', default_value='', description='namespace of the node and its topics'
        ),
        DeclareLaunchArgument(
            'pose_topic', default_value='pose', description='PoseStamped topic to convert'
        ),
        Node(
            package=PACKAGE,
            executable='rotation_converter_node',
            name='rotation_converter',
            namespace=LaunchConfiguration('namespace'),
            parameters=[LaunchConfiguration('params_file')],
            remappings=[('pose', LaunchConfiguration('pose_topic'))],
            output='screen',
        ),
    ])
