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

"""Check that the table of the 24 axes strings in docs/conventions.md says what the code does."""

import glob
import os
import re

from conftest import REPO_ROOT
import numpy as np
import rotation_converter.core as rc
from scipy.spatial.transform import Rotation

DOC = os.path.join(REPO_ROOT, 'docs', 'conventions.md')
ROW = re.compile(
    r'^\| `(\w{4})` \| `(\w{3})` \| (\w+) \| ([\w -]+) \| R = (\S+) '
    r'\| (\S+ \S+) \| ([\w, ]+) \| `(\w{4})`'
)
ELEMENT = re.compile(r'R([xyz])\(a([123])\)')


def table_rows():
    with open(DOC, encoding='utf-8') as f:
        return [m.groups() for m in map(ROW.match, f) if m]


def test_the_table_lists_every_convention_once():
    assert sorted(row[0] for row in table_rows()) == sorted(rc.AXES_STRINGS)


def test_each_row_matches_the_code():
    angles = np.array([0.3, -0.4, 0.7])
    assert len(table_rows()) == 24
    for name, scipy_seq, frame, kind, formula, middle, names, same in table_rows():
        conv = rc.euler_convention(name)
        assert rc.euler_convention(scipy_seq) == conv
        assert frame == ('intrinsic' if conv.intrinsic else 'extrinsic')
        assert kind == ('proper Euler' if conv.proper else 'Tait-Bryan')
        assert middle == ('[0, π]' if conv.proper else '[-π/2, π/2]')
        assert tuple(n.strip() for n in names.split(',')) == rc.euler_angle_names(name)
        product = np.eye(3)
        for axis, index in ELEMENT.findall(formula):
            rotvec = np.zeros(3)
            rotvec['xyz'.index(axis)] = angles[int(index) - 1]
            product = product @ Rotation.from_rotvec(rotvec).as_matrix()
        np.testing.assert_allclose(rc.euler_to_matrix(angles, name), product, atol=1e-15)
        np.testing.assert_allclose(rc.euler_to_matrix(angles[::-1], same), product, atol=1e-15)


ARCHITECTURE = os.path.join(REPO_ROOT, 'docs', 'architecture.md')
# A path in backquotes (`rotation_converter/bag/pipeline.py`, `test/test_core_*.py`), with an
# optional ': name' of what is defined there.
NAMED_PATH = re.compile(r'`((?:rotation_converter|test|docs|config)/[\w/.*-]+)(?:: (\w+))?`')


def test_the_architecture_map_names_files_and_functions_that_exist():
    with open(ARCHITECTURE, encoding='utf-8') as f:
        named = NAMED_PATH.findall(f.read())
    assert len(named) > 40
    for path, name in named:
        found = glob.glob(os.path.join(REPO_ROOT, path))
        assert found, f'docs/architecture.md names {path}, which does not exist'
        if name:
            with open(found[0], encoding='utf-8') as f:
                assert re.search(rf'^\s*(def|class) {name}\b|^{name} = ', f.read(), re.M), (
                    f'docs/architecture.md: {path} has no {name}')
