"""``python -m rotation_converter``: see rotation_converter.cli."""

import sys

from .cli import main

sys.exit(main())
