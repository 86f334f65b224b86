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
Rosbag post-processing: recorded orientations to Euler angles, axis-angle, ... (rosbags, not ROS).

Command: ``rotation_converter bag INPUT ...`` (rotation_converter/cli/bag.py).
Python: ``read_orientations(path)`` -> {topic or (topic, child_frame): Series};
``convert_bag(inputs, options, csv=..., parquet=..., out_bag=..., plot=...)``
-> Summary.  The fleet builds on the same public names: ``check_options``,
``parse_fields``, ``table_layout``, ``block_of`` and ``not_converted_text``.
"""

from .bag_output import STORAGES
from .compare import compare_bag
from .conversion import Converted, Options, TARGETS
from .pipeline import (
    check_options,
    convert_bag,
    not_converted_text,
    read_orientations,
    Series,
    Summary,
    UnreadMessagesWarning,
)
from .selection import parse_fields, Skipped
from .table_output import block_of, table_layout
from ..files.errors import BagError

__all__ = [
    'BagError',
    'Converted',
    'Options',
    'Series',
    'STORAGES',
    'Skipped',
    'Summary',
    'TARGETS',
    'UnreadMessagesWarning',
    'block_of',
    'check_options',
    'compare_bag',
    'convert_bag',
    'not_converted_text',
    'parse_fields',
    'read_orientations',
    'table_layout',
]
