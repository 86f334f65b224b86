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

"""The storage reader's public names and its error's one-line form."""

from pathlib import Path

import numpy as np
import pytest
from rotation_converter import storage
from rotation_converter.storage import Batch, StorageError, Unsupported

pytestmark = pytest.mark.np126


def test_the_public_names_are_the_interface():
    assert sorted(storage.__all__) == sorted([
        'Batch', 'Channel', 'StorageBag', 'StorageError', 'Truncation', 'Unsupported', 'open_bag',
    ])


def test_an_error_is_one_line_naming_the_file_and_the_problem():
    error = Unsupported(Path('/x/bag.bag'), 'a ROS 1 bag:\n  read it with rosbags')
    assert isinstance(error, StorageError)
    assert str(error) == '/x/bag.bag: a ROS 1 bag: read it with rosbags'
    assert (error.path, error.problem) == ('/x/bag.bag', 'a ROS 1 bag: read it with rosbags')


def test_a_batch_gives_each_message_bytes():
    buffer = np.frombuffer(b'abcdefgh', dtype=np.uint8)
    batch = Batch(np.array([1, 2]), np.array([10, 20]), buffer, np.array([0, 3]),
                  np.array([3, 5]))
    assert len(batch) == 2
    assert [batch.message(0), batch.message(1)] == [b'abc', b'defgh']
