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
Fleet scale: many recordings to one Hive-partitioned Parquet (or CSV) dataset, here or on Dask.

Command: ``rotation_converter fleet SOURCE... --out DIR`` (rotation_converter/cli/fleet.py).
Python: ``convert_fleet(sources, out, options)`` -> FleetSummary, and
``read_dataset(out)`` -> one pandas / polars frame (or pyarrow Table) with
``topic`` and ``bag`` columns.  See docs/fleet.md.
"""

from .dataset import read_dataset
from .discovery import BagSource, escape, find_bags, unescape
from .engine import ClusterSecurityWarning, convert_fleet, FleetSummary, tls_security
from .task import BagResult, FleetOptions, FORMATS

__all__ = [
    'FORMATS',
    'BagResult',
    'BagSource',
    'ClusterSecurityWarning',
    'FleetOptions',
    'FleetSummary',
    'convert_fleet',
    'escape',
    'find_bags',
    'read_dataset',
    'tls_security',
    'unescape',
]
