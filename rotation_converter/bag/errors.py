"""The one exception type of the bag tool: bad input or output, named in one line."""

from __future__ import annotations


class BagError(Exception):
    """A bag, topic or output that cannot be used; ``str()`` is '<path>: <problem>'."""

    def __init__(self, path: str, problem: str) -> None:
        super().__init__(f'{path}: {problem}')
        self.path = path
        self.problem = problem
