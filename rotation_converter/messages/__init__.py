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
The message layer: what the project knows about ROS message types, without ROS.

Between the core (the math) and the front ends (node, bag tool, fleet):

* ``layouts``: the ONE table of the standard types (where each keeps its
  rotation, header, child frame and covariance, as objects and as CDR bytes);
* ``objects``: one message object to numbers, numbers to output objects;
* ``cdr``: one serialized message read and the outputs' bytes written (the node's
  hot loop);
* ``batch``: many serialized messages decoded at once with numpy (the bag tool);
* ``fieldpaths``: field paths such as ``poses[*].orientation`` and type introspection;
* ``vocabulary``: the shared words (representations, output kinds, ``TOPIC:PATH``)
  and the rule for where a type's rotation is (``rotation_source``).

Nothing here imports rclpy, rosbags or pyarrow (numpy only in ``batch``).  The
names of ``layouts`` and ``objects`` are available from this package directly.
"""

from .layouts import (
    canonical_type_name,
    Layout,
    layout_for,
    ORIENTATION_COVARIANCE_SIZE,
    ORIENTATION_LAYOUTS,
    POSE_COVARIANCE_SIZE,
    POSE_ROTATION_BLOCK,
    QUATERNION_WIDTH,
    rotation_block_indices,
    ROTATION_COVARIANCE_SIZE,
    STANDARD_TYPES,
    SUPPORTED_TYPES,
    TRANSFORM_STAMPED_TYPE,
    VECTOR_LAYOUTS,
    VECTOR_WIDTH,
)
from .objects import (
    axis_angle_stamped,
    convert_request_values,
    euler_with_covariance_stamped,
    fill_convert_response,
    header_of,
    MessageClasses,
    rotation_covariance_of,
    vector3,
    vector3_stamped,
)

__all__ = [
    'MessageClasses',
    'ORIENTATION_COVARIANCE_SIZE',
    'ORIENTATION_LAYOUTS',
    'POSE_COVARIANCE_SIZE',
    'POSE_ROTATION_BLOCK',
    'QUATERNION_WIDTH',
    'ROTATION_COVARIANCE_SIZE',
    'STANDARD_TYPES',
    'SUPPORTED_TYPES',
    'TRANSFORM_STAMPED_TYPE',
    'VECTOR_LAYOUTS',
    'VECTOR_WIDTH',
    'Layout',
    'axis_angle_stamped',
    'canonical_type_name',
    'convert_request_values',
    'euler_with_covariance_stamped',
    'fill_convert_response',
    'header_of',
    'layout_for',
    'rotation_block_indices',
    'rotation_covariance_of',
    'vector3',
    'vector3_stamped',
]
