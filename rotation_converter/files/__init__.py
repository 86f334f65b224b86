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
What the bag tool and the fleet share: their error type, atomic outputs and tables.

* ``errors``: ``BagError`` (a bag, topic or output that cannot be used) and
  ``ParameterError`` (a bad argument, named by its parameter);
* ``atomic``: outputs that appear together, and only when every one is complete;
* ``tables``: the converted orientations as Arrow tables, CSV and Parquet
  (needs numpy and pyarrow).

No ROS and no rosbags here; ``errors`` and ``atomic`` use the standard library only.
"""
