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

Command: ``python -m rotation_converter bag INPUT ...`` (see command.py).
Python: ``read_orientations(path)`` -> {topic or (topic, child_frame): Series}.
"""

from .command import main
from .conversion import Options, TARGETS
from .errors import BagError
from .pipeline import convert_bag, read_orientations, Series, Summary, UnreadMessagesWarning
from .reading import Skipped

__all__ = [
    'BagError',
    'Options',
    'Series',
    'Skipped',
    'Summary',
    'TARGETS',
    'UnreadMessagesWarning',
    'convert_bag',
    'main',
    'read_orientations',
]
