"""rotation_converter: rotation representations for ROS 2 (quaternions are (x, y, z, w)).

Importing this package imports nothing from ROS; the node and bag front ends
live in their own modules.
"""

__version__ = '0.1.0'
