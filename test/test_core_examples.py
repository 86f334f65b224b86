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
The examples in the core's docstrings and in docs/library.md run and print what they say.

Runs under numpy 2 (.venv) and numpy 1.26 (.venv-np126): the examples print
arrays and Python floats, whose text is the same in both.
"""

import doctest
import importlib
import inspect
import os

from conftest import REPO_ROOT
import pytest
import rotation_converter.core as rc

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = pytest.mark.np126

LIBRARY_DOC = os.path.join(REPO_ROOT, 'docs', 'library.md')
MODULES = [
    'rotation_converter.core.axis_angle',
    'rotation_converter.core.combine',
    'rotation_converter.core.compare',
    'rotation_converter.core.continuity',
    'rotation_converter.core.conventions',
    'rotation_converter.core.covariance',
    'rotation_converter.core.euler',
    'rotation_converter.core.quaternion',
    'rotation_converter.core.represent',
]
SECTIONS = ('Parameters\n    ----------', 'Returns\n    -------', 'Raises\n    ------')
FLAGS = doctest.NORMALIZE_WHITESPACE


def run_examples(tests):
    """Run doctests; return (examples run, the report of every failure)."""
    report = []
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in tests:
        runner.run(test, out=report.append)
    return runner.tries, ''.join(report)


@pytest.mark.parametrize('name', MODULES)
def test_the_examples_of_each_module_run(name):
    tests = doctest.DocTestFinder().find(importlib.import_module(name))
    tried, failures = run_examples(tests)
    assert tried > 0
    assert failures == ''


def test_every_module_of_the_core_is_covered():
    folder = os.path.dirname(rc.__file__)
    with_examples = set()
    for file in os.listdir(folder):
        if file.endswith('.py') and file != '__init__.py':
            module = importlib.import_module('rotation_converter.core.' + file[:-3])
            tests = doctest.DocTestFinder().find(module)
            if any('>>>' in (test.docstring or '') for test in tests):
                with_examples.add(module.__name__)
    assert with_examples == set(MODULES)


@pytest.mark.parametrize(
    'name', sorted(n for n in rc.__all__ if inspect.isfunction(getattr(rc, n)))
)
def test_every_public_function_has_a_numpydoc_docstring_with_an_example(name):
    doc = inspect.getdoc(getattr(rc, name)) or ''
    raw = getattr(rc, name).__doc__
    for section in SECTIONS:
        assert section in raw, f'{name}: no {section.split()[0]} section'
    assert 'Examples\n--------\n>>> ' in doc, f'{name}: no runnable example'


def test_the_library_page_examples_run():
    with open(LIBRARY_DOC, encoding='utf-8') as f:
        text = f.read()
    test = doctest.DocTestParser().get_doctest(text, {}, 'library.md', LIBRARY_DOC, 0)
    tried, failures = run_examples([test])
    assert tried >= 10
    assert failures == ''
