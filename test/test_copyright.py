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
Every Python file carries the Apache-2.0 copyright notice of package.xml's license.

On a ROS install this is ament_copyright, as ``ros2 pkg create`` sets it up.  ament_copyright
has no wheel on PyPI, so where it is missing the same rule (a ``Copyright <year> <holder>``
line, then the Apache-2.0 notice) is checked directly.
"""

import os
import re

from conftest import LINTED_PATHS
import pytest

APACHE_NOTICE = (
    'Licensed under the Apache License, Version 2.0 (the "License");',
    'you may not use this file except in compliance with the License.',
    'http://www.apache.org/licenses/LICENSE-2.0',
    'limitations under the License.',
)
COPYRIGHT_LINE = re.compile(r'^# Copyright (\d{4})(-\d{4})? \S.*$', re.M)
# ament_copyright reads the notice from the first comment block of the file.
HEADER_CHARACTERS = 1500


def _python_files():
    for path in LINTED_PATHS:
        if path.endswith('.py'):
            yield path
            continue
        for folder, _, files in os.walk(path):
            yield from (os.path.join(folder, f) for f in sorted(files) if f.endswith('.py'))


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    try:
        from ament_copyright.main import main
    except ImportError:
        main = None
    if main is not None:
        assert main(argv=LINTED_PATHS) == 0, 'Found errors'
        return
    missing = []
    for path in _python_files():
        with open(path, encoding='utf-8') as f:
            header = f.read(HEADER_CHARACTERS)
        if not COPYRIGHT_LINE.search(header) or not all(s in header for s in APACHE_NOTICE):
            missing.append(os.path.relpath(path))
    assert not missing, f'no Apache-2.0 copyright notice in: {missing}'
