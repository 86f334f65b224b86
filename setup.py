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

from glob import glob

from setuptools import find_packages, setup

package_name = 'rotation_converter'

setup(
    name=package_name,
    version='0.1.0',
    # rotation_converter and its subpackages (rotation_converter.core, ...).
    packages=find_packages(include=[package_name, package_name + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    # rclpy and the message packages come from ROS (rosdep / the ROS wheels),
    # rosbags (optional, for bags without ROS) from pip: see README.md.
    install_requires=['setuptools', 'numpy'],
    zip_safe=True,
    maintainer='rotation_converter maintainers',
    maintainer_email='maintainers@example.com',
    description='Convert between rotation representations, as a library, a CLI and a ROS 2 node.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'rotation_converter_node = rotation_converter.cli.entry_points:node_main',
            'rotation_converter = rotation_converter.cli:main',
            'rotation_converter_bag = rotation_converter.cli.entry_points:bag_main',
        ],
    },
)
