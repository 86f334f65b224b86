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
A reader of rosbag2 recordings (sqlite3 and mcap storage) into packed batches of messages.

``open_bag(paths)`` opens a bag folder, or storage files given as one recording, and returns a
``StorageBag``: its ``channels`` and ``batches(channel_ids)`` of raw serialized messages with
their receive times (int64 ns). ROS-free and rosbags-free: numpy, the standard library,
``zstandard``, ``lz4``, ``ruamel.yaml``, and ``apsw`` where installed (else ``sqlite3``) only.
Nothing here knows message types beyond their names. ``StorageError`` (one line naming the
file) for what cannot be read, ``Unsupported`` for what this reader does not handle but rosbags
might.
"""

from rotation_converter.storage.model import (
    Batch, Channel, StorageBag, StorageError, Truncation, Unsupported
)
from rotation_converter.storage.rosbag2 import open_bag

__all__ = ['Batch', 'Channel', 'StorageBag', 'StorageError', 'Truncation', 'Unsupported',
           'open_bag']
