"""Rosbag post-processing: orientations in recorded bags to Euler angles, axis-angle, ... (needs rosbags, not ROS).

Command: ``python -m rotation_converter bag INPUT ...`` (see command.py).
Python: ``read_orientations(path)`` -> {topic or (topic, child_frame): Series}.
"""

from .command import main
from .conversion import TARGETS, Options
from .errors import BagError
from .pipeline import Series, Summary, UnreadMessagesWarning, convert_bag, read_orientations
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
