"""Fleet scale: many recordings to one Hive-partitioned Parquet (or CSV) dataset, on Dask.

Command: ``python -m rotation_converter fleet SOURCE... --out DIR`` (see command.py).
Python: ``convert_fleet(sources, out, options)`` -> FleetSummary, and
``read_dataset(out)`` -> one pandas / polars frame (or pyarrow Table) with
``topic`` and ``bag`` columns.  See docs/fleet.md.
"""

from .command import main
from .dataset import read_dataset
from .discovery import BagSource, escape, find_bags, unescape
from .engine import convert_fleet, FleetSummary
from .task import BagResult, FleetOptions, FORMATS

__all__ = [
    'FORMATS',
    'BagResult',
    'BagSource',
    'FleetOptions',
    'FleetSummary',
    'convert_fleet',
    'escape',
    'find_bags',
    'main',
    'read_dataset',
    'unescape',
]
